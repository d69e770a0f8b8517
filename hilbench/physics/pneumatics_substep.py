"""One sub-step of the EP brake chambers and valves (physics.md §2.2–§2.4); used by
:func:`hilbench.physics.pneumatics.ep_step`.

Every flow carries the enthalpy c_p·T_up of its upstream side and is applied to both of
its chambers (conservative); wall heat is implicit; V1/V2 pressures are advanced with a
linearly-implicit Euler step on the 2×2 system of each unit.

**Lane addressing.**  Every function reads and writes its block through a 1-D array and a
lane: slot ``s`` of lane ``l`` is ``a[s*w + l]``.  The 1-D state of one EP group
(``ep_advance``) is the case ``w = 1, l = 0`` on views of ``x``; the batched kernel
(:mod:`hilbench.physics.ep_lanes`) keeps ``w`` variants side by side (``w`` a compile-time
constant) and loops over the lanes innermost, which LLVM turns into SIMD code.  For that
the bodies store unconditionally (a branch only selects values; no early return skips a
store) and take square roots of arguments LLVM can see are ≥ 0 (``math.sqrt(abs(·))``, which
is the same number for the physical, non-negative arguments; numba lowers a plain
``math.sqrt`` of an unknown sign to a libm call, which blocks vectorisation).  The step
kernels are compiled without fast-math flags, so one lane of the batched kernel computes
bit for bit what the 1-D kernel computes.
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
def valve_update(xu: np.ndarray, v: int, w: int, lane: int, cmd: float, h: float, dead_s: float, alpha: float) -> float:
    """Dead time + first-order area ramp; a command reverted within the dead time is lost
    (a pulse shorter than the pull-in time does not move the armature).

    Opening after a command edge at t0: s = 1 − exp(−(t − t0 − dead)/τ_v) on the sub-step
    grid.  Slots at ``v`` (lane addressing, module docstring): OPEN, TARGET, PENDING, TIMER.
    Returns the opening fraction.
    """
    i_open = v * w + lane
    i_target = (v + 1) * w + lane
    i_pending = (v + 2) * w + lane
    i_timer = (v + 3) * w + lane
    c = 1.0 if cmd >= 0.5 else 0.0
    if w == 1:  # one variant: store only what changes (w is a compile-time constant: one form is compiled)
        if c != xu[i_pending]:
            xu[i_pending] = c
            xu[i_timer] = 0.0
        if c != xu[i_target]:
            if xu[i_timer] >= dead_s - 1e-12:  # the dead time ends at the start of this sub-step
                xu[i_target] = c
            xu[i_timer] += h
        target = xu[i_target]
    else:  # lanes: the same numbers, every slot stored (selects), so that the lane loop vectorises
        timer = 0.0 if c != xu[i_pending] else xu[i_timer]  # a new command restarts the dead time
        target = xu[i_target]
        moving = c != target
        target = c if moving and timer >= dead_s - 1e-12 else target
        timer = timer + h if moving else timer
        xu[i_pending] = c
        xu[i_timer] = timer
        xu[i_target] = target
    s0 = xu[i_open]
    s = s0 + (target - s0) * alpha
    s = target if abs(target - s) < 1e-6 else s
    xu[i_open] = s
    return s


INV_CV = 1.0 / CV


@njit(cache=True, inline="always")
def wall_heat(m: float, e: float, kq: float, t_w: float) -> tuple[float, float]:
    """Implicit wall heat exchange over a sub-step: (new internal energy, new temperature),
    kq = h·hA/c_v.  T' = (E/(m·c_v) + a·T_w)/(1 + a) with a = kq/m, i.e. (E/c_v + kq·T_w)/(m + kq)."""
    t = (e * INV_CV + kq * t_w) / (m + kq)
    return m * CV * t, t


