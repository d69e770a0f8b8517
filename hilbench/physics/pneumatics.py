"""EP brake units: supply reservoir, solenoid valves, output chamber V1, tube, brake
cylinder V2 (physics.md §2).  numba kernels over flat float64 arrays.

Model per chamber (§2.2): mass m and internal energy E = m·c_v·T are the states.
Every flow carries the enthalpy c_p·T_up of its upstream side, so the update is
conservative: mass and energy move between chambers and are counted when they cross
the system boundary (atmosphere, main-reservoir pipe / fixed supply, walls, pistons).
Wall heat Q̇ = h·A_w·(T_w − T) is applied implicitly.  The stiff flows (the small V1
behind three orifices) are advanced with a linearly-implicit Euler step on the 2×2
pressure system (V1, V2) of each unit; the large reservoir is explicit apart from its
charging choke.  ``substeps`` sub-steps per ``ep_step`` call.

Layout of the state ``x`` (``ep_initial_state``)::

    [ACC_* accumulators, X_TIME_S][unit 0 .. n-1: UX_N each][reservoir 0 .. g-1: RX_N each]

unit i starts at ``X_UNIT0 + i*UX_N``; reservoir k at ``ep_reservoir_base(n_units) + k*RX_N``.
Unit i is fed by reservoir ``i // units_per_reservoir``.
"""

from __future__ import annotations

import logging
import math

import numpy as np
from numba import njit

from hilbench.physics.orifice import iso6358_flow, orifice_consts
from hilbench.physics.pneumatic_params import GAMMA_AIR, R_AIR_J_KG_K, EpBrakeParams, OrificeParams
from hilbench.units import P_ATM_PA

logger = logging.getLogger(__name__)

__all__ = [
    "pack_ep", "ep_initial_state", "ep_step", "ep_reservoir_base", "ep_state_size",
    "ep_v1_pressure_pa", "ep_bc_pressure_pa", "ep_bc_pressures_pa", "ep_pressures_kpa_g",
    "ep_reservoir_pressure_pa", "ep_mass_inventory_kg", "ep_energy_inventory_j",
]

GAMMA = GAMMA_AIR
R_GAS = R_AIR_J_KG_K
CV = R_GAS / (GAMMA - 1.0)
CP = GAMMA * CV

# --- state: accumulators (whole model, since ep_initial_state) -----------------------
ACC_M_SUPPLY = 0     # kg entered from the main-reservoir pipe / fixed supply
ACC_M_ATM = 1        # kg net exhausted to atmosphere
ACC_H_SUPPLY = 2     # J enthalpy entered with ACC_M_SUPPLY
ACC_H_ATM = 3        # J enthalpy left with ACC_M_ATM
ACC_Q_WALL = 4       # J heat from the walls into the gas
ACC_W_PISTON = 5     # J work done by the gas on the pistons (∫p dV)
X_TIME_S = 6         # s simulated time
X_UNIT0 = 8

# --- state: per unit (offsets from X_UNIT0 + i*UX_N) ---------------------------------
U_M1 = 0             # kg, output chamber V1
U_E1 = 1             # J internal energy of V1
U_P1 = 2             # Pa abs (sensor pressure)
U_T1 = 3             # K
U_M2 = 4             # kg, brake cylinder(s) V2
U_E2 = 5             # J
U_P2 = 6             # Pa abs (brake-cylinder pressure)
U_T2 = 7             # K
U_V2 = 8             # m³, total cylinder volume (varies in vehicle mode)
U_XP = 9             # m, piston stroke (vehicle mode; 0 on the bench)
U_IN_OPEN = 10       # inlet valve opening fraction 0..1
U_IN_TARGET = 11     # inlet valve latched command (after the dead time)
U_IN_PENDING = 12    # last inlet command seen
U_IN_TIMER = 13      # s since the pending inlet command differs from the target
U_EX_OPEN = 14
U_EX_TARGET = 15
U_EX_PENDING = 16
U_EX_TIMER = 17
U_MDOT_IN = 18       # kg/s, last sub-step: supply → V1
U_MDOT_TUBE = 19     # kg/s, V1 → V2
U_MDOT_EX = 20       # kg/s, V1 → atmosphere
UX_N = 24

