"""Force laws of the train model (njit, scalar): adhesion, shoe friction, brake chain, e-brake cap.

The laws read the packed parameters in lane addressing (as the step kernel keeps them,
:mod:`hilbench.physics.train`): parameter ``j`` of lane ``lane`` is ``p[j*w + lane]``, ``w`` the
number of lanes; one train's packed vector ``p`` (see :mod:`train_layout`) is the case
``w = 1, lane = 0``.  The per-car laws read the car's block ``pc`` (``p`` from the car offset
``(P_CAR0 + k*P_CAR_STRIDE)*w`` on: ``pc[C_*·w + lane]``).  Equations: physics.md §1.5, §1.6.
:func:`brake_torque_capacity` and :func:`bc_pressure_for_torque` take one train's ``p`` and
the car offset ``c``.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from hilbench.jit import njit
from hilbench.physics.train_layout import (
    C_BC_AREA,
    C_BC_FRS,
    C_BC_GAIN,
    C_BC_UNITS,
    C_E_F0,
    C_E_P,
    C_E_VF0,
    C_E_VF1,
    C_MU0,
    C_MU_N,
    C_MU_V0,
    C_RBR,
    P_ADH_FIXED,
    P_ADH_SCALE,
    P_P_ATM,
    P_POLACH_A,
    P_POLACH_B,
)
from hilbench.physics.train_params import MAX_MU_POINTS

Arr = npt.NDArray[np.float64]


@njit(cache=True, inline="always")
def adhesion_limit(p: Arr, w: int, lane: int, speed_m_s: float) -> float:
    """μ_max(v): fixed μ, or scaled Curtius–Kniffler 0.161 + 7.5/(v_kmh + 44) (§1.5)."""
    fixed = p[P_ADH_FIXED * w + lane]
    mu_ck = p[P_ADH_SCALE * w + lane] * (0.161 + 7.5 / (abs(speed_m_s) * 3.6 + 44.0))
    return fixed if fixed > 0.0 else mu_ck


@njit(cache=True, inline="always")
def slide_decay(p: Arr, w: int, lane: int, slip_m_s: float) -> float:
    """Polach-type decay of the sliding friction, μ_k/μ0 = (1−A)e^(−B|v_s|) + A (§1.5); no exp at v_s = 0."""
    a = p[P_POLACH_A * w + lane]
    e = math.exp(-p[P_POLACH_B * w + lane] * abs(slip_m_s)) if slip_m_s != 0.0 else 1.0
    return (1.0 - a) * e + a


@njit(cache=True, inline="always")
def shoe_mu(pc: Arr, w: int, lane: int, speed_m_s: float) -> float:
    """Shoe/pad friction μ_s(v), piecewise linear in the car's table, flat beyond its ends.

    Branch-free over the ``MAX_MU_POINTS`` slots (the loop over the lanes vectorises): the
    segment is the first i < n with v ≤ v_i."""
    n = pc[C_MU_N * w + lane]
    v = abs(speed_m_s)
    v_lo = pc[C_MU_V0 * w + lane]
    m_lo = pc[C_MU0 * w + lane]
    below = v <= v_lo
    v_hi = v_lo
    m_hi = m_lo
    last = m_lo
    found = below
    v_prev = v_lo
    m_prev = m_lo
    for i in range(1, MAX_MU_POINTS):
        vi = pc[(C_MU_V0 + i) * w + lane]
        mi = pc[(C_MU0 + i) * w + lane]
        inside = i < n
        hit = (v <= vi) & inside & (not found)
        v_lo = v_prev if hit else v_lo
        m_lo = m_prev if hit else m_lo
        v_hi = vi if hit else v_hi
        m_hi = mi if hit else m_hi
        found = found | hit
        last = mi if inside else last
        v_prev = vi
        m_prev = mi
    interior = found & (not below)
    ramp = (m_hi - m_lo) * (v - v_lo) / ((v_hi - v_lo) if interior else 1.0)
    return m_lo if below else (m_lo + ramp if found else last)


@njit(cache=True, inline="always")
def shoe_force(pc: Arr, w: int, lane: int, p_atm_pa: float, bc_pressure_pa: float) -> float:
    """Shoe force of one brake unit F_s = η_r·i_r·[(p_bc − p_a)·A_p − F_rs]₊ (N, §1.6)."""
    f = (bc_pressure_pa - p_atm_pa) * pc[C_BC_AREA * w + lane] - pc[C_BC_FRS * w + lane]
    return pc[C_BC_GAIN * w + lane] * f if f > 0.0 else 0.0


@njit(cache=True, inline="always")
def brake_torque_for_mu(pc: Arr, w: int, lane: int, p_atm_pa: float, mu_s: float, bc_pressure_pa: float) -> float:
    """Friction-brake torque per wheelset T_p = n_u·μ_s·F_s·Rbr at shoe friction ``mu_s`` (N·m, §1.6)."""
    f_s = shoe_force(pc, w, lane, p_atm_pa, bc_pressure_pa)
    return pc[C_BC_UNITS * w + lane] * mu_s * f_s * pc[C_RBR * w + lane]


@njit(cache=True, inline="always")
def brake_torque_capacity(p: Arr, c: int, bc_pressure_pa: float, speed_m_s: float) -> float:
    """Friction-brake torque per wheelset T_p = n_u·μ_s(v)·F_s·Rbr of one train (N·m, §1.6)."""
    pc = p[c:]
    return brake_torque_for_mu(pc, 1, 0, p[P_P_ATM], shoe_mu(pc, 1, 0, speed_m_s), bc_pressure_pa)


@njit(cache=True)
def bc_pressure_for_torque(p: Arr, c: int, torque_n_m: float, speed_m_s: float) -> float:
    """Inverse of :func:`brake_torque_capacity`: the BC pressure (Pa abs) that gives ``torque_n_m``.

    Below the return-spring threshold the shoe force is zero, so zero torque maps to p_a.
    """
    if torque_n_m <= 0.0:
        return p[P_P_ATM]
    fs = torque_n_m / (p[c + C_BC_UNITS] * shoe_mu(p[c:], 1, 0, speed_m_s) * p[c + C_RBR])
    return p[P_P_ATM] + (fs / p[c + C_BC_GAIN] + p[c + C_BC_FRS]) / p[c + C_BC_AREA]


@njit(cache=True, inline="always")
def ebrake_available(pc: Arr, w: int, lane: int, speed_m_s: float) -> float:
    """F_avail(v) = min(F_e0, P_e/v)·φ_fade(v) per motor car at the rail (N, §1.6)."""
    v = abs(speed_m_s)
    vf1 = pc[C_E_VF1 * w + lane]
    vf0 = pc[C_E_VF0 * w + lane]
    if v <= vf0:
        return 0.0
    f = pc[C_E_F0 * w + lane]
    pw = pc[C_E_P * w + lane]
    if v * f > pw:
        f = pw / v
    if v < vf1:
        f *= (v - vf0) / (vf1 - vf0)
    return f
