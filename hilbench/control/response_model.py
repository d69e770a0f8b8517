"""Dead-time + first-order-lag response channels of the blending state (physics.md §1.6, §3.10).

The TCU delivers its request after a dead time τ_d and a first-order lag T_e (bus cycles
and latency included in τ_d).  The blending master keeps the inputs it sent in a ring per
channel (blending state ``bs``, layout.py ``BS_*``/``BSC_*``) and runs the same discrete
model the train side uses: F[k+1] = F[k] + α·(min(F_in[k − d], cap) − F[k]),
α = 1 − e^(−Δt/T_e), d = round(τ_d/Δt).  Channel k < n_cars is car k's electric brake (cap:
the availability the TCU reports); channel n_cars is the reference response of the blended
demand, kept only as a ring (a pure delay).  As the inputs of the last d cycles are known, the response up to d cycles
ahead is exact; beyond that the newest input is extended at a given rate, and the cap at
its own measured rate.
"""

from __future__ import annotations

import math

import numpy as np

from hilbench.control.layout import (
    BS_CH0,
    BS_POS,
    BSC_CAP_PREV,
    BSC_CAP_RATE,
    BSC_MODEL,
    BSC_RING0,
    EB_RING_CAP,
    NBSC,
)
from hilbench.control.pack import P_AIR_HORIZON_K, P_CYCLE_S, P_EB_DEAD_K, P_EB_RATE_FILTER_S
from hilbench.jit import njit

__all__ = ["lag_factor", "channel_step", "channel_record", "channel_input", "channel_predict", "filtered_rate"]


@njit(cache=True, inline="always")
def lag_factor(p: np.ndarray, lag_s: float) -> float:
    """α = 1 − e^(−Δt/T) of one controller cycle for a first-order lag T (1 without a lag)."""
    return 1.0 if lag_s <= 0.0 else 1.0 - math.exp(-p[P_CYCLE_S] / lag_s)


@njit(cache=True, inline="always")
def filtered_rate(p: np.ndarray, rate: float, prev: float, now: float) -> float:
    """One update of a first-order filtered finite-difference rate [unit/s]."""
    dt = p[P_CYCLE_S]
    return rate + dt / (p[P_EB_RATE_FILTER_S] + dt) * ((now - prev) / dt - rate)


@njit(cache=True, inline="always")
def channel_step(bs: np.ndarray, p: np.ndarray, ch: int, cap: float, alpha: float) -> float:
    """Advance channel ``ch`` over the last cycle (input: the one of d + 1 cycles ago, within
    [0, cap]); tracks the cap's rate; returns the modelled response now."""
    b = BS_CH0 + ch * NBSC
    d = int(p[P_EB_DEAD_K])
    cap = max(cap, 0.0)
    bs[b + BSC_CAP_RATE] = filtered_rate(p, bs[b + BSC_CAP_RATE], bs[b + BSC_CAP_PREV], cap)
    bs[b + BSC_CAP_PREV] = cap
    u = bs[b + BSC_RING0 + (int(bs[BS_POS]) - 1 - d) % EB_RING_CAP]
    f = bs[b + BSC_MODEL]
    f += alpha * (min(u, cap) - f)
    f = min(max(f, 0.0), cap)
    bs[b + BSC_MODEL] = f
    return f


@njit(cache=True, inline="always")
def channel_record(bs: np.ndarray, ch: int, value: float) -> None:
    """Store this cycle's input of channel ``ch`` (all rings advance once per blend call)."""
    bs[BS_CH0 + ch * NBSC + BSC_RING0 + int(bs[BS_POS])] = value


@njit(cache=True, inline="always")
def channel_input(bs: np.ndarray, ch: int, offset: int) -> float:
    """Input of channel ``ch`` given ``offset`` cycles from now (≤ 0: this cycle's or earlier)."""
    return bs[BS_CH0 + ch * NBSC + BSC_RING0 + (int(bs[BS_POS]) + offset) % EB_RING_CAP]


@njit(cache=True, inline="always")
def channel_predict(bs: np.ndarray, p: np.ndarray, ch: int, alpha: float, input_rate: float, input_max: float) -> float:
    """Modelled response of channel ``ch`` ``air_response_time`` ahead: the known inputs (this
    cycle's included), then the newest one extended at ``input_rate`` within [0, input_max];
    the cap extended at its measured rate (never above its present value)."""
    b = BS_CH0 + ch * NBSC
    d = int(p[P_EB_DEAD_K])
    pos = int(bs[BS_POS])
    dt = p[P_CYCLE_S]
    newest = bs[b + BSC_RING0 + pos]
    cap0 = bs[b + BSC_CAP_PREV]
    cap_rate = min(bs[b + BSC_CAP_RATE], 0.0)
    f = bs[b + BSC_MODEL]
    for j in range(int(p[P_AIR_HORIZON_K])):
        ahead = j - d  # the input over cycle j ahead is the one given d cycles before it
        if ahead <= 0:
            u = bs[b + BSC_RING0 + (pos + ahead) % EB_RING_CAP]
        else:
            u = min(max(newest + input_rate * ahead * dt, 0.0), input_max)
        cap = max(cap0 + cap_rate * (j + 1) * dt, 0.0)
        f += alpha * (min(u, cap) - f)
        f = min(f, cap)
    return max(f, 0.0)
