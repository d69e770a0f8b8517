"""One sub-step of the EP brake chambers and valves (physics.md §2.2–§2.4); used by
:func:`hilbench.physics.pneumatics.ep_step`.

Every flow carries the enthalpy c_p·T_up of its upstream side and is applied to both of
its chambers (conservative); wall heat is implicit; V1/V2 pressures are advanced with a
linearly-implicit Euler step on the 2×2 system of each unit.
"""

from __future__ import annotations

import math

import numpy as np

from hilbench.jit import njit
from hilbench.physics.orifice import iso6358_flow
from hilbench.physics.pneumatics_layout import (
    ACC_H_ATM,
    ACC_H_SUPPLY,
    ACC_M_ATM,
    ACC_M_SUPPLY,
    ACC_Q_WALL,
    ACC_W_PISTON,
    CP,
    CV,
    GAMMA,
    P_BETA_LAM,
    P_KAPPA,
    P_ORI_CHOKE,
    P_ORI_DUMP,
    P_ORI_EX,
    P_ORI_IN,
    P_ORI_TUBE,
    P_P_CONTACT,
    P_P_THR,
    P_PIPE_P,
    P_SUPPLY_FIXED,
    P_T_AMB,
    P_V2_DEAD,
    P_V2_MAX,
    P_VEHICLE,
    R_E,
    R_M,
    R_P,
    R_T,
    U_E1,
    U_E2,
    U_M1,
    U_M2,
    U_MDOT_DUMP,
    U_MDOT_EX,
    U_MDOT_IN,
    U_MDOT_TUBE,
    U_P1,
    U_P2,
    U_T1,
    U_T2,
    U_V2,
    U_XP,
)
from hilbench.units import P_ATM_PA

__all__ = ["valve_update", "wall_heat", "cylinder_pressure", "unit_substep", "reservoir_substep", "ramp_alpha"]


@njit(cache=True, inline="always")
def valve_update(x: np.ndarray, v: int, cmd: float, h: float, dead_s: float, alpha: float) -> float:
    """Dead time + first-order area ramp; a command reverted within the dead time is lost
    (a pulse shorter than the pull-in time does not move the armature).

    Opening after a command edge at t0: s = 1 − exp(−(t − t0 − dead)/τ_v) on the sub-step
    grid.  Slots at ``v``: OPEN, TARGET, PENDING, TIMER.  Returns the opening fraction.
    """
    c = 1.0 if cmd >= 0.5 else 0.0
    if c != x[v + 2]:
        x[v + 2] = c
        x[v + 3] = 0.0
    if x[v + 2] != x[v + 1]:
        if x[v + 3] >= dead_s - 1e-12:  # the dead time ends at the start of this sub-step
            x[v + 1] = x[v + 2]
        x[v + 3] += h
    target = x[v + 1]
    s = x[v] + (target - x[v]) * alpha
    if abs(target - s) < 1e-6:
        s = target
    x[v] = s
    return s


INV_CV = 1.0 / CV


@njit(cache=True, inline="always")
def wall_heat(m: float, e: float, kq: float, t_w: float) -> tuple[float, float]:
    """Implicit wall heat exchange over a sub-step: (new internal energy, new temperature),
    kq = h·hA/c_v.  T' = (E/(m·c_v) + a·T_w)/(1 + a) with a = kq/m, i.e. (E/c_v + kq·T_w)/(m + kq)."""
    t = (e * INV_CV + kq * t_w) / (m + kq)
    return m * CV * t, t