@njit(cache=True, inline="always")
def cylinder_pressure(
    e_star: float, v_old: float, vehicle: float, v_d: float, p_thr: float, p_c: float, v_max: float, kap: float
) -> tuple[float, float]:
    """(p, V) of the cylinders after a sub-step, work −p·ΔV taken implicitly.

    Solves p·(γ·V(p) − (γ−1)·V_old) = (γ−1)·E*, V(p) = quasi-static piston (§2.4); a bench
    cylinder (``vehicle`` = 0) is rigid at V = v_d.
    """
    gm1 = GAMMA - 1.0
    rhs = gm1 * e_star
    den_d = GAMMA * v_d - gm1 * v_old
    if vehicle == 0.0 or rhs <= p_thr * den_d:
        return rhs / den_d, v_d
    den_max = GAMMA * v_max - gm1 * v_old
    if rhs >= p_c * den_max:
        return rhs / den_max, v_max
    qa = GAMMA * kap
    qb = GAMMA * (v_d - kap * p_thr) - gm1 * v_old
    pr = 2.0 * rhs / (qb + math.sqrt(abs(qb * qb + 4.0 * qa * rhs)))  # discriminant ≥ 0 here
    return pr, v_d + kap * (pr - p_thr)


@njit(cache=True, inline="always")
def _orifice(
    p: np.ndarray,
    o: int,
    w: int,
    lane: int,
    opening: float,
    p_a: float,
    t_a: float,
    p_b: float,
    t_b: float,
    beta: float,
) -> tuple[float, float, float]:
    """:func:`iso6358_flow` through the restriction packed at ``p[o … o+3]`` (lane addressing)."""
    return iso6358_flow(
        p_a, t_a, p_b, t_b, p[o * w + lane] * opening, p[(o + 1) * w + lane], p[(o + 2) * w + lane], beta,
        p[(o + 3) * w + lane],
    )  # fmt: skip


@njit(cache=True, inline="always")
def unit_substep(
    xu: np.ndarray,
    w: int,
    lane: int,
    p: np.ndarray,
    acc: np.ndarray,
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
    with_in: bool,
    with_out: bool,
) -> tuple[float, float]:
    """Advance one unit by h; returns (mass, energy) taken from its reservoir.  ``s_dump``:
    opening of the WSP dump valve (V2 → atmosphere at the cylinder).  Lane addressing (module
    docstring): ``xu`` the unit's block, ``p`` the parameters, ``acc`` the accumulators
    (``ACC_*``).  Constants of the sub-step (:func:`hilbench.physics.pneumatics.ep_step_consts`):
    c1 = γ·R·h/V1, kq = h·hA/c_v, grh = γ·R·h, g1_v1 = (γ−1)/V1, inv_area = 1/(total piston area).
    ``with_in`` / ``with_out`` False (compile-time constants): the inlet / the exhaust and dump
    valves are known closed, their flows are not computed (they are exactly 0 then: a closed
    restriction gives (0, 0, 0)); the lanes use it when no lane has the valve open."""
    t_w = p[P_T_AMB * w + lane]
    beta = p[P_BETA_LAM * w + lane]
    kappa = p[P_KAPPA * w + lane]
    p_thr = p[P_P_THR * w + lane]
    p_c = p[P_P_CONTACT * w + lane]
    v_d = p[P_V2_DEAD * w + lane]
    p1 = xu[U_P1 * w + lane]
    t1 = xu[U_T1 * w + lane]
    p2 = xu[U_P2 * w + lane]
    t2 = xu[U_T2 * w + lane]
    mi, di1 = 0.0, 0.0
    if with_in:
        mi, _, di1 = _orifice(p, P_ORI_IN, w, lane, s_in, p_r, t_r, p1, t1, beta)
    mt, dt1, dt2 = _orifice(p, P_ORI_TUBE, w, lane, 1.0, p1, t1, p2, t2, beta)
    me, de1, md, dd2 = 0.0, 0.0, 0.0, 0.0
    if with_out:
        me, de1, _ = _orifice(p, P_ORI_EX, w, lane, s_ex, p1, t1, P_ATM_PA, t_w, beta)
        md, dd2, _ = _orifice(p, P_ORI_DUMP, w, lane, s_dump, p2, t2, P_ATM_PA, t_w, beta)
    ti = t_r if p_r >= p1 else t1
    tt = t1 if p1 >= p2 else t2
    te = t1 if p1 >= P_ATM_PA else t_w
    td = t2 if p2 >= P_ATM_PA else t_w
    v2 = xu[U_V2 * w + lane]
    dvdp = kappa if p_thr < p2 < p_c else 0.0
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
    xu[U_MDOT_IN * w + lane] = mi
    xu[U_MDOT_DUMP * w + lane] = md
    xu[U_MDOT_TUBE * w + lane] = mt
    xu[U_MDOT_EX * w + lane] = me
    # conservative update
    m1 = xu[U_M1 * w + lane] + h * (mi - mt - me)
    e1 = xu[U_E1 * w + lane] + h * CP * (ti * mi - tt * mt - te * me)
    m2 = xu[U_M2 * w + lane] + h * (mt - md)
    e2 = xu[U_E2 * w + lane] + h * CP * (tt * mt - td * md)
    acc[ACC_M_ATM * w + lane] += h * (me + md)
    acc[ACC_H_ATM * w + lane] += h * CP * (te * me + td * md)
    e1q, t1q = wall_heat(m1, e1, kq1, t_w)
    e2q, _ = wall_heat(m2, e2, kq2, t_w)
    acc[ACC_Q_WALL * w + lane] += (e1q - e1) + (e2q - e2)
    p2n, v2n = cylinder_pressure(e2q, v2, p[P_VEHICLE * w + lane], v_d, p_thr, p_c, p[P_V2_MAX * w + lane], kappa)
    work = p2n * (v2n - v2)
    e2n = e2q - work
    acc[ACC_W_PISTON * w + lane] += work
    xu[U_M1 * w + lane] = m1
    xu[U_E1 * w + lane] = e1q
    xu[U_P1 * w + lane] = g1_v1 * e1q
    xu[U_T1 * w + lane] = t1q
    xu[U_M2 * w + lane] = m2
    xu[U_E2 * w + lane] = e2n
    xu[U_P2 * w + lane] = p2n
    xu[U_T2 * w + lane] = e2n / (m2 * CV)
    xu[U_V2 * w + lane] = v2n
    xu[U_XP * w + lane] = (v2n - v_d) * inv_area
    return -h * mi, -h * CP * ti * mi