# --- state: per reservoir -----------------------------------------------------------
R_M = 0
R_E = 1
R_P = 2
R_T = 3
RX_N = 4

# --- parameters p (pack_ep) ---------------------------------------------------------
P_N_UNITS = 0
P_UNITS_PER_RES = 1
P_N_RES = 2
P_SUBSTEPS = 3
P_T_AMB = 4
P_SUPPLY_FIXED = 5   # 1.0: reservoir held at P_SUPPLY_P0
P_SUPPLY_P0 = 6
P_PIPE_P = 7
P_VR = 8             # m³, reservoir share of one modelled group
P_HA_R = 9           # W/K, reservoir h·A_w (same share)
P_V1 = 10
P_HA_1 = 11
P_HA_2 = 12          # W/K, all cylinders of a unit
P_VEHICLE = 13       # 1.0: piston cylinders
P_V2_DEAD = 14       # m³, rigid volume (bench) / dead volume (vehicle), all cylinders
P_KAPPA = 15         # m³/Pa, dV/dp on the stroke, all cylinders
P_P_THR = 16         # Pa abs, piston starts moving
P_P_CONTACT = 17     # Pa abs, slack taken up
P_V2_MAX = 18        # m³
P_AREA_TOTAL = 19    # m², piston area of all cylinders
P_BETA_LAM = 20
P_IN_DEAD = 21
P_IN_TAU = 22
P_EX_DEAD = 23
P_EX_TAU = 24
P_H_MAX = 25         # s, longest sub-step that resolves the fastest chamber (see _max_substep_s)
P_ORI_IN = 28        # 4 orifice constants each: k, b, 1/(1-b), laminar slope
P_ORI_TUBE = 32
P_ORI_EX = 36
P_ORI_CHOKE = 40     # k already scaled by the reservoir share
P_N = 44
_BIG_PA = 1.0e30


def _pack_orifice(p: np.ndarray, base: int, o: OrificeParams, beta: float, scale: float) -> None:
    k, b, inv_1mb, lam = orifice_consts(o.sonic_conductance(), o.critical_pressure_ratio, beta)
    p[base:base + 4] = (k * scale, b, inv_1mb, lam)