@njit(cache=True, inline="always")
def cylinder_pressure(e_star: float, v_old: float, p: np.ndarray) -> tuple[float, float]:
    """(p, V) of the cylinders after a sub-step, work −p·ΔV taken implicitly.

    Solves p·(γ·V(p) − (γ−1)·V_old) = (γ−1)·E*, V(p) = quasi-static piston (§2.4).
    """
    gm1 = GAMMA - 1.0
    rhs = gm1 * e_star
    v_d = p[P_V2_DEAD]
    if p[P_VEHICLE] == 0.0:
        return rhs / (GAMMA * v_d - gm1 * v_old), v_d
    p_thr = p[P_P_THR]
    p_c = p[P_P_CONTACT]
    v_max = p[P_V2_MAX]
    if rhs <= p_thr * (GAMMA * v_d - gm1 * v_old):
        return rhs / (GAMMA * v_d - gm1 * v_old), v_d
    if rhs >= p_c * (GAMMA * v_max - gm1 * v_old):
        return rhs / (GAMMA * v_max - gm1 * v_old), v_max
    kap = p[P_KAPPA]
    qa = GAMMA * kap
    qb = GAMMA * (v_d - kap * p_thr) - gm1 * v_old
    pr = 2.0 * rhs / (qb + math.sqrt(qb * qb + 4.0 * qa * rhs))
    return pr, v_d + kap * (pr - p_thr)


@njit(cache=True, inline="always")
def unit_substep(
    x: np.ndarray,
    p: np.ndarray,
    u: int,
    p_r: float,
    t_r: float,
    s_in: float,
    s_ex: float,
    s_dump: float,
    h: float,
    c1: float,
    kq1: float,
    kq2: float,
    grh: float,
    g1_v1: float,
    inv_area: float,
) -> tuple[float, float]:
    """Advance one unit by h; returns (mass, energy) taken from its reservoir.  ``s_dump``:
    opening of the WSP dump valve (V2 → atmosphere at the cylinder).  Constants of the
    sub-step (:func:`hilbench.physics.pneumatics.ep_step_consts`): c1 = γ·R·h/V1, kq = h·hA/c_v,
    grh = γ·R·h, g1_v1 = (γ−1)/V1, inv_area = 1/(total piston area)."""
    t_w = p[P_T_AMB]
    beta = p[P_BETA_LAM]
    p1 = x[u + U_P1]
    t1 = x[u + U_T1]
    p2 = x[u + U_P2]
    t2 = x[u + U_T2]
    mi, _, di1 = iso6358_flow(
        p_r, t_r, p1, t1, p[P_ORI_IN] * s_in, p[P_ORI_IN + 1], p[P_ORI_IN + 2], beta, p[P_ORI_IN + 3]
    )
    mt, dt1, dt2 = iso6358_flow(
        p1, t1, p2, t2, p[P_ORI_TUBE], p[P_ORI_TUBE + 1], p[P_ORI_TUBE + 2], beta, p[P_ORI_TUBE + 3]
    )
    me, de1, _ = iso6358_flow(
        p1, t1, P_ATM_PA, t_w, p[P_ORI_EX] * s_ex, p[P_ORI_EX + 1], p[P_ORI_EX + 2], beta, p[P_ORI_EX + 3]
    )
    md, dd2, _ = iso6358_flow(
        p2, t2, P_ATM_PA, t_w, p[P_ORI_DUMP] * s_dump, p[P_ORI_DUMP + 1], p[P_ORI_DUMP + 2], beta, p[P_ORI_DUMP + 3]
    )
    ti = t_r if p_r >= p1 else t1
    tt = t1 if p1 >= p2 else t2
    te = t1 if p1 >= P_ATM_PA else t_w
    td = t2 if p2 >= P_ATM_PA else t_w
    v2 = x[u + U_V2]
    dvdp = p[P_KAPPA] if p[P_P_THR] < p2 < p[P_P_CONTACT] else 0.0
    c2 = grh / (v2 + GAMMA * p2 * dvdp)
    # linearly-implicit Euler: flows at the end-of-step pressures p + δ (T frozen)
    a11 = 1.0 - c1 * (ti * di1 - tt * dt1 - te * de1)
    a12 = c1 * tt * dt2
    a21 = -c2 * tt * dt1
    a22 = 1.0 - c2 * (tt * dt2 - td * dd2)
    r1 = c1 * (ti * mi - tt * mt - te * me)
    r2 = c2 * (tt * mt - td * md)
    inv_det = 1.0 / (a11 * a22 - a12 * a21)
    d1 = (r1 * a22 - a12 * r2) * inv_det
    d2 = (a11 * r2 - a21 * r1) * inv_det
    mi += di1 * d1
    mt += dt1 * d1 + dt2 * d2
    me += de1 * d1
    md += dd2 * d2
    x[u + U_MDOT_IN] = mi
    x[u + U_MDOT_DUMP] = md
    x[u + U_MDOT_TUBE] = mt
    x[u + U_MDOT_EX] = me
    # conservative update
    m1 = x[u + U_M1] + h * (mi - mt - me)
    e1 = x[u + U_E1] + h * CP * (ti * mi - tt * mt - te * me)
    m2 = x[u + U_M2] + h * (mt - md)
    e2 = x[u + U_E2] + h * CP * (tt * mt - td * md)
    x[ACC_M_ATM] += h * (me + md)
    x[ACC_H_ATM] += h * CP * (te * me + td * md)
    e1q, t1q = wall_heat(m1, e1, kq1, t_w)
    e2q, _ = wall_heat(m2, e2, kq2, t_w)
    x[ACC_Q_WALL] += (e1q - e1) + (e2q - e2)
    p2n, v2n = cylinder_pressure(e2q, v2, p)
    work = p2n * (v2n - v2)
    e2n = e2q - work
    x[ACC_W_PISTON] += work
    x[u + U_M1] = m1
    x[u + U_E1] = e1q
    x[u + U_P1] = g1_v1 * e1q
    x[u + U_T1] = t1q
    x[u + U_M2] = m2
    x[u + U_E2] = e2n
    x[u + U_P2] = p2n
    x[u + U_T2] = e2n / (m2 * CV)
    x[u + U_V2] = v2n
    x[u + U_XP] = (v2n - p[P_V2_DEAD]) * inv_area
    return -h * mi, -h * CP * ti * mi


