"""Train-model benchmarks for :data:`hilbench.benchmarks.BENCHMARKS`.

* ``train.step``: the mechanics alone — an njit loop of ``train_step`` (1 ms steps, constant
  150 kPa(g) on every bogie and 20 kN electric demand per motor car, from 100 km/h).
* ``train.sim``: the whole model-only run of ``configs/scenarios/axle_load_80kmh.yaml``
  (per-step brake-chain inversion, sampling every 10 ms, until standstill).
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np
import numpy.typing as npt

from hilbench.benchmarks import BenchResult, Figure, run_length_s, time_best
from hilbench.config.loader import load_section
from hilbench.jit import njit
from hilbench.paths import DEFAULT_CONFIG, SCENARIO_DIR
from hilbench.physics import train as tr
from hilbench.physics.train import train_step
from hilbench.physics.train_params import Track, TrainParams
from hilbench.sim.model_only import ModelOnlyRun
from hilbench.sim.scenario import load_scenario
from hilbench.units import kmh_to_m_s, kpa_gauge_to_pa_abs

Arr = npt.NDArray[np.float64]

__all__ = ["bench_train_step", "bench_train_sim"]

STEP_S = 0.001
REPEATS = 3


@njit(cache=True)
def _loop(x: Arr, p: Arr, bc: Arr, eb: Arr, dt: float, n: int, y: Arr) -> None:
    for _ in range(n):
        train_step(x, p, bc, eb, dt, y)


def _rate_figures(sim_s: float, wall_s: float, steps: int) -> list[Figure]:
    return [
        Figure("real-time factor", sim_s / wall_s, "×", ".0f"),
        Figure("", wall_s / steps * 1e6, " µs per 1 ms step", ".2f"),
    ]


def bench_train_step(sim_seconds: float) -> BenchResult:
    params = load_section(TrainParams, DEFAULT_CONFIG, "train")
    p = tr.pack_train(params, "AW0", Track(), step_s=STEP_S)
    bc = np.full(tr.N_BOGIES, kpa_gauge_to_pa_abs(150.0))
    eb = np.full(tr.N_CARS, 20e3)
    y = np.zeros(tr.N_Y)
    v0 = kmh_to_m_s(100.0)
    t0 = time.perf_counter()
    _loop(tr.train_initial_state(p, v0), p, bc, eb, STEP_S, 1, y)
    warm = time.perf_counter() - t0
    n = max(1, int(round(sim_seconds / STEP_S)))
    wall = time_best(lambda: _loop(tr.train_initial_state(p, v0), p, bc, eb, STEP_S, n, y), REPEATS)
    return BenchResult(
        "train.step", warm, f"{n * STEP_S:g} s simulated (best of {REPEATS})", _rate_figures(n * STEP_S, wall, n)
    )


def bench_train_sim(sim_seconds: float) -> BenchResult:
    sc = load_scenario(SCENARIO_DIR / "axle_load_80kmh.yaml")  # to standstill, at most sim_seconds
    sc = dataclasses.replace(sc, time_limit_s=run_length_s(sc.time_limit_s, sc.brake_initiation_time_s, sim_seconds))
    params = load_section(TrainParams, sc.config_path, "train")
    t0 = time.perf_counter()
    warm_run = ModelOnlyRun(sc, params)
    warm_run.run()
    warm = time.perf_counter() - t0
    runs: list[ModelOnlyRun] = []

    def once() -> None:
        r = ModelOnlyRun(sc, params)
        r.run()
        runs.append(r)

    wall = time_best(once, REPEATS)
    sim_s = float(runs[-1].x[tr.X_TIME])
    return BenchResult(
        "train.sim",
        warm,
        f"{sc.name}, {sim_s:.1f} s simulated incl. set-up (best of {REPEATS})",
        _rate_figures(sim_s, wall, int(round(sim_s / sc.step_s))),
    )
