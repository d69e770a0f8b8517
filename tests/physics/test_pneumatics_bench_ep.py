"""The EP brake benchmark is registered, runs and reports its figures (speed is not asserted)."""

from __future__ import annotations

from hilbench.benchmarks import BENCHMARKS
from hilbench.benchmarks.ep_brakes import NAME, bench_ep_brakes
from hilbench.sim.scenario import resolve_object


def test_registered_and_reports_per_step_cost() -> None:
    assert resolve_object(BENCHMARKS[NAME]) is bench_ep_brakes
    r = bench_ep_brakes(0.5)
    assert r.name == NAME and r.warmup_s >= 0.0
    assert [f.label for f in r.figures] == [
        "µs per 1 ms step: PWM",
        "all valves closed",
        "PWM, constants once per run (as in the closed loop)",
        "PWM over 4 lanes (the studies' batched kernel), per variant-step",
    ]
    assert all(f.value > 0.0 for f in r.figures)
    assert "µs per 1 ms step" in r.line()
