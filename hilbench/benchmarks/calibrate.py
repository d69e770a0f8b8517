"""Calibration benchmark for :data:`hilbench.benchmarks.BENCHMARKS`.

``calibrate.valve_test``: the 4-parameter fit of the PWM valve test (12 pulses, 19.3 s; inlet
and tube Ø, V1 volume, BC heat transfer) to a synthetic record (known values + 1 % full-scale
noise), from starts 30 % off, one job (the benchmark verb pins one core).  Timed: the fit from
its first simulation to its last (model set-up and record reading excluded, reported apart).
Goal (issue 10): ≤ 60 simulations and ≤ 2 minutes wall.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from hilbench.benchmarks import BenchResult, Figure

__all__ = ["bench_calibrate_valve_test"]


def bench_calibrate_valve_test(sim_seconds: float) -> BenchResult:
    del sim_seconds  # the record defines the length
    from hilbench.calibrate.fit import run_fit
    from hilbench.calibrate.records import RecordOptions
    from hilbench.calibrate.run import prepare
    from hilbench.calibrate.study import RecordEntry
    from hilbench.calibrate.synthetic import (
        STARTS_4,
        TRUE_4,
        VALVE_TEST,
        config_with,
        synthetic_record,
    )

    with tempfile.TemporaryDirectory(prefix="hilbench-bench-cal-") as tmp:
        d = Path(tmp)
        t0 = time.perf_counter()
        synthetic_record(d / "record.csv", TRUE_4, noise_fraction=0.01, seed=11)  # compiles the kernel
        warm = time.perf_counter() - t0
        cfg = config_with(d / "starts.yaml", STARTS_4)
        t1 = time.perf_counter()
        cal = prepare(VALVE_TEST, [RecordEntry(d / "record.csv", RecordOptions())], list(TRUE_4), d / "out", config=cfg)
        setup = time.perf_counter() - t1
        fit = run_fit(cal.model, cal.layout, jobs=1)
    worst = max(abs(x / t - 1.0) for x, t in zip(fit.x, TRUE_4.values()))
    return BenchResult(
        "calibrate.valve_test",
        warm,
        f"4-parameter fit of the PWM valve test, {fit.r.size} residuals, 1 job "
        f"({'converged' if fit.converged else 'NOT converged'})",
        [
            Figure("simulations", fit.simulations, "", ".0f"),
            Figure("fit wall", fit.wall_s, " s", ".1f"),
            Figure("per simulation", 1e3 * fit.wall_s / max(fit.simulations, 1), " ms", ".0f"),
            Figure("set-up", setup, " s", ".2f"),
            Figure("worst |fitted/true − 1|", 100 * worst, " %", ".2f"),
        ],
    )