@njit(cache=True, inline="always")
def reservoir_substep(
    xr: np.ndarray,
    w: int,
    lane: int,
    p: np.ndarray,
    acc: np.ndarray,
    dm: float,
    de: float,
    h: float,
    kq: float,
    cr: float,
    g1_vr: float,
) -> None:
    """Reservoir (block ``xr``, lane addressing): units' draw (dm, de) + check-valve charging
    choke, or held fixed (``supply.mode: fixed``: the draw is booked as supplied).
    cr = γ·R·h·T_w/V_R (the choke's implicit factor), g1_vr = (γ−1)/V_R."""
    t_w = p[P_T_AMB * w + lane]
    pr = xr[R_P * w + lane]
    mc, _, dcr = _orifice(p, P_ORI_CHOKE, w, lane, 1.0, p[P_PIPE_P * w + lane], t_w, pr, xr[R_T * w + lane],
                          p[P_BETA_LAM * w + lane])  # fmt: skip
    closed = mc < 0.0  # check valve
    mc = 0.0 if closed else mc
    dcr = 0.0 if closed else dcr
    mc = mc / (1.0 - cr * dcr)
    m = xr[R_M * w + lane] + dm + h * mc
    e = xr[R_E * w + lane] + de + h * CP * t_w * mc
    eq, tq = wall_heat(m, e, kq, t_w)
    # stored unconditionally (selects), so that the lane loop vectorises
    fixed = p[P_SUPPLY_FIXED * w + lane] != 0.0
    i_ms, i_hs, i_q = ACC_M_SUPPLY * w + lane, ACC_H_SUPPLY * w + lane, ACC_Q_WALL * w + lane
    acc[i_ms] = acc[i_ms] - dm if fixed else acc[i_ms] + h * mc
    acc[i_hs] = acc[i_hs] - de if fixed else acc[i_hs] + h * CP * t_w * mc
    acc[i_q] = acc[i_q] if fixed else acc[i_q] + (eq - e)
    i_m, i_e, i_p, i_t = R_M * w + lane, R_E * w + lane, R_P * w + lane, R_T * w + lane
    xr[i_m] = xr[i_m] if fixed else m
    xr[i_e] = xr[i_e] if fixed else eq
    xr[i_p] = xr[i_p] if fixed else g1_vr * eq
    xr[i_t] = xr[i_t] if fixed else tq


@njit(cache=True)
def ramp_alpha(h: float, tau: float) -> float:
    return 1.0 if tau <= 0.0 else 1.0 - math.exp(-h / tau)
