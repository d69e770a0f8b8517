"""Closed-loop virtual-prototype benchmark for :data:`hilbench.benchmarks.BENCHMARKS`.

``sim.closed_loop``: the whole ``hilbench sim`` run of ``configs/scenarios/ep_compound_45kmh.yaml``
(train + six EP brakes with their pneumatic sub-steps + six BCUs and the train-level blending
every 10 ms + sampling), set-up included, until standstill.  Goal: ≥ 200× real time.
"""

from __future__ import annotations

import dataclasses
import time

from hilbench.benchmarks import BenchResult, Figure, run_length_s, time_best
from hilbench.benchmarks.train import _rate_figures
from hilbench.paths import SCENARIO_DIR
from hilbench.physics import train as tr
from hilbench.sim.closed_loop import ClosedLoopRun
from hilbench.sim.scenario import load_scenario
from hilbench.system import load_system

__all__ = ["bench_closed_loop"]

REPEATS = 3


def bench_closed_loop(sim_seconds: float) -> BenchResult:
    sc = load_scenario(SCENARIO_DIR / "ep_compound_45kmh.yaml")  # to standstill, at most sim_seconds
    sc = dataclasses.replace(sc, time_limit_s=run_length_s(sc.time_limit_s, sc.brake_initiation_time_s, sim_seconds))
    system = load_system(sc.config_path)
    t0 = time.perf_counter()
    ClosedLoopRun(sc, system).run()
    warm = time.perf_counter() - t0
    runs: list[ClosedLoopRun] = []

    def once() -> None:
        r = ClosedLoopRun(sc, system)
        r.run()
        runs.append(r)

    cpu_best = float("inf")

    def timed() -> None:
        c0 = time.process_time()
        once()
        nonlocal cpu_best
        cpu_best = min(cpu_best, time.process_time() - c0)

    wall = time_best(timed, REPEATS)
    sim_s = float(runs[-1].x[tr.X_TIME])
    steps = int(round(sim_s / sc.step_s))
    figures = _rate_figures(sim_s, wall, steps)
    figures.append(Figure("on process CPU time", sim_s / cpu_best, "× real time", ".0f"))
    return BenchResult(
        "sim.closed_loop",
        warm,
        f"{sc.name}: train + 6 EP brakes + 6 BCUs, {sim_s:.1f} s simulated incl. set-up "
        f"(best of {REPEATS}, wall clock)",
        figures,
    )
