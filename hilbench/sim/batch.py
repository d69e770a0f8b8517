"""Several ``hilbench sim`` sessions in a row (or in a process pool), each with its report.

Used by ``hilbench sim A.yaml B.yaml ...`` and ``hilbench sweep``.  A job is a scenario file
and the session folder it writes; the caller validates every job before the first runs
(:func:`validate_scenario`).  :func:`run_batch` yields the outcomes as the runs finish and
stops after a run that a signal interrupted (that run's folder is complete up to then,
``complete: false``), so Ctrl-C ends the whole batch, not just the current session.

With ``n_procs > 1`` the runs go to a ``fork`` process pool: the workers inherit the JIT-
compiled kernels of the parent (which compiled them while validating); they ignore SIGINT
while idle and take it as a clean stop of the session they are running.
"""

from __future__ import annotations

import multiprocessing
import os
import re
import signal
from collections.abc import Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from pathlib import Path
from typing import Any, NamedTuple

from hilbench.sim.scenario import Scenario, load_scenario, resolve_object

__all__ = [
    "BatchJob",
    "Outcome",
    "VERDICT_STATUSES",
    "folder_name",
    "validate_scenario",
    "run_job",
    "run_batch",
    "signal_exit_code",
]

VERDICT_STATUSES = ("pass", "marginal", "fail", "skipped")
_UNSAFE = re.compile(r"[^A-Za-z0-9._=,+\-\[\]]")


class BatchJob(NamedTuple):
    index: int  # type: ignore[assignment]  # NamedTuple field shadows tuple.index (fine at runtime)
    scenario_file: str
    folder: str


class Outcome(NamedTuple):
    index: int  # type: ignore[assignment]  # NamedTuple field shadows tuple.index (fine at runtime)
    folder: str
    summary: dict[str, Any]
    counts: dict[str, int] | None
    """Verdicts per status (:data:`VERDICT_STATUSES`); None without a report."""
    exit_code: int
    """The report's exit code (1: a criterion failed), 0 without a report."""
    report_line: str | None


def folder_name(text: str) -> str:
    """``text`` as one path component: characters other than ``A-Za-z0-9._=,+-[]`` become ``_``."""
    name = _UNSAFE.sub("_", text)
    return "_" if name in ("", ".", "..") else name


def validate_scenario(scenario: Scenario) -> None:
    """Build the scenario's runner once: loads and checks every config section it uses.

    :raises ConfigError: as the run itself would, before anything is written.
    """
    resolve_object(type(scenario.brake).RUNNER)(scenario)


def run_job(job: BatchJob, requirements: str | None, report: bool = True) -> Outcome:
    """Run one session (and its report); the folder is written even if the run fails."""
    from hilbench.sim.session import run_loaded

    summary = run_loaded(load_scenario(job.scenario_file), job.folder, scenario_file=job.scenario_file)
    if not report:
        return Outcome(job.index, job.folder, summary, None, 0, None)
    from hilbench.report import write_report

    r = write_report(job.folder, requirements)
    return Outcome(job.index, job.folder, summary, {s: r.count(s) for s in VERDICT_STATUSES}, r.exit_code, r.line())


def signal_exit_code(summary: dict[str, Any]) -> int | None:
    """128 + signal number when a signal ended the run (``summary["interrupted"]``) or arrived since
    (during its write-out), else None."""
    from hilbench.interrupt import exit_code

    name = summary.get("interrupted")
    if not name:
        return exit_code()
    try:
        return 128 + int(signal.Signals[name])
    except KeyError:
        return 130


def _ignore_sigint() -> None:
    from hilbench.interrupt import reset_in_child

    reset_in_child(signal.SIG_IGN)


def run_batch(
    jobs: Sequence[BatchJob], *, requirements: str | Path | None = None, report: bool = True, n_procs: int = 1
) -> Iterator[Outcome]:
    """Run ``jobs``; yield each :class:`Outcome` as it finishes (in job order when ``n_procs`` is 1)."""
    req = None if requirements is None else str(requirements)
    if n_procs <= 1 or len(jobs) <= 1:
        for job in jobs:
            out = run_job(job, req, report)
            yield out
            if signal_exit_code(out.summary) is not None:
                return
        return
    ctx = multiprocessing.get_context("fork")
    pool = ProcessPoolExecutor(max_workers=min(n_procs, len(jobs)), mp_context=ctx, initializer=_ignore_sigint)
    pending: set[Future[Outcome]] = set()
    queue = iter(jobs)

    def refill() -> None:
        for job in queue:
            pending.add(pool.submit(run_job, job, req, report))
            if len(pending) >= n_procs:
                break

    try:
        refill()
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            stop = False
            for fut in done:
                out = fut.result()
                stop = stop or signal_exit_code(out.summary) is not None
                yield out
            if stop:
                return
            refill()
    except KeyboardInterrupt:
        _interrupt_workers(pool)  # SIGINT reached only this process (else the workers have it too)
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _interrupt_workers(pool: ProcessPoolExecutor) -> None:
    """SIGINT to this pool's worker processes: a running session stops cleanly, an idle one ignores it."""
    for proc in list((getattr(pool, "_processes", None) or {}).values()):
        try:
            os.kill(proc.pid, signal.SIGINT)
        except (ProcessLookupError, AttributeError):
            pass