def pack_ep(params: EpBrakeParams, n_units: int, units_per_reservoir: int) -> np.ndarray:
    """Flat parameter vector for ``n_units`` units, ``units_per_reservoir`` per reservoir.

    The configured reservoir (``supply.volume_m3``, its wall and charging choke) feeds
    ``supply.units_sharing`` units; a modelled group gets the share
    units_per_reservoir/units_sharing of it (emulator: 1 unit with its half).
    """
    if n_units < 1 or units_per_reservoir < 1:
        raise ValueError(f"need n_units >= 1 and units_per_reservoir >= 1, got {n_units}, {units_per_reservoir}")
    s, bc = params.supply, params.brake_cylinder
    share = units_per_reservoir / s.units_sharing
    beta = params.laminar_pressure_ratio
    p = np.zeros(P_N)
    p[P_N_UNITS] = n_units
    p[P_UNITS_PER_RES] = units_per_reservoir
    p[P_N_RES] = (n_units + units_per_reservoir - 1) // units_per_reservoir
    p[P_SUBSTEPS] = params.substeps
    p[P_T_AMB] = params.ambient_temperature_k
    p[P_SUPPLY_FIXED] = 1.0 if s.mode == "fixed" else 0.0
    p[P_SUPPLY_P0] = s.initial_pressure_pa
    p[P_PIPE_P] = s.main_pipe_pressure_pa if s.main_pipe_pressure_pa is not None else s.initial_pressure_pa
    p[P_VR] = s.volume_m3 * share
    p[P_HA_R] = s.heat_transfer_w_m2k * s.wall_area_m2 * share
    oc = params.output_chamber
    p[P_V1] = oc.volume_m3
    p[P_HA_1] = oc.heat_transfer_w_m2k * oc.wall_area_m2
    p[P_HA_2] = bc.heat_transfer_w_m2k * bc.wall_area_m2 * bc.count
    if bc.mode == "vehicle":
        assert bc.piston is not None
        pi = bc.piston
        p[P_VEHICLE] = 1.0
        p[P_V2_DEAD] = pi.dead_volume_m3 * bc.count
        p[P_KAPPA] = bc.count * pi.piston_area_m2**2 / pi.return_spring_stiffness_n_m
        p[P_P_THR] = P_ATM_PA + pi.return_spring_preload_n / pi.piston_area_m2
        p[P_P_CONTACT] = p[P_P_THR] + pi.return_spring_stiffness_n_m * pi.slack_stroke_m / pi.piston_area_m2
        p[P_V2_MAX] = bc.count * (pi.dead_volume_m3 + pi.piston_area_m2 * pi.slack_stroke_m)
        p[P_AREA_TOTAL] = bc.count * pi.piston_area_m2
    else:
        p[P_V2_DEAD] = bc.volume_m3 * bc.count
        p[P_P_THR] = _BIG_PA
        p[P_P_CONTACT] = _BIG_PA
        p[P_V2_MAX] = p[P_V2_DEAD]
        p[P_AREA_TOTAL] = 1.0
    p[P_BETA_LAM] = beta
    p[P_IN_DEAD] = params.inlet_valve.dead_time_s
    p[P_IN_TAU] = params.inlet_valve.ramp_time_constant_s
    p[P_EX_DEAD] = params.exhaust_valve.dead_time_s
    p[P_EX_TAU] = params.exhaust_valve.ramp_time_constant_s
    _pack_orifice(p, P_ORI_IN, params.inlet_valve.orifice, beta, 1.0)
    _pack_orifice(p, P_ORI_TUBE, params.tube, beta, 1.0)
    _pack_orifice(p, P_ORI_EX, params.exhaust_valve.orifice, beta, 1.0)
    if s.charging_choke is not None:
        _pack_orifice(p, P_ORI_CHOKE, s.charging_choke, beta, share)
    p[P_H_MAX] = _max_substep_s(p)
    if 1e-3 / p[P_H_MAX] > params.substeps:
        logger.info("ep_brake: %d sub-steps per 1 ms needed (configured %d): V1 fills in %.3g ms",
                    math.ceil(1e-3 / p[P_H_MAX]), params.substeps, p[P_H_MAX] * SUBSTEPS_PER_FILL * 1e3)
    return p


SUBSTEPS_PER_FILL = 10
"""Sub-steps per fastest fill time: h ≤ τ_fill/10 keeps the linearly-implicit step from
overshooting when a choked flow (zero Jacobian) fills a small chamber."""


def _max_substep_s(p: np.ndarray) -> float:
    """τ_fill/10 of V1 and V2: time to go from atmosphere to supply at the choked flow of
    every open restriction, τ = (p_s − p_a)/(γ·R·T/V · ṁ_choked(p_s))."""
    t = p[P_T_AMB]
    p_s = max(p[P_SUPPLY_P0], p[P_PIPE_P])
    k_in, k_t, k_ex = p[P_ORI_IN], p[P_ORI_TUBE], p[P_ORI_EX]
    rate_1 = GAMMA * R_GAS * t / p[P_V1] * (k_in + k_t + k_ex) * p_s / math.sqrt(t)
    rate_2 = GAMMA * R_GAS * t / p[P_V2_DEAD] * k_t * p_s / math.sqrt(t)
    return (p_s - P_ATM_PA) / max(rate_1, rate_2) / SUBSTEPS_PER_FILL


@njit(cache=True)
def ep_reservoir_base(n_units: int) -> int:
    """Index of reservoir 0 in ``x``."""
    return X_UNIT0 + n_units * UX_N


@njit(cache=True)
def ep_state_size(p: np.ndarray, n_units: int) -> int:
    return X_UNIT0 + n_units * UX_N + int(p[P_N_RES]) * RX_N


