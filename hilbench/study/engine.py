"""Run a study: validate, plan the chunks, execute them locally or on Dask, append the table.

* Local (default): chunks run one after the other in this process; the batched kernel
  spreads each chunk's variants over all cores (numba ``prange``).
* ``workers=N``: a ``dask.distributed.LocalCluster`` of N single-threaded worker processes
  on loopback; ``scheduler=ADDRESS``: an existing cluster (``tcp://host:8786``).  One Dask
  task per chunk (:func:`~hilbench.study.chunk.run_chunk`).  A chunk whose worker died
  (``KilledWorker``) is submitted once more; if that worker dies too, its runs are
  recorded ``failed``.  (A LocalCluster's scheduler is told not to retry on its own —
  ``distributed.scheduler.allowed-failures: 0`` — so "once" is exact; an external
  scheduler applies its own allowed-failures first.)

Each finished chunk is appended to ``DIR/results.parquet`` at once
(:mod:`hilbench.study.results`); ``resume=True`` skips the run ids already there, so an
interrupted study neither repeats nor loses a run.  ``DIR/study.json`` records the study
file's digest: resuming with a changed study is refused.
"""

from __future__ import annotations

import hashlib
import json
import logging
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import IO, Any

from hilbench.errors import ConfigError
from hilbench.study.chunk import ChunkTask, run_chunk, run_chunk_timed
from hilbench.study.design import design_values
from hilbench.study.results import RESULTS, done_run_ids, schema, write_part
from hilbench.study.spec import StudySpec

__all__ = ["STUDY_JSON", "StudyResult", "run_study", "study_digest", "study_schema", "validate_study"]

log = logging.getLogger(__name__)

STUDY_JSON = "study.json"


@dataclass(frozen=True, slots=True)
class StudyResult:
    out_dir: Path
    n_runs: int
    n_new: int
    n_resumed: int
    n_failed: int
    wall_s: float
    sim_s: float
    timing: dict[str, float]
    """Local runs: build_s, kernel_s, metrics_s, kernel_cpu_s summed over the chunks; Dask:
    compute_s (first submit to last result)."""


