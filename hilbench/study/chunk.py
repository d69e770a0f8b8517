"""One study task: a chunk of runs built, stepped together and turned into table rows.

This is the function a Dask worker (or the local runner) executes.  Closed-loop variants
go through the batched kernel (:func:`hilbench.study.kernel.step_batch`) in one compiled
call; model-only variants run one after the other through their ``hilbench sim`` runner.
A run whose parameters the loader refuses, or whose metrics cannot be computed, becomes a
``failed`` row with its error; nothing here stops the study.
"""

from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hilbench.study.spec import StudySpec

__all__ = ["FAULT_ENV", "ChunkTask", "run_chunk", "run_chunk_timed"]

FAULT_ENV = "HILBENCH_STUDY_FAULT_KILL"
"""Test hook: ``RUN_ID:MARKER[,RUN_ID:MARKER...]`` makes a Dask worker that gets run RUN_ID exit at once — once
if MARKER is a file path (created then), on every attempt if MARKER is ``always``."""

_BUILDERS: dict[str, Any] = {}
_REQS: dict[str, Any] = {}
STATUSES = ("pass", "marginal", "fail", "skipped")


@dataclass(frozen=True)
class ChunkTask:
    spec: StudySpec
    runs: tuple[tuple[int, tuple[Any, ...]], ...]
    requirements: str | None = None
    parallel: bool = False
    attempt: int = 1


class RecordPool:
    """Closed-loop record buffers (``out_y``, ``out_r``) reused from chunk to chunk.

    A runner allocates its whole record for the time limit (≈ 10 MB for a 60 s limit) and a run
    writes a fraction of it; fresh pages cost a fault each on first write, inside the kernel's
    time.  A runner of the next chunk gets a buffer pair of the same shapes back, zeroed where
    the last run wrote (so it is all zeros, as the runner's own ``np.zeros`` was)."""

    MAX = 1024  # buffer pairs kept (only the rows a run wrote are resident)

    def __init__(self) -> None:
        self.free: dict[tuple[Any, ...], list[tuple[Any, Any, int]]] = {}

    def lend(self, runner: Any) -> None:
        key = (runner.out_y.shape, runner.out_r.shape)
        if runner.rows == 0 and self.free.get(key):
            y, r, used = self.free[key].pop()
            y[:used] = 0.0
            r[:used] = 0.0
            runner.out_y, runner.out_r = y, r

    def give_back(self, runner: Any) -> None:
        key = (runner.out_y.shape, runner.out_r.shape)
        if sum(len(v) for v in self.free.values()) < self.MAX:
            self.free.setdefault(key, []).append((runner.out_y, runner.out_r, runner.rows))
        del runner.out_y, runner.out_r

    def clear(self) -> None:
        self.free.clear()


_POOL = RecordPool()
_MALLOC_TUNED = [False]


def _tune_malloc() -> None:
    """Fix glibc's mmap threshold at 1 MiB (once per process).

    glibc raises the threshold to the size of each freed mmapped block; after the first chunk
    a runner's 10 MB ``np.zeros`` then comes from the heap and is memset (≈ 8 ms a runner,
    measured) instead of mapped lazily zeroed.  No-op where there is no glibc."""
    if _MALLOC_TUNED[0]:
        return
    _MALLOC_TUNED[0] = True
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        ctypes.CDLL("libc.so.6").mallopt(-3, 1 << 20)  # M_MMAP_THRESHOLD (fixes it: no dynamic raise)
    except (OSError, AttributeError):
        pass


def _builder(spec: StudySpec) -> Any:
    from hilbench.study.variants import VariantBuilder

    key = repr(spec)
    if key not in _BUILDERS:
        _BUILDERS.clear()
        _BUILDERS[key] = VariantBuilder(spec)
    return _BUILDERS[key]


def _requirements(path: str | None) -> Any:
    if path is None:
        return None
    if path not in _REQS:
        from hilbench.report.requirements import load_requirements

        _REQS[path] = load_requirements(path)
    return _REQS[path]


def _worker_name() -> str:
    if "distributed" not in sys.modules:  # not on a Dask worker (and no 1-2 s import to find that out)
        return "local"
    try:
        from distributed import get_worker

        return str(get_worker().address)
    except (ImportError, ValueError):
        return "local"


def _fault_hook(task: ChunkTask, worker: str) -> None:
    spec = os.environ.get(FAULT_ENV)
    if not spec or worker == "local":
        return
    ids = {r for r, _ in task.runs}
    for item in spec.split(","):
        run, _, marker = item.partition(":")
        if int(run) not in ids:
            continue
        if marker != "always":
            if Path(marker).exists():
                continue
            Path(marker).write_text("killed\n", encoding="utf-8")
        os._exit(77)


def criterion_margins(reqs: Any, verdicts: list[Any]) -> dict[str, float | None]:
    """Worst (smallest) margin per criterion id over its per-bogie/per-car verdicts."""
    out: dict[str, float | None] = {}
    for c in reqs.criteria:
        ms = [
            v.margin
            for v in verdicts
            if v.margin is not None
            and (v.criterion == c.id or (v.criterion.startswith(c.id + "_") and v.criterion[len(c.id) + 1 :].isdigit()))
        ]
        out[f"margin:{c.id}"] = min(ms) if ms else None
    return out


