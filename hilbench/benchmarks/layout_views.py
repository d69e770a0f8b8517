"""Named njit views vs index constants inside the kernels (for ``hilbench bench``).

An njit view (``train_output_view_jit(y)``, ``bogie_params(p)``) is a NamedTuple of array
views: building one costs a slice and a reference count per field.  This times both forms of
two readers side by side, alternating, in one process:

* the train-signal wiring ``train_signals`` (one call per control cycle, a loop over the
  bogies): it reads ``train_output_view_jit(y)``; the reference is the by-index code it replaced;
* the target-pressure inversion (``target_pressure_pa``, several calls per BCU and cycle, four
  parameters each): the kernel keeps ``p[bogie_base(p, b) + PB_GAIN]``; the reference here reads
  ``bogie_params(p).gain[b]`` — the cost that keeps views out of per-element helpers.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

import numpy as np

from hilbench.control.inputs import N_TS, TS_AIR_SPRING_PA, TS_AXLE0_M_S, TS_AXLE1_M_S, TS_REF_M_S, train_signals
from hilbench.control.pack import (
    P_P_ATM,
    bogie_params,
    pack_control,
)
from hilbench.control.valves import target_pressure_pa
from hilbench.jit import njit
from hilbench.physics.train_layout import N_AXLES, N_BOGIES, N_Y, Y_AIR_SPRING_P0, Y_AXLE_SPEED0

if TYPE_CHECKING:
    from hilbench.benchmarks import BenchResult

__all__ = ["bench_layout_views", "time_views"]


@njit(cache=True)
def _signals_by_index(y: np.ndarray, out: np.ndarray, n: int) -> float:
    acc = 0.0
    for i in range(n):
        y[Y_AXLE_SPEED0 + i % N_AXLES] += 1e-6  # a changing input: nothing to hoist
        vref = 0.0
        for a in range(N_AXLES):
            vref = max(vref, y[Y_AXLE_SPEED0 + a])
        for b in range(N_BOGIES):
            out[b, TS_AXLE0_M_S] = y[Y_AXLE_SPEED0 + 2 * b]
            out[b, TS_AXLE1_M_S] = y[Y_AXLE_SPEED0 + 2 * b + 1]
            out[b, TS_REF_M_S] = vref
            out[b, TS_AIR_SPRING_PA] = y[Y_AIR_SPRING_P0 + b // 2]
        acc += vref + out[i % N_BOGIES, TS_AXLE1_M_S]
    return acc


@njit(cache=True)
def _signals_by_view(y: np.ndarray, out: np.ndarray, n: int) -> float:
    acc = 0.0
    for i in range(n):
        y[Y_AXLE_SPEED0 + i % N_AXLES] += 1e-6
        acc += train_signals(y, out) + out[i % N_BOGIES, TS_AXLE1_M_S]
    return acc


@njit(cache=True)  # as target_pressure_pa: a call, not inlined
def _target_by_view(p: np.ndarray, bogie: int, force_n: float, speed_m_s: float) -> float:
    b = bogie_params(p)
    gain = b.gain[bogie]
    if speed_m_s >= 0.0:
        gain *= min(1.3, max(0.7, 1.0 + b.mu_slope[bogie] * (speed_m_s - b.mu_v_nom_m_s[bogie])))
    return float(p[P_P_ATM] + (force_n / gain + b.spring_n[bogie]) / b.area_m2[bogie])


@njit(cache=True)
def _targets_by_index(p: np.ndarray, n: int) -> float:
    acc = 0.0
    for i in range(n):
        acc += target_pressure_pa(p, i % 6, 1e3 + i % 997, 0.01 * (i % 3000))
    return acc


@njit(cache=True)
def _targets_by_view(p: np.ndarray, n: int) -> float:
    acc = 0.0
    for i in range(n):
        acc += _target_by_view(p, i % 6, 1e3 + i % 997, 0.01 * (i % 3000))
    return acc


def time_views(n: int, rounds: int = 5) -> dict[str, float]:
    """ns per call of each reader by index and by view (best of ``rounds`` alternating rounds);
    the two forms must agree exactly (same arithmetic on the same elements)."""
    from hilbench.paths import DEFAULT_CONFIG
    from hilbench.system import brake_chain, load_system

    system = load_system(DEFAULT_CONFIG)
    p = pack_control(system.control, brake_chain(system))
    rng = np.random.default_rng(1)
    y0 = rng.uniform(1.0, 20.0, N_Y)
    out = np.zeros((N_BOGIES, N_TS))
    t0 = time.perf_counter()
    check = (
        _signals_by_index(y0.copy(), out, 3),
        _signals_by_view(y0.copy(), out, 3),
        _targets_by_index(p, 50),
        _targets_by_view(p, 50),
    )
    warmup_s = time.perf_counter() - t0
    if check[0] != check[1] or check[2] != check[3]:
        raise RuntimeError(f"views and index constants disagree: {check}")
    best = {"signals_index": np.inf, "signals_view": np.inf, "target_index": np.inf, "target_view": np.inf}
    for _ in range(rounds):
        for key, m in (("signals_index", n), ("signals_view", n), ("target_index", 10 * n), ("target_view", 10 * n)):
            y = y0.copy()
            t0 = time.perf_counter()
            if key == "signals_index":
                _signals_by_index(y, out, m)
            elif key == "signals_view":
                _signals_by_view(y, out, m)
            elif key == "target_index":
                _targets_by_index(p, m)
            else:
                _targets_by_view(p, m)
            best[key] = min(best[key], (time.perf_counter() - t0) / m * 1e9)
    return {"warmup_s": warmup_s, **best}


def bench_layout_views(sim_seconds: float) -> BenchResult:
    """Registered as ``layout.views``: one train_signals call per simulated 10 ms cycle and ten
    target-pressure inversions, by index constants and by named views."""
    from hilbench.benchmarks import BenchResult, Figure

    n = max(100, int(round(sim_seconds / 0.010)) * 20)
    r = time_views(n)
    return BenchResult(
        "layout.views",
        r["warmup_s"],
        f"{n} train_signals, {10 * n} target_pressure_pa calls, index vs view, best of 5 alternating",
        [
            Figure("train_signals by index", r["signals_index"], " ns", ".1f"),
            Figure("by view", r["signals_view"], " ns", ".1f"),
            Figure("view/index", r["signals_view"] / r["signals_index"], "", ".3f"),
            Figure("target_pressure by index", r["target_index"], " ns", ".2f"),
            Figure("by view", r["target_view"], " ns", ".2f"),
            Figure("view/index", r["target_view"] / r["target_index"], "", ".3f"),
        ],
    )
