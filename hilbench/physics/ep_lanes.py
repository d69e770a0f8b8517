"""The EP kernel over ``LANES`` variants side by side: the batched studies' pneumatics.

One call of :func:`ep_advance_lanes` advances the EP brakes of ``LANES`` variants (each its
own parameters, valve commands and constants) by one step, with the sub-step functions of
:mod:`hilbench.physics.pneumatics_substep` — the ones :func:`~hilbench.physics.pneumatics.ep_advance`
runs for one variant — in lane addressing (slot ``s`` of lane ``l`` at ``a[s*LANES + l]``) and
the lane loop innermost, which LLVM compiles to SIMD instructions (AVX2: 4 doubles per
instruction).  What makes it vectorise, each one necessary (measured 2026-12-24 on probes):

* every block the lane loop writes is its own array argument, and the kernel is compiled with
  ``noalias`` arguments (:data:`hilbench.jit.NOALIAS`): the accumulators and time ``xa``, the
  units ``xu``, the reservoirs ``xr``, the draw scratch ``scratch``; a unit's block is a
  slice of ``xu`` taken outside the lane loop (two views of one array written in the loop
  need run-time overlap checks, and LLVM gives up: "too many memory checks needed");
* ``LANES`` is a compile-time constant, so the offsets between slots are known;
* the bodies store unconditionally and take only ``llvm.sqrt`` square roots.

No fast-math flags here or in ``ep_advance``: a lane computes bit for bit what the 1-D kernel
computes for that variant (``tests/physics/test_ep_lanes.py``), so a batched study gives the
one-at-a-time results exactly.  The sub-step count and length must be equal in all lanes
(:func:`lane_key`); the other constants are per lane (rows of ``k``, filled by
:func:`put_lane`).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from hilbench.jit import NOALIAS, njit
from hilbench.physics.pneumatics_layout import (
    P_DUMP_DEAD,
    P_EX_DEAD,
    P_IN_DEAD,
    P_N,
    P_N_RES,
    P_N_UNITS,
    P_UNITS_PER_RES,
    R_P,
    R_T,
    RX_N,
    U_DUMP_OPEN,
    U_EX_OPEN,
    U_IN_OPEN,
    U_P1,
    U_P2,
    UX_N,
    X_TIME_S,
    X_UNIT0,
)
from hilbench.physics.pneumatics_substep import reservoir_substep, unit_substep, valve_update

__all__ = [
    "LANES",
    "N_K",
    "EpLanes",
    "ep_advance_lanes",
    "lane_key",
    "put_lane",
    "get_lane",
    "lanes_bc_pressure_pa",
    "lanes_v1_pressure_pa",
]

LANES = 4
"""Variants per call: one AVX2 register of doubles."""

# rows of k: the fields of ``ep_step_consts``'s tuple, in its order
K_NSUB, K_H, K_C1, K_KQ1, K_KQ2, K_KQR, K_A_IN, K_A_EX, K_A_DUMP, K_GRH, K_G1_V1, K_INV_AREA, K_CR, K_G1_VR = range(14)
N_K = 14
S_DM, S_DE = 0, 1  # scratch rows: a reservoir's draw in the current sub-step ...
S_IN, S_EX, S_DUMP = 2, 3, 4  # ... and a unit's valve openings
N_S = 5


class EpLanes:
    """The lane arrays of ``LANES`` EP groups of ``n_units`` units and ``n_res`` reservoirs."""

    def __init__(self, n_units: int, n_res: int) -> None:
        w = LANES
        self.n_units, self.n_res = n_units, n_res
        self.xa = np.zeros(X_UNIT0 * w)
        self.xu = np.zeros(n_units * UX_N * w)
        self.xr = np.zeros(n_res * RX_N * w)
        self.p = np.zeros(P_N * w)
        self.k = np.zeros(N_K * w)
        self.scratch = np.zeros(N_S * w)
        self.inlet = np.zeros(n_units * w)
        self.exhaust = np.zeros(n_units * w)


def lane_key(p: np.ndarray, k: tuple[float, ...]) -> tuple[int, int, int, float]:
    """What must be equal in all lanes of one call: units, units per reservoir, sub-steps, sub-step length."""
    return int(p[P_N_UNITS]), int(p[P_UNITS_PER_RES]), int(k[K_NSUB]), float(k[K_H])


@njit(cache=True, inline="always")
def put_lane(
    x: np.ndarray,
    p: np.ndarray,
    k: np.ndarray,
    lane: int,
    xa: np.ndarray,
    xu: np.ndarray,
    xr: np.ndarray,
    pl: np.ndarray,
    kl: np.ndarray,
) -> None:
    """Copy one variant's 1-D EP state ``x``, parameters ``p`` and constants tuple ``k`` into ``lane``."""
    w = LANES
    for j in range(X_UNIT0):
        xa[j * w + lane] = x[j]
    for j in range(xu.shape[0] // w):
        xu[j * w + lane] = x[X_UNIT0 + j]
    rb = X_UNIT0 + xu.shape[0] // w
    for j in range(xr.shape[0] // w):
        xr[j * w + lane] = x[rb + j]
    for j in range(P_N):
        pl[j * w + lane] = p[j]
    nsub, h, c1, kq1, kq2, kqr, a_in, a_ex, a_dump, grh, g1_v1, inv_area, cr, g1_vr = k
    kl[K_NSUB * w + lane] = nsub
    kl[K_H * w + lane] = h
    kl[K_C1 * w + lane] = c1
    kl[K_KQ1 * w + lane] = kq1
    kl[K_KQ2 * w + lane] = kq2
    kl[K_KQR * w + lane] = kqr
    kl[K_A_IN * w + lane] = a_in
    kl[K_A_EX * w + lane] = a_ex
    kl[K_A_DUMP * w + lane] = a_dump
    kl[K_GRH * w + lane] = grh
    kl[K_G1_V1 * w + lane] = g1_v1
    kl[K_INV_AREA * w + lane] = inv_area
    kl[K_CR * w + lane] = cr
    kl[K_G1_VR * w + lane] = g1_vr


@njit(cache=True, inline="always")
def get_lane(xa: np.ndarray, xu: np.ndarray, xr: np.ndarray, lane: int, x: np.ndarray) -> None:
    """Copy ``lane``'s state back into a 1-D EP state ``x``."""
    w = LANES
    for j in range(X_UNIT0):
        x[j] = xa[j * w + lane]
    for j in range(xu.shape[0] // w):
        x[X_UNIT0 + j] = xu[j * w + lane]
    rb = X_UNIT0 + xu.shape[0] // w
    for j in range(xr.shape[0] // w):
        x[rb + j] = xr[j * w + lane]


@njit(cache=True, inline="always")
def lanes_bc_pressure_pa(xu: npt.NDArray[np.float64], unit: int, lane: int) -> float:
    """Brake-cylinder pressure of ``unit`` in ``lane`` [Pa abs]."""
    return float(xu[(unit * UX_N + U_P2) * LANES + lane])


@njit(cache=True, inline="always")
def lanes_v1_pressure_pa(xu: npt.NDArray[np.float64], unit: int, lane: int) -> float:
    """Output-chamber (sensor) pressure of ``unit`` in ``lane`` [Pa abs]."""
    return float(xu[(unit * UX_N + U_P1) * LANES + lane])


@njit(cache=True, inline="always")
def _units(
    xui: np.ndarray,
    xrg: np.ndarray,
    p: np.ndarray,
    k: np.ndarray,
    xa: np.ndarray,
    scratch: np.ndarray,
    h: float,
    with_in: bool,
    with_out: bool,
    with_res: bool,
) -> None:
    """One unit's sub-step in every lane (valve openings in ``scratch``); ``with_in``/``with_out``:
    compile-time constants, see :func:`~hilbench.physics.pneumatics_substep.unit_substep`;
    ``with_res`` (the group's last unit): then its reservoir's sub-step, in the same lane loop
    (a loop of its own is not vectorised: LLVM unrolls it, or with a run-time trip count finds
    it "not beneficial")."""
    w = LANES
    for lane in range(w):
        dmi, dei = unit_substep(
            xui, w, lane, p, xa, xrg[R_P * w + lane], xrg[R_T * w + lane], scratch[S_IN * w + lane],
            scratch[S_EX * w + lane], scratch[S_DUMP * w + lane], h, k[K_C1 * w + lane], k[K_KQ1 * w + lane],
            k[K_KQ2 * w + lane], k[K_GRH * w + lane], k[K_G1_V1 * w + lane], k[K_INV_AREA * w + lane], with_in,
            with_out,
        )  # fmt: skip
        scratch[S_DM * w + lane] += dmi
        scratch[S_DE * w + lane] += dei
        if with_res:
            reservoir_substep(
                xrg, w, lane, p, xa, scratch[S_DM * w + lane], scratch[S_DE * w + lane], h, k[K_KQR * w + lane],
                k[K_CR * w + lane], k[K_G1_VR * w + lane],
            )  # fmt: skip


@njit(cache=True, inline="always")
def _dispatch(
    xui: np.ndarray,
    xrg: np.ndarray,
    p: np.ndarray,
    k: np.ndarray,
    xa: np.ndarray,
    scratch: np.ndarray,
    h: float,
    any_in: bool,
    any_out: bool,
    with_res: bool,
) -> None:
    """:func:`_units` compiled for what is open in some lane (``with_res`` a compile-time constant)."""
    if any_in:
        if any_out:
            _units(xui, xrg, p, k, xa, scratch, h, True, True, with_res)
        else:
            _units(xui, xrg, p, k, xa, scratch, h, True, False, with_res)
    elif any_out:
        _units(xui, xrg, p, k, xa, scratch, h, False, True, with_res)
    else:
        _units(xui, xrg, p, k, xa, scratch, h, False, False, with_res)


@njit(cache=True, _nrt=False, error_model="numpy", **NOALIAS)
def ep_advance_lanes(
    xa: np.ndarray,
    xu: np.ndarray,
    xr: np.ndarray,
    p: np.ndarray,
    k: np.ndarray,
    scratch: np.ndarray,
    n_units: int,
    inlet_cmd: np.ndarray,
    exhaust_cmd: np.ndarray,
    dt_s: float,
) -> None:
    """Advance every lane by ``dt_s`` (``ep_advance`` of each lane's variant; arrays: :class:`EpLanes`).

    Valve commands ``inlet_cmd[i*LANES + l]``, ``exhaust_cmd[i*LANES + l]`` (0/1/2 as ``ep_step``).
    The arrays must not overlap (``noalias``)."""
    w = LANES
    nsub = int(k[K_NSUB * w])
    h = k[K_H * w]
    upr = int(p[P_UNITS_PER_RES * w])
    n_res = int(p[P_N_RES * w])
    for _ in range(nsub):
        for g in range(n_res):
            xrg = xr[g * RX_N * w : (g + 1) * RX_N * w]
            for lane in range(w):
                scratch[S_DM * w + lane] = 0.0
                scratch[S_DE * w + lane] = 0.0
            last = min((g + 1) * upr, n_units) - 1
            for i in range(g * upr, last + 1):
                xui = xu[i * UX_N * w : (i + 1) * UX_N * w]
                any_in = False
                any_out = False
                for lane in range(w):
                    c_in = inlet_cmd[i * w + lane]
                    c_ex = exhaust_cmd[i * w + lane]
                    s_in = valve_update(xui, U_IN_OPEN, w, lane, c_in, h, p[P_IN_DEAD * w + lane], k[K_A_IN * w + lane])
                    s_ex = valve_update(xui, U_EX_OPEN, w, lane, c_ex, h, p[P_EX_DEAD * w + lane], k[K_A_EX * w + lane])
                    s_dump = valve_update(
                        xui, U_DUMP_OPEN, w, lane, 1.0 if c_ex >= 1.5 else 0.0, h, p[P_DUMP_DEAD * w + lane],
                        k[K_A_DUMP * w + lane],
                    )  # fmt: skip
                    scratch[S_IN * w + lane] = s_in
                    scratch[S_EX * w + lane] = s_ex
                    scratch[S_DUMP * w + lane] = s_dump
                    any_in |= s_in != 0.0
                    any_out |= (s_ex != 0.0) | (s_dump != 0.0)
                # the flows of a valve closed in every lane are exactly 0: not computed
                if i == last:
                    _dispatch(xui, xrg, p, k, xa, scratch, h, any_in, any_out, True)
                else:
                    _dispatch(xui, xrg, p, k, xa, scratch, h, any_in, any_out, False)
    for lane in range(w):
        xa[X_TIME_S * w + lane] += dt_s