@njit(cache=True)
def ep_initial_state(p: np.ndarray, n_units: int) -> np.ndarray:
    """All units vented (atmosphere, ambient temperature), valves closed, reservoirs full."""
    x = np.zeros(ep_state_size(p, n_units))
    t = p[P_T_AMB]
    v1 = p[P_V1]
    v2 = p[P_V2_DEAD]
    for i in range(n_units):
        u = X_UNIT0 + i * UX_N
        x[u + U_M1] = P_ATM_PA * v1 / (R_GAS * t)
        x[u + U_E1] = P_ATM_PA * v1 / (GAMMA - 1.0)
        x[u + U_P1] = P_ATM_PA
        x[u + U_T1] = t
        x[u + U_M2] = P_ATM_PA * v2 / (R_GAS * t)
        x[u + U_E2] = P_ATM_PA * v2 / (GAMMA - 1.0)
        x[u + U_P2] = P_ATM_PA
        x[u + U_T2] = t
        x[u + U_V2] = v2
    vr = p[P_VR]
    p0 = p[P_SUPPLY_P0]
    rb = ep_reservoir_base(n_units)
    for k in range(int(p[P_N_RES])):
        r = rb + k * RX_N
        x[r + R_M] = p0 * vr / (R_GAS * t)
        x[r + R_E] = p0 * vr / (GAMMA - 1.0)
        x[r + R_P] = p0
        x[r + R_T] = t
    return x


@njit(cache=True)
def _valve(x: np.ndarray, v: int, cmd: float, h: float, dead_s: float, alpha: float) -> float:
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


@njit(cache=True)
def _heat(m: float, e: float, kq: float, t_w: float) -> float:
    """Implicit wall heat exchange over a sub-step: new internal energy (kq = h·hA/c_v)."""
    a = kq / m
    t = (e / (m * CV) + a * t_w) / (1.0 + a)
    return m * CV * t


@njit(cache=True)
def _cylinder_pressure(e_star: float, v_old: float, p: np.ndarray) -> tuple[float, float]:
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


@njit(cache=True)
def _unit_substep(x: np.ndarray, p: np.ndarray, u: int, p_r: float, t_r: float,
                  s_in: float, s_ex: float, h: float, c1: float, kq1: float, kq2: float) -> tuple[float, float]:
    """Advance one unit by h; returns (mass, energy) taken from its reservoir."""
    t_w = p[P_T_AMB]
    beta = p[P_BETA_LAM]
    p1 = x[u + U_P1]
    t1 = x[u + U_T1]
    p2 = x[u + U_P2]
    t2 = x[u + U_T2]
    mi, _, di1 = iso6358_flow(p_r, t_r, p1, t1, p[P_ORI_IN] * s_in, p[P_ORI_IN + 1],
                              p[P_ORI_IN + 2], beta, p[P_ORI_IN + 3])
    mt, dt1, dt2 = iso6358_flow(p1, t1, p2, t2, p[P_ORI_TUBE], p[P_ORI_TUBE + 1],
                                p[P_ORI_TUBE + 2], beta, p[P_ORI_TUBE + 3])
    me, de1, _ = iso6358_flow(p1, t1, P_ATM_PA, t_w, p[P_ORI_EX] * s_ex, p[P_ORI_EX + 1],
                              p[P_ORI_EX + 2], beta, p[P_ORI_EX + 3])
    ti = t_r if p_r >= p1 else t1
    tt = t1 if p1 >= p2 else t2
    te = t1 if p1 >= P_ATM_PA else t_w
    v2 = x[u + U_V2]
    dvdp = p[P_KAPPA] if p[P_P_THR] < p2 < p[P_P_CONTACT] else 0.0
    c2 = GAMMA * R_GAS * h / (v2 + GAMMA * p2 * dvdp)
    # linearly-implicit Euler: flows at the end-of-step pressures p + δ (T frozen)
    a11 = 1.0 - c1 * (ti * di1 - tt * dt1 - te * de1)
    a12 = c1 * tt * dt2
    a21 = -c2 * tt * dt1
    a22 = 1.0 - c2 * tt * dt2
    r1 = c1 * (ti * mi - tt * mt - te * me)
    r2 = c2 * tt * mt
    det = a11 * a22 - a12 * a21
    d1 = (r1 * a22 - a12 * r2) / det
    d2 = (a11 * r2 - a21 * r1) / det
    mi += di1 * d1
    mt += dt1 * d1 + dt2 * d2
    me += de1 * d1
    x[u + U_MDOT_IN] = mi
    x[u + U_MDOT_TUBE] = mt
    x[u + U_MDOT_EX] = me
    # conservative update
    m1 = x[u + U_M1] + h * (mi - mt - me)
    e1 = x[u + U_E1] + h * CP * (ti * mi - tt * mt - te * me)
    m2 = x[u + U_M2] + h * mt
    e2 = x[u + U_E2] + h * CP * tt * mt
    x[ACC_M_ATM] += h * me
    x[ACC_H_ATM] += h * CP * te * me
    e1q = _heat(m1, e1, kq1, t_w)
    e2q = _heat(m2, e2, kq2, t_w)
    x[ACC_Q_WALL] += (e1q - e1) + (e2q - e2)
    p2n, v2n = _cylinder_pressure(e2q, v2, p)
    work = p2n * (v2n - v2)
    e2n = e2q - work
    x[ACC_W_PISTON] += work
    x[u + U_M1] = m1
    x[u + U_E1] = e1q
    x[u + U_P1] = (GAMMA - 1.0) * e1q / p[P_V1]
    x[u + U_T1] = e1q / (m1 * CV)
    x[u + U_M2] = m2
    x[u + U_E2] = e2n
    x[u + U_P2] = p2n
    x[u + U_T2] = e2n / (m2 * CV)
    x[u + U_V2] = v2n
    x[u + U_XP] = (v2n - p[P_V2_DEAD]) / p[P_AREA_TOTAL]
    return -h * mi, -h * CP * ti * mi



