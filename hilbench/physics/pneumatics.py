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

The index constants of ``x`` and ``p`` (re-exported here) are in
:mod:`hilbench.physics.pneumatics_layout`, the sub-step kernels in
:mod:`hilbench.physics.pneumatics_substep`.  Unit i is fed by reservoir
``i // units_per_reservoir``.
"""

from __future__ import annotations

import logging
import math

import numpy as np

from hilbench.errors import ConfigError
from hilbench.jit import njit
from hilbench.physics import pneumatics_layout as _layout
from hilbench.physics.orifice import orifice_consts
from hilbench.physics.pneumatic_params import EpBrakeParams, OrificeParams
from hilbench.physics.pneumatics_layout import *  # noqa: F403  (index constants are part of this API)
from hilbench.physics.pneumatics_substep import ramp_alpha, reservoir_substep, unit_substep, valve_update
from hilbench.units import P_ATM_PA

logger = logging.getLogger(__name__)

_BIG_PA = 1.0e30  # piston thresholds of a rigid (bench) cylinder: never reached

__all__ = [  # noqa: PLE0604  (_layout.__all__ is a list of str, which ruff cannot see through)
    "pack_ep",
    "ep_initial_state",
    "ep_step",
    "ep_step_consts",
    "ep_advance",
    "ep_v1_pressure_pa",
    "ep_bc_pressure_pa",
    "ep_bc_pressures_pa",
    "ep_v1_pressures_pa",
    "ep_pressures_kpa_g",
    "ep_reservoir_pressure_pa",
    "ep_mass_inventory_kg",
    "ep_energy_inventory_j",
    *_layout.__all__,
]


def _pack_orifice(p: np.ndarray, base: int, o: OrificeParams, beta: float, scale: float) -> None:
    k, b, inv_1mb, lam = orifice_consts(o.sonic_conductance(), o.critical_pressure_ratio, beta)
    p[base : base + 4] = (k * scale, b, inv_1mb, lam)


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
        if bc.piston is None:
            raise ConfigError("ep_brake.brake_cylinder.piston: missing (needed with mode: vehicle)")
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
    if params.dump_valve is not None:
        _pack_orifice(p, P_ORI_DUMP, params.dump_valve.orifice, beta, 1.0)
        p[P_DUMP_DEAD] = params.dump_valve.dead_time_s
        p[P_DUMP_TAU] = params.dump_valve.ramp_time_constant_s
    p[P_H_MAX] = _max_substep_s(p)
    if 1e-3 / p[P_H_MAX] > params.substeps:
        logger.info(
            "ep_brake: %d sub-steps per 1 ms needed (configured %d): V1 fills in %.3g ms",
            math.ceil(1e-3 / p[P_H_MAX]),
            params.substeps,
            p[P_H_MAX] * SUBSTEPS_PER_FILL * 1e3,
        )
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
    rate_2 = GAMMA * R_GAS * t / p[P_V2_DEAD] * (k_t + p[P_ORI_DUMP]) * p_s / math.sqrt(t)
    return (p_s - P_ATM_PA) / max(rate_1, rate_2) / SUBSTEPS_PER_FILL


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


EpConsts = tuple[int, float, float, float, float, float, float, float, float, float, float, float, float, float]
"""What one ``ep_step`` of a given dt needs besides ``x`` and ``p`` (:func:`ep_step_consts`)."""


@njit(cache=True, inline="always")
def ep_step_consts(p: np.ndarray, dt_s: float) -> EpConsts:
    """The sub-step count and every constant of a sub-step for steps of ``dt_s``: computed once per
    run by the closed-loop kernel (three of them are exponentials), once per call by ``ep_step``."""
    nsub = max(int(p[P_SUBSTEPS]), int(math.ceil(dt_s / p[P_H_MAX] - 1e-9)))
    h = dt_s / nsub
    return (
        nsub,
        h,
        GAMMA * R_GAS * h / p[P_V1],  # c1
        h * p[P_HA_1] / CV,  # kq1
        h * p[P_HA_2] / CV,  # kq2
        h * p[P_HA_R] / CV,  # kqr
        ramp_alpha(h, p[P_IN_TAU]),
        ramp_alpha(h, p[P_EX_TAU]),
        ramp_alpha(h, p[P_DUMP_TAU]),
        GAMMA * R_GAS * h,  # grh
        (GAMMA - 1.0) / p[P_V1],  # g1_v1
        1.0 / p[P_AREA_TOTAL],  # inv_area
        GAMMA * R_GAS * h * p[P_T_AMB] / p[P_VR],  # cr: the charging choke's implicit factor
        (GAMMA - 1.0) / p[P_VR],  # g1_vr
    )


@njit(cache=True, _nrt=False, error_model="numpy")  # allocates nothing; no fast-math (bitwise = the lanes)
def ep_advance(
    x: np.ndarray,
    p: np.ndarray,
    n_units: int,
    inlet_cmd: np.ndarray,
    exhaust_cmd: np.ndarray,
    dt_s: float,
    k: EpConsts,
) -> None:
    """:func:`ep_step` with its constants ``k = ep_step_consts(p, dt_s)`` given.

    The sub-step functions in lane addressing with one lane (``w = 1``) on views of ``x``: the
    accumulators are ``x[0:]`` itself, each unit and reservoir its block.  The batched kernel
    :func:`hilbench.physics.ep_lanes.ep_advance_lanes` runs the same functions over lanes."""
    if n_units != int(p[P_N_UNITS]):
        raise ValueError("ep_step: n_units differs from the packed parameters")
    nsub, h, c1, kq1, kq2, kqr, a_in, a_ex, a_dump, grh, g1_v1, inv_area, cr, g1_vr = k
    upr = int(p[P_UNITS_PER_RES])
    n_res = int(p[P_N_RES])
    rb0 = ep_reservoir_base(n_units)
    dead_in = p[P_IN_DEAD]
    dead_ex = p[P_EX_DEAD]
    dead_dump = p[P_DUMP_DEAD]
    for _ in range(nsub):
        for g in range(n_res):
            r = rb0 + g * RX_N
            xr = x[r : r + RX_N]
            p_r = xr[R_P]
            t_r = xr[R_T]
            dm = 0.0
            de = 0.0
            for i in range(g * upr, min((g + 1) * upr, n_units)):
                u = X_UNIT0 + i * UX_N
                xu = x[u : u + UX_N]
                s_in = valve_update(xu, U_IN_OPEN, 1, 0, inlet_cmd[i], h, dead_in, a_in)
                s_ex = valve_update(xu, U_EX_OPEN, 1, 0, exhaust_cmd[i], h, dead_ex, a_ex)
                s_dump = valve_update(
                    xu, U_DUMP_OPEN, 1, 0, 1.0 if exhaust_cmd[i] >= 1.5 else 0.0, h, dead_dump, a_dump
                )
                dmi, dei = unit_substep(
                    xu, 1, 0, p, x, p_r, t_r, s_in, s_ex, s_dump, h, c1, kq1, kq2, grh, g1_v1, inv_area, True, True
                )
                dm += dmi
                de += dei
            reservoir_substep(xr, 1, 0, p, x, dm, de, h, kqr, cr, g1_vr)
    x[X_TIME_S] += dt_s


@njit(cache=True, _nrt=False)  # no reference counting: the step allocates nothing
def ep_step(
    x: np.ndarray, p: np.ndarray, n_units: int, inlet_cmd: np.ndarray, exhaust_cmd: np.ndarray, dt_s: float
) -> None:
    """Advance all units by dt_s in ``substeps`` sub-steps, or more if the configuration has a
    faster chamber (``P_H_MAX``).  Valve commands: inlet 0/1; exhaust 0 closed, 1 EP exhaust
    open, 2 EP exhaust and the WSP dump valve at the cylinder open (the BCU's WSP dump)."""
    ep_advance(x, p, n_units, inlet_cmd, exhaust_cmd, dt_s, ep_step_consts(p, dt_s))


# --- readouts ------------------------------------------------------------------------


@njit(cache=True)
def ep_v1_pressure_pa(x: np.ndarray, i: int) -> float:
    """Output-chamber (sensor) pressure of unit i [Pa abs]."""
    return x[X_UNIT0 + i * UX_N + U_P1]


@njit(cache=True)
def ep_bc_pressure_pa(x: np.ndarray, i: int) -> float:
    """Brake-cylinder pressure of unit i [Pa abs]."""
    return x[X_UNIT0 + i * UX_N + U_P2]


@njit(cache=True, inline="always")
def ep_bc_pressures_pa(x: np.ndarray, n_units: int, out: np.ndarray) -> None:
    """Fill ``out[i]`` with the brake-cylinder pressure of every unit [Pa abs]."""
    for i in range(n_units):
        out[i] = x[X_UNIT0 + i * UX_N + U_P2]


@njit(cache=True, inline="always")
def ep_v1_pressures_pa(x: np.ndarray, n_units: int, out: np.ndarray) -> None:
    """Fill ``out[i]`` with the output-chamber (sensor) pressure of every unit [Pa abs]."""
    for i in range(n_units):
        out[i] = x[X_UNIT0 + i * UX_N + U_P1]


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