def _is_num(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def study_schema(spec: StudySpec, values: Sequence[tuple[Any, ...]], requirements: str | None) -> Any:
    numeric = [all(_is_num(v[j]) for v in values) for j in range(len(spec.params))]
    margins: list[str] = []
    if requirements is not None:
        from hilbench.report.requirements import load_requirements

        margins = [c.id for c in load_requirements(requirements).criteria]
    return schema(
        spec.param_names,
        numeric,
        spec.metrics,
        verdicts=requirements is not None,
        margins=margins,
        labels=bool(spec.labels),
    )


def validate_study(spec: StudySpec, values: Sequence[tuple[Any, ...]]) -> None:
    """Build the first run and every parameter's extreme values (others as in run 0).

    :raises ConfigError: ``STUDY: parameters.KEY = VALUE: <the loader's message>``.
    """
    from hilbench.study.variants import VariantBuilder, make_runner

    if not values:
        raise ConfigError(f"{spec.path}: design: no runs")
    builder = VariantBuilder(spec)
    first = values[0]
    try:
        make_runner(*builder.build(first))
    except ConfigError as e:
        raise ConfigError(f"{spec.path}: run 0 {dict(zip(spec.param_names, first))}: {e}") from None
    for j, p in enumerate(spec.params):
        if spec.design.kind == "list":
            cand = tuple({repr(v[j]): v[j] for v in values}.values())
        else:
            cand = p.extremes()
        for v in cand:
            trial = tuple(v if k == j else first[k] for k in range(len(first)))
            try:
                make_runner(*builder.build(trial))
            except ConfigError as e:
                raise ConfigError(f"{spec.path}: parameters.{p.text} = {v!r}: {e}") from None


def study_digest(spec: StudySpec) -> str:
    """What --resume compares: the study file (path and bytes) and everything it resolved to."""
    return hashlib.sha256(
        repr(
            (
                spec.path,
                spec.scenario,
                spec.design,
                spec.params,
                spec.runs,
                spec.metrics,
                spec.requirements,
                Path(spec.path).read_bytes(),
            )
        ).encode()
    ).hexdigest()


def _prepare(spec: StudySpec, out_dir: Path, resume: bool) -> set[int]:
    res = out_dir / RESULTS
    meta = out_dir / STUDY_JSON
    digest = study_digest(spec)
    if res.exists() and any(res.glob("part-*.parquet")):
        if not resume:
            raise ConfigError(
                f"{res}: results of an earlier study are here (use --resume to continue it, or another --out)"
            )
        try:
            old = json.loads(meta.read_text(encoding="utf-8")).get("digest")
        except (OSError, ValueError):
            old = None
        if old != digest:
            raise ConfigError(
                f"{meta}: the study file changed since these results were written (expected the same study to --resume)"
            )
        return done_run_ids(res)
    out_dir.mkdir(parents=True, exist_ok=True)
    meta.write_text(json.dumps({"study": spec.path, "digest": digest}, indent=1) + "\n", encoding="utf-8")
    return done_run_ids(res)


def _failed_rows(task: ChunkTask, error: str) -> list[dict[str, Any]]:
    return [
        {
            "run_id": r,
            **({"label": task.spec.labels[r]} if task.spec.labels else {}),
            **dict(zip(task.spec.param_names, v)),
            "status": "failed",
            "error": error,
            "wall_time_s": None,
            "worker": None,
            "attempt": task.attempt,
        }
        for r, v in task.runs
    ]


def run_study(
    spec: StudySpec,
    out_dir: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    progress: IO[str] | None = None,
    local_parallel: bool = True,
    on_chunk: Callable[[list[dict[str, Any]]], None] | None = None,
) -> StudyResult:
    """Run every run of ``spec`` not yet in ``out_dir/results.parquet``.

    :raises ConfigError: bad study (before any run), or results that --resume cannot continue.
    """
    from hilbench.report.live import ProgressBar

    t_start = time.perf_counter()
    out = Path(out_dir)
    values = design_values(spec)
    validate_study(spec, values)
    req = spec.requirements
    sch = study_schema(spec, values, req)
    done = _prepare(spec, out, resume)
    todo = [(i, v) for i, v in enumerate(values) if i not in done]
    n = spec.chunk_size
    tasks = [ChunkTask(spec, tuple(todo[k : k + n]), req) for k in range(0, len(todo), n)]
    res_dir = out / RESULTS
    counts = {"new": 0, "failed": 0}
    sim_s = [0.0]

    def finish(rows: list[dict[str, Any]]) -> None:
        write_part(res_dir, rows, sch)
        counts["new"] += len(rows)
        counts["failed"] += sum(r["status"] != "ok" for r in rows)
        sim_s[0] += sum((r.get("sim_time_s") or 0.0) for r in rows)
        if on_chunk is not None:
            on_chunk(rows)

    with ProgressBar(len(todo), f"study {spec.name}", progress or sys.stderr, unit="run") as bar:
        timing: dict[str, float] = {}
        if workers is None and scheduler is None:
            for t in tasks:
                rows, tm = run_chunk_timed(replace(t, parallel=local_parallel))
                for k, v in tm.items():
                    timing[k] = timing.get(k, 0.0) + v
                finish(rows)
                bar.update(len(rows))
        else:
            timing["compute_s"] = _run_dask(tasks, workers, scheduler, finish, bar)
    return StudyResult(
        out, len(values), counts["new"], len(done), counts["failed"], time.perf_counter() - t_start, sim_s[0], timing
    )


def _live_threads(client: Any) -> int:
    try:
        return int(sum(client.nthreads().values()))
    except (OSError, TimeoutError):
        return 0


def _run_dask(
    tasks: list[ChunkTask],
    workers: int | None,
    scheduler: str | None,
    finish: Callable[[list[dict[str, Any]]], None],
    bar: Any,
) -> float:
    import dask
    from distributed import Client, KilledWorker, LocalCluster, wait

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as e:
            raise ConfigError(f"--scheduler {scheduler}: cannot connect ({e})") from None
        cluster = None
    else:
        with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
            cluster = LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address=None,
                silence_logs=logging.ERROR,
            )
            client = Client(cluster)
    try:
        t_submit = time.perf_counter()
        queue = list(tasks)
        pending: dict[Any, ChunkTask] = {}

        def top_up() -> None:
            # at most one chunk per live worker thread: nothing waits behind a running chunk on
            # a worker, so a worker's death can only be blamed on the chunk it was running
            free = _live_threads(client) - len(pending)
            while queue and free > 0:
                t = queue.pop(0)
                pending[client.submit(run_chunk, t, pure=False)] = t
                free -= 1

        while queue or pending:
            top_up()
            if not pending:
                time.sleep(0.2)  # every worker gone (a nanny restarts them)
                continue
            try:
                done = wait(list(pending), timeout=0.5, return_when="FIRST_COMPLETED").done
            except TimeoutError:  # nothing finished within 0.5 s: look at the workers again
                continue
            finished: list[list[dict[str, Any]]] = []
            for fut in done:
                task = pending.pop(fut)
                try:
                    finished.append(fut.result())
                except KilledWorker as e:
                    if task.attempt == 1:
                        log.warning("chunk from run %d: worker died, retrying once", task.runs[0][0])
                        queue.insert(0, replace(task, attempt=2))
                        continue
                    finished.append(_failed_rows(task, f"worker died on both attempts ({type(e).__name__})"))
                except Exception as e:  # noqa: BLE001 - any task error becomes failed rows
                    finished.append(_failed_rows(task, f"{type(e).__name__}: {e}"))
            top_up()  # the freed workers get their next chunk before this process writes Parquet
            for rows in finished:
                finish(rows)
                bar.update(len(rows))
        return time.perf_counter() - t_submit
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