@njit(cache=True)
def _reservoir_substep(x: np.ndarray, p: np.ndarray, r: int, dm: float, de: float,
                       h: float, kq: float) -> None:
    """Reservoir: units' draw (dm, de) + check-valve charging choke, or held fixed."""
    if p[P_SUPPLY_FIXED] != 0.0:
        x[ACC_M_SUPPLY] -= dm
        x[ACC_H_SUPPLY] -= de
        return
    t_w = p[P_T_AMB]
    pr = x[r + R_P]
    mc, _, dcr = iso6358_flow(p[P_PIPE_P], t_w, pr, x[r + R_T], p[P_ORI_CHOKE], p[P_ORI_CHOKE + 1],
                              p[P_ORI_CHOKE + 2], p[P_BETA_LAM], p[P_ORI_CHOKE + 3])
    if mc < 0.0:  # check valve
        mc = 0.0
        dcr = 0.0
    vr = p[P_VR]
    mc = mc / (1.0 - GAMMA * R_GAS * h / vr * t_w * dcr)
    m = x[r + R_M] + dm + h * mc
    e = x[r + R_E] + de + h * CP * t_w * mc
    x[ACC_M_SUPPLY] += h * mc
    x[ACC_H_SUPPLY] += h * CP * t_w * mc
    eq = _heat(m, e, kq, t_w)
    x[ACC_Q_WALL] += eq - e
    x[r + R_M] = m
    x[r + R_E] = eq
    x[r + R_P] = (GAMMA - 1.0) * eq / vr
    x[r + R_T] = eq / (m * CV)


@njit(cache=True)
def _ramp_alpha(h: float, tau: float) -> float:
    return 1.0 if tau <= 0.0 else 1.0 - math.exp(-h / tau)


@njit(cache=True)
def ep_step(x: np.ndarray, p: np.ndarray, n_units: int, inlet_cmd: np.ndarray,
            exhaust_cmd: np.ndarray, dt_s: float) -> None:
    """Advance all units by dt_s (valve commands 0.0/1.0) in ``substeps`` sub-steps, or
    more if the configuration has a faster chamber (``P_H_MAX``)."""
    if n_units != int(p[P_N_UNITS]):
        raise ValueError("ep_step: n_units differs from the packed parameters")
    nsub = max(int(p[P_SUBSTEPS]), int(math.ceil(dt_s / p[P_H_MAX] - 1e-9)))
    h = dt_s / nsub
    upr = int(p[P_UNITS_PER_RES])
    n_res = int(p[P_N_RES])
    rb0 = ep_reservoir_base(n_units)
    c1 = GAMMA * R_GAS * h / p[P_V1]
    kq1 = h * p[P_HA_1] / CV
    kq2 = h * p[P_HA_2] / CV
    kqr = h * p[P_HA_R] / CV
    a_in = _ramp_alpha(h, p[P_IN_TAU])
    a_ex = _ramp_alpha(h, p[P_EX_TAU])
    dead_in = p[P_IN_DEAD]
    dead_ex = p[P_EX_DEAD]
    for _ in range(nsub):
        for g in range(n_res):
            r = rb0 + g * RX_N
            p_r = x[r + R_P]
            t_r = x[r + R_T]
            dm = 0.0
            de = 0.0
            for i in range(g * upr, min((g + 1) * upr, n_units)):
                u = X_UNIT0 + i * UX_N
                s_in = _valve(x, u + U_IN_OPEN, inlet_cmd[i], h, dead_in, a_in)
                s_ex = _valve(x, u + U_EX_OPEN, exhaust_cmd[i], h, dead_ex, a_ex)
                dmi, dei = _unit_substep(x, p, u, p_r, t_r, s_in, s_ex, h, c1, kq1, kq2)
                dm += dmi
                de += dei
            _reservoir_substep(x, p, r, dm, de, h, kqr)
    x[X_TIME_S] += dt_s