@njit(cache=True, inline="always")
def reservoir_substep(
    x: np.ndarray, p: np.ndarray, r: int, dm: float, de: float, h: float, kq: float, cr: float, g1_vr: float
) -> None:
    """Reservoir: units' draw (dm, de) + check-valve charging choke, or held fixed.
    cr = γ·R·h·T_w/V_R (the choke's implicit factor), g1_vr = (γ−1)/V_R."""
    if p[P_SUPPLY_FIXED] != 0.0:
        x[ACC_M_SUPPLY] -= dm
        x[ACC_H_SUPPLY] -= de
        return
    t_w = p[P_T_AMB]
    pr = x[r + R_P]
    mc, _, dcr = iso6358_flow(
        p[P_PIPE_P],
        t_w,
        pr,
        x[r + R_T],
        p[P_ORI_CHOKE],
        p[P_ORI_CHOKE + 1],
        p[P_ORI_CHOKE + 2],
        p[P_BETA_LAM],
        p[P_ORI_CHOKE + 3],
    )
    if mc < 0.0:  # check valve
        mc = 0.0
        dcr = 0.0
    mc = mc / (1.0 - cr * dcr)
    m = x[r + R_M] + dm + h * mc
    e = x[r + R_E] + de + h * CP * t_w * mc
    x[ACC_M_SUPPLY] += h * mc
    x[ACC_H_SUPPLY] += h * CP * t_w * mc
    eq, tq = wall_heat(m, e, kq, t_w)
    x[ACC_Q_WALL] += eq - e
    x[r + R_M] = m
    x[r + R_E] = eq
    x[r + R_P] = g1_vr * eq
    x[r + R_T] = tq


@njit(cache=True)
def ramp_alpha(h: float, tau: float) -> float:
    return 1.0 if tau <= 0.0 else 1.0 - math.exp(-h / tau)
