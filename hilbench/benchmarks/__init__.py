"""Benchmark registry for ``hilbench benchmark``: each entry times one kernel and reports figures.

A benchmark is a function ``(sim_seconds: float) -> BenchResult`` registered in
:data:`BENCHMARKS` as ``"module:function"`` (imported lazily; add a line for a new one).  It
reports its JIT warm-up (first call: compile or on-disk cache load) separately from the
timed runs.  Figures are printed, never asserted (machine timing is noisy).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

__all__ = ["BENCHMARKS", "BenchResult", "Figure", "time_best", "pinned_to_one_core", "machine_line", "run_length_s"]

BENCHMARKS: dict[str, str] = {
    "train.step": "hilbench.benchmarks.train:bench_train_step",
    "train.sim": "hilbench.benchmarks.train:bench_train_sim",
    "ep_brakes": "hilbench.benchmarks.ep_brakes:bench_ep_brakes",  # 6 units, µs per 1 ms step
    "sim.closed_loop": "hilbench.benchmarks.closed_loop:bench_closed_loop",  # train + 6 EP + 6 BCUs
    "replay.decode": "hilbench.benchmarks.replay_decode:bench_decode",
    "replay.big_dbc": "hilbench.benchmarks.replay_big:bench_big_dbc",  # 2,000+ signals, 4 formats, vs cantools
    "cli.startup": "hilbench.benchmarks.replay_big:bench_startup",  # --help, 100-frame decode: CPU s, RSS
    "can.pc_cycle": "hilbench.benchmarks.can_session:bench_pc_cycle",  # PC CPU per 10 ms cycle, lock-step
    "control.cycle": "hilbench.benchmarks.control_cycle:bench_control_cycle",  # 6 BCUs + blending
    "layout.views": "hilbench.benchmarks.layout_views:bench_layout_views",  # named views vs index constants
    "can.lockstep": "hilbench.benchmarks.can_session:bench_lockstep",  # 60 s, six emulated BCUs
    "sim.e2e": "hilbench.benchmarks.study:bench_sim_e2e",  # hilbench sim with/without report vs its kernel
    "study.kernel": "hilbench.benchmarks.study:bench_study_kernel",  # batched, µs per variant-step
    "study.e2e": "hilbench.benchmarks.study:bench_study_e2e",  # 1,000 variants, one core, file to parquet
    "study.dask": "hilbench.benchmarks.study:bench_study_dask",  # LocalCluster 2 workers vs 1
    "calibrate.valve_test": "hilbench.benchmarks.calibrate:bench_calibrate_valve_test",  # 4-parameter fit
}


@dataclass(frozen=True, slots=True)
class Figure:
    label: str
    value: float
    unit: str
    fmt: str = ".3g"

    def __str__(self) -> str:
        value = f"{format(self.value, self.fmt)}{self.unit}"
        return f"{self.label} {value}" if self.label else value


@dataclass(frozen=True, slots=True)
class BenchResult:
    name: str
    warmup_s: float
    """First call (JIT compile or cache load), s."""
    what: str
    """What was timed, e.g. '60 s simulated, best of 3'."""
    figures: list[Figure] = field(default_factory=list)

    def line(self) -> str:
        figs = ", ".join(str(f) for f in self.figures)
        return f"{self.name:<12} warm-up {self.warmup_s:.2f} s | {self.what}: {figs}"


def run_length_s(scenario_limit_s: float, brake_initiation_s: float, sim_seconds: float) -> float:
    """Time limit of a scenario-length benchmark: its own (it stops at standstill first), at
    most ``sim_seconds``, and at least 0.5 s past brake initiation (a smoke run stays valid)."""
    return max(brake_initiation_s + 0.5, min(scenario_limit_s, sim_seconds))


def time_best(fn: Callable[[], object], repeats: int) -> float:
    """Best wall time of ``repeats`` calls of ``fn`` (s)."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


@contextmanager
def pinned_to_one_core() -> Iterator[int | None]:
    """Run the block on one CPU (the first allowed one); yields it, or None if not supported."""
    if not hasattr(os, "sched_getaffinity"):
        yield None
        return
    old = os.sched_getaffinity(0)
    cpu = min(old)
    os.sched_setaffinity(0, {cpu})
    try:
        yield cpu
    finally:
        os.sched_setaffinity(0, old)


def machine_line() -> str:
    import platform  # here: its import compiles ~30 regular expressions (0.1 s of `hilbench --help`)

    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} CPUs, Python {platform.python_version()}"
