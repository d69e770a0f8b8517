"""The pneumatics benchmark runs and reports its figures (speed itself is not asserted)."""

from __future__ import annotations

from hilbench.physics.pneumatics_bench import BENCH_NAME, bench_pneumatics


def test_bench_reports_per_step_cost() -> None:
    out = bench_pneumatics(n_steps=2000, verbose=False)
    assert out["name"] == BENCH_NAME and out["steps"] == 2000
    assert out["us_per_step_pwm"] > 0.0 and out["us_per_step_hold"] > 0.0 and out["warmup_s"] >= 0.0
