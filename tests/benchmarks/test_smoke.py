"""Every registered benchmark runs (tiny size) and reports finite figures.

Smoke only: the figures are timings and are printed by ``hilbench benchmark``, never asserted.
"""

from __future__ import annotations

import math

import pytest

from hilbench.benchmarks import BENCHMARKS, BenchResult, run_length_s
from hilbench.sim.scenario import resolve_object

TINY_SIM_S = 0.05


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(BENCHMARKS))
def test_registered_benchmark_runs(name: str) -> None:
    result = resolve_object(BENCHMARKS[name])(TINY_SIM_S)
    assert isinstance(result, BenchResult) and result.name == name
    assert result.figures and result.what
    assert math.isfinite(result.warmup_s) and result.warmup_s >= 0.0
    assert all(math.isfinite(f.value) for f in result.figures), result.line()
    print(result.line())


def test_every_benchmark_module_is_registered() -> None:
    """A ``bench_*`` function in hilbench/benchmarks that is not in BENCHMARKS never runs."""
    import importlib
    import inspect
    import pkgutil

    import hilbench.benchmarks as pkg

    registered = set(BENCHMARKS.values())
    found = set()
    for mod in pkgutil.iter_modules(pkg.__path__):
        m = importlib.import_module(f"{pkg.__name__}.{mod.name}")
        for fname, fn in inspect.getmembers(m, inspect.isfunction):
            if (
                fname.startswith("bench_")
                and fn.__module__ == m.__name__
                and list(inspect.signature(fn).parameters)[:1] == ["sim_seconds"]
            ):
                found.add(f"{m.__name__}:{fname}")
    assert found <= registered, sorted(found - registered)


def test_run_length_caps_at_sim_seconds_and_stays_past_initiation() -> None:
    assert run_length_s(120.0, 1.0, 60.0) == 60.0
    assert run_length_s(30.0, 1.0, 60.0) == 30.0
    assert run_length_s(120.0, 1.0, 0.05) == 1.5