def _worst(verdicts: list[Any]) -> str:
    for st in ("fail", "marginal", "pass"):
        if any(v.status == st for v in verdicts):
            return st
    return "skipped"


def run_chunk(task: ChunkTask) -> list[dict[str, Any]]:
    """Table rows of every run of ``task`` (never raises for a bad run)."""
    return run_chunk_timed(task)[0]


def run_chunk_timed(task: ChunkTask) -> tuple[list[dict[str, Any]], dict[str, float]]:
    """:func:`run_chunk` plus where its time went: ``build_s`` (variants and runners),
    ``kernel_s`` (the batched compiled call; ``kernel_cpu_s`` its process CPU time),
    ``metrics_s`` (model-only runs included)."""
    from hilbench.physics.train_layout import X_TIME
    from hilbench.sim.closed_loop import ClosedLoopRun
    from hilbench.study.kernel import step_batch
    from hilbench.study.metrics import run_figures, split_fast, stop_figures

    worker = _worker_name()
    _fault_hook(task, worker)
    _tune_malloc()
    spec = task.spec
    reqs = _requirements(task.requirements)
    builder = _builder(spec)
    # the compiled pass over the record for the names it computes, the report for the others
    plan, rest = split_fast(spec.metrics) if reqs is None else (None, list(spec.metrics))
    rows: dict[int, dict[str, Any]] = {}
    own: dict[int, float] = {}
    live: list[tuple[int, Any, Any]] = []
    for run_id, values in task.runs:
        t0 = time.perf_counter()
        row: dict[str, Any] = {
            "run_id": run_id,
            **dict(zip(spec.param_names, values)),
            "worker": worker,
            "attempt": task.attempt,
            "status": "ok",
            "error": None,
        }
        if spec.labels:
            row["label"] = spec.labels[run_id]
        rows[run_id] = row
        try:
            scenario, system = builder.build(values)
            from hilbench.study.variants import make_runner

            runner = make_runner(scenario, system)
            if isinstance(runner, ClosedLoopRun):
                _POOL.lend(runner)
            live.append((run_id, scenario, runner))
        except Exception as e:  # noqa: BLE001 - a bad variant is a failed row, not a failed study
            row.update(status="failed", error=f"{type(e).__name__}: {e}")
        own[run_id] = time.perf_counter() - t0
    build_s = sum(own.values())
    batch = [r for _, _, r in live if isinstance(r, ClosedLoopRun)]
    t0, c0 = time.perf_counter(), time.process_time()
    kernel_s = kernel_cpu_s = 0.0
    try:
        step_batch(batch, parallel=task.parallel)
        kernel_s, kernel_cpu_s = time.perf_counter() - t0, time.process_time() - c0
    except Exception as e:  # noqa: BLE001
        for run_id, _, r in live:
            if isinstance(r, ClosedLoopRun):
                rows[run_id].update(status="failed", error=f"batched kernel: {type(e).__name__}: {e}")
    t_metrics = time.perf_counter()
    steps = {id(r): max(r.rows, 1) for r in batch}
    total_steps = sum(steps.values()) or 1
    for run_id, scenario, runner in live:
        row = rows[run_id]
        if row["status"] != "ok":
            continue
        t0 = time.perf_counter()
        try:
            if not isinstance(runner, ClosedLoopRun):
                runner.run()
            row["sim_time_s"] = float(runner.x[X_TIME])
            fast = stop_figures(runner, plan) if plan is not None and isinstance(runner, ClosedLoopRun) else None
            if fast is None:
                figures, verdicts = run_figures(runner.recording(), scenario, spec.metrics, reqs)
            elif rest:
                figures, verdicts = run_figures(runner.recording(), scenario, rest, None)
                figures.update(fast)
            else:
                figures, verdicts = fast, list[Any]()
            row.update(figures)
            if reqs is not None:
                row["verdict"] = _worst(verdicts)
                for st in STATUSES:
                    row[f"n_{st}"] = sum(v.status == st for v in verdicts)
                row.update(criterion_margins(reqs, verdicts))
        except Exception as e:  # noqa: BLE001
            row.update(status="failed", error=f"{type(e).__name__}: {e}")
        own[run_id] += time.perf_counter() - t0
        if isinstance(runner, ClosedLoopRun):
            own[run_id] += kernel_s * steps[id(runner)] / total_steps
    if kernel_s > 0.0:  # the kernel wrote only rows [0, rows) of each record
        for r in batch:
            _POOL.give_back(r)
    for run_id, row in rows.items():
        row["wall_time_s"] = own[run_id]
    timing = {
        "build_s": build_s,
        "kernel_s": kernel_s,
        "metrics_s": time.perf_counter() - t_metrics,
        "kernel_cpu_s": kernel_cpu_s,
    }
    return [rows[r] for r, _ in task.runs], timing
