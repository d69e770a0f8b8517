"""Cost of the brake-control logic: one 10 ms cycle of six BCUs + blending (for ``hilbench bench``)."""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

import numpy as np

from hilbench.control.bcu import bcu_init
from hilbench.control.blending import blend_init
from hilbench.control.brake_chain import BrakeChain
from hilbench.control.cycle import control_cycle
from hilbench.control.layout import (
    MODE_SERVICE,
    N_U,
    N_Y,
    U_AIR_SPRING_PA,
    U_AXLE_SPEED0_M_S,
    U_AXLE_SPEED1_M_S,
    U_BLENDED,
    U_DEMAND_M_S2,
    U_INPUTS_VALID,
    U_MODE,
    U_REF_SPEED_M_S,
    U_V1_PRESSURE_PA,
    Y_TARGET_PA,
)
from hilbench.control.pack import pack_control
from hilbench.control.params import ControlParams
from hilbench.jit import njit
from hilbench.units import P_ATM_PA

__all__ = ["bench_control"]


@njit(cache=True)
def _run(s: np.ndarray, p: np.ndarray, u: np.ndarray, y: np.ndarray, n: int, dt_s: float) -> float:
    """n cycles of a blended stop from 20 m/s; V1 follows the target (a stand-in, not a plant)."""
    n_cars = s.shape[0] // 2
    avail = np.full(n_cars, 70e3)
    achieved = np.zeros(n_cars)
    air = np.zeros(s.shape[0])
    e = np.zeros(n_cars)
    bs = blend_init(p)
    v = 20.0
    for _ in range(n):
        for b in range(s.shape[0]):
            u[b, U_REF_SPEED_M_S] = v
            u[b, U_AXLE_SPEED0_M_S] = v
            u[b, U_AXLE_SPEED1_M_S] = v
        control_cycle(s, p, u, y, bs, avail, achieved, v, air, e, dt_s)
        for k in range(n_cars):
            achieved[k] = e[k]
        for b in range(s.shape[0]):
            u[b, U_V1_PRESSURE_PA] += 0.2 * (y[b, Y_TARGET_PA] - u[b, U_V1_PRESSURE_PA])
        v = max(v - 0.7 * dt_s, 0.0)
    return v


def bench_control(params: ControlParams, chain: BrakeChain, n_cycles: int = 50_000) -> dict[str, float]:
    """µs per controller cycle for the whole train (JIT warm-up excluded and reported)."""
    p = pack_control(params, chain)
    n_bogies = len(chain.bogies)

    def fresh() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s = np.stack([bcu_init(p, b) for b in range(n_bogies)])
        u = np.zeros((n_bogies, N_U))
        u[:, U_MODE], u[:, U_DEMAND_M_S2], u[:, U_BLENDED], u[:, U_INPUTS_VALID] = MODE_SERVICE, 0.7, 1.0, 1.0
        for b in range(n_bogies):
            u[b, U_AIR_SPRING_PA] = chain.cars[b // 2].air_spring_aw0_pa
        u[:, U_V1_PRESSURE_PA] = P_ATM_PA
        return s, u, np.zeros((n_bogies, N_Y))

    t0 = time.perf_counter()
    s, u, y = fresh()
    _run(s, p, u, y, 10, params.cycle_s)
    warmup_s = time.perf_counter() - t0
    s, u, y = fresh()
    t0 = time.perf_counter()
    _run(s, p, u, y, n_cycles, params.cycle_s)
    elapsed = time.perf_counter() - t0
    per_cycle_us = elapsed / n_cycles * 1e6
    return {
        "jit_warmup_s": warmup_s,
        "per_cycle_us": per_cycle_us,
        "real_time_factor": params.cycle_s / (elapsed / n_cycles),
    }


if TYPE_CHECKING:
    from hilbench.benchmarks import BenchResult


def bench_control_cycle(sim_seconds: float) -> BenchResult:
    """Registered as ``control.cycle``: six BCUs + blending, one 10 ms cycle each call."""
    from hilbench.benchmarks import BenchResult, Figure
    from hilbench.paths import DEFAULT_CONFIG
    from hilbench.system import brake_chain, load_system

    system = load_system(DEFAULT_CONFIG)
    chain = brake_chain(system)
    n_cycles = max(10, int(round(sim_seconds / system.control.cycle_s)))
    r = bench_control(system.control, chain, n_cycles)
    return BenchResult(
        "control.cycle",
        r["jit_warmup_s"],
        f"{n_cycles} cycles of 6 BCUs + blending (the controller logic alone)",
        [
            Figure("", r["per_cycle_us"], " µs per 10 ms cycle", ".2f"),
            Figure("real-time factor", r["real_time_factor"], "×", ".0f"),
        ],
    )
