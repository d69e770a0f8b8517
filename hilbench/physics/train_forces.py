"""Force laws of the train model (njit, scalar): adhesion, shoe friction, brake chain, e-brake cap.

All functions read the packed parameter vector ``p`` (see :mod:`train_layout`); ``c`` is the
offset of a car block (``P_CAR0 + k*P_CAR_STRIDE``).  Equations: physics.md §1.5, §1.6.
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
    C_MU_SLOPE,
    C_MU_V0,
    C_RBR,
    P_ADH_FIXED,
    P_ADH_SCALE,
    P_P_ATM,
    P_POLACH_A,
    P_POLACH_B,
)

Arr = npt.NDArray[np.float64]


@njit(cache=True, inline="always")
def adhesion_limit(p: Arr, speed_m_s: float) -> float:
    """μ_max(v): fixed μ, or scaled Curtius–Kniffler 0.161 + 7.5/(v_kmh + 44) (§1.5)."""
    if p[P_ADH_FIXED] > 0.0:
        return p[P_ADH_FIXED]
    return p[P_ADH_SCALE] * (0.161 + 7.5 / (abs(speed_m_s) * 3.6 + 44.0))


@njit(cache=True, inline="always")
def slide_friction(p: Arr, mu0: float, slip_m_s: float) -> float:
    """Polach-type decay μ_k = μ0[(1−A)e^(−B|v_s|) + A] (§1.5)."""
    a = p[P_POLACH_A]
    return mu0 * ((1.0 - a) * math.exp(-p[P_POLACH_B] * abs(slip_m_s)) + a)


@njit(cache=True, inline="always")
def shoe_mu(p: Arr, c: int, speed_m_s: float) -> float:
    """Shoe/pad friction μ_s(v), piecewise linear in the car's table, flat beyond its ends:
    μ_0 + Σ_i s_i·clamp(v − v_(i−1), 0, v_i − v_(i−1)) with the segment slopes s_i packed
    (``C_MU_SLOPE``), so no search and no division per wheelset."""
    n = int(p[c + C_MU_N])
    v = abs(speed_m_s)
    mu = p[c + C_MU0]
    for i in range(1, n):
        v0 = p[c + C_MU_V0 + i - 1]
        mu += p[c + C_MU_SLOPE + i] * min(max(v - v0, 0.0), p[c + C_MU_V0 + i] - v0)
    return mu


@njit(cache=True, inline="always")
def shoe_force(p: Arr, c: int, bc_pressure_pa: float) -> float:
    """Shoe force of one brake unit F_s = η_r·i_r·[(p_bc − p_a)·A_p − F_rs]₊ (N, §1.6)."""
    f = (bc_pressure_pa - p[P_P_ATM]) * p[c + C_BC_AREA] - p[c + C_BC_FRS]
    return p[c + C_BC_GAIN] * f if f > 0.0 else 0.0


@njit(cache=True, inline="always")
def brake_torque_capacity(p: Arr, c: int, bc_pressure_pa: float, speed_m_s: float) -> float:
    """Friction-brake torque per wheelset T_p = n_u·μ_s(v)·F_s·Rbr (N·m, §1.6)."""
    return p[c + C_BC_UNITS] * shoe_mu(p, c, speed_m_s) * shoe_force(p, c, bc_pressure_pa) * p[c + C_RBR]


@njit(cache=True)
def bc_pressure_for_torque(p: Arr, c: int, torque_n_m: float, speed_m_s: float) -> float:
    """Inverse of :func:`brake_torque_capacity`: the BC pressure (Pa abs) that gives ``torque_n_m``.

    Below the return-spring threshold the shoe force is zero, so zero torque maps to p_a.
    """
    if torque_n_m <= 0.0:
        return p[P_P_ATM]
    fs = torque_n_m / (p[c + C_BC_UNITS] * shoe_mu(p, c, speed_m_s) * p[c + C_RBR])
    return p[P_P_ATM] + (fs / p[c + C_BC_GAIN] + p[c + C_BC_FRS]) / p[c + C_BC_AREA]


@njit(cache=True, inline="always")
def ebrake_available(p: Arr, c: int, speed_m_s: float) -> float:
    """F_avail(v) = min(F_e0, P_e/v)·φ_fade(v) per motor car at the rail (N, §1.6)."""
    v = abs(speed_m_s)
    vf1 = p[c + C_E_VF1]
    vf0 = p[c + C_E_VF0]
    if v <= vf0:
        return 0.0
    f = p[c + C_E_F0]
    if v * f > p[c + C_E_P]:
        f = p[c + C_E_P] / v
    if v < vf1:
        f *= (v - vf0) / (vf1 - vf0)
    return f