# --- readouts ------------------------------------------------------------------------

@njit(cache=True)
def ep_v1_pressure_pa(x: np.ndarray, i: int) -> float:
    """Output-chamber (sensor) pressure of unit i [Pa abs]."""
    return x[X_UNIT0 + i * UX_N + U_P1]


@njit(cache=True)
def ep_bc_pressure_pa(x: np.ndarray, i: int) -> float:
    """Brake-cylinder pressure of unit i [Pa abs]."""
    return x[X_UNIT0 + i * UX_N + U_P2]


@njit(cache=True)
def ep_bc_pressures_pa(x: np.ndarray, n_units: int, out: np.ndarray) -> None:
    """Fill ``out[i]`` with the brake-cylinder pressure of every unit [Pa abs]."""
    for i in range(n_units):
        out[i] = x[X_UNIT0 + i * UX_N + U_P2]


@njit(cache=True)
def ep_pressures_kpa_g(x: np.ndarray, i: int) -> tuple[float, float]:
    """(V1, V2) pressures of unit i in kPa(g) (the control/UI boundary)."""
    u = X_UNIT0 + i * UX_N
    return (x[u + U_P1] - P_ATM_PA) / 1000.0, (x[u + U_P2] - P_ATM_PA) / 1000.0


@njit(cache=True)
def ep_reservoir_pressure_pa(x: np.ndarray, p: np.ndarray, n_units: int, i: int) -> float:
    """Pressure of the reservoir feeding unit i [Pa abs]."""
    g = i // int(p[P_UNITS_PER_RES])
    return x[ep_reservoir_base(n_units) + g * RX_N + R_P]


@njit(cache=True)
def _sum_inside(x: np.ndarray, p: np.ndarray, n_units: int, s1: int, s2: int, sr: int) -> float:
    """Σ over units of x[s1] + x[s2] plus Σ over reservoirs of x[sr]."""
    acc = 0.0
    for i in range(n_units):
        u = X_UNIT0 + i * UX_N
        acc += x[u + s1] + x[u + s2]
    rb = ep_reservoir_base(n_units)
    for k in range(int(p[P_N_RES])):
        acc += x[rb + k * RX_N + sr]
    return acc


@njit(cache=True)
def ep_mass_inventory_kg(x: np.ndarray, p: np.ndarray, n_units: int) -> tuple[float, float, float]:
    """(mass inside reservoirs+V1+V2, mass supplied, mass exhausted) [kg].

    Conservation: inside − supplied + exhausted is constant.
    """
    return _sum_inside(x, p, n_units, U_M1, U_M2, R_M), x[ACC_M_SUPPLY], x[ACC_M_ATM]


@njit(cache=True)
def ep_energy_inventory_j(x: np.ndarray, p: np.ndarray, n_units: int) -> tuple[float, float, float, float, float]:
    """(internal energy inside, enthalpy supplied, enthalpy exhausted, wall heat in,
    piston work out) [J].  First law: inside − supplied + exhausted − heat + work is constant.
    """
    e = _sum_inside(x, p, n_units, U_E1, U_E2, R_E)
    return e, x[ACC_H_SUPPLY], x[ACC_H_ATM], x[ACC_Q_WALL], x[ACC_W_PISTON]
