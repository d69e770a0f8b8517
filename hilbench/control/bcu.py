"""Per-bogie brake-control kernels: ``bcu_init``, ``bcu_demand``, ``bcu_control``.

Call order every controller cycle (dt_s = cycle_s; PWM timing counts cycles):

1. write the inputs u (layout.py), call ``bcu_demand(s, p, u, y, dt_s)`` on every bogie;
2. ``blend(...)`` over all bogies (blending.py) and write each result to u[U_AIR_FORCE_N]
   with u[U_BLEND_VALID] = 1 (or 0 when no allocation arrived: the bogie brakes its own
   demand with air);
3. ``bcu_control(s, p, u, y, dt_s)`` → y[Y_INLET], y[Y_EXHAUST], y[Y_TARGET_PA] ...

Demand: a_cmd follows the commanded deceleration at ±j_max (emergency: jumps to
a_emergency, not limited); the bogie's demand F = (1+ρ)·m_car·a_cmd/2 with m_car from
load weighing.  Fallback: a command with inputs_valid = 0, an unknown mode, a
non-finite demand or a valve test above its speed limit is not used; the last valid
command is held for ``stale_hold_s``, then (``stale_action: emergency``) the bogie
brakes in emergency, latched until a valid release command when ``latch_emergency``.
"""

from __future__ import annotations

import numpy as np

from hilbench.control.layout import (
    CMD_RING_CAP,
    FAULT_BAD_COMMAND,
    FAULT_BLEND_STALE,
    FAULT_FALLBACK_EMERGENCY,
    FAULT_LOAD_SIGNAL,
    FAULT_SENSOR,
    FAULT_STALE_COMMAND,
    FAULT_TARGET_CLAMPED,
    FAULT_WSP_TIMEOUT,
    MODE_EMERGENCY,
    MODE_RELEASE,
    MODE_SERVICE,
    MODE_VALVE_TEST,
    N_S,
    PWM_VALVE_EXHAUST,
    PWM_VALVE_INLET,
    S_A_CMD,
    S_AIR_SPRING_F,
    S_BOGIE,
    S_CAR,
    S_CMD_POS,
    S_CMD_RING0,
    S_ELECTRIC_OK,
    S_FAULTS,
    S_FORCE_DEMAND,
    S_INIT,
    S_LAST_BLENDED,
    S_LAST_DEMAND,
    S_LAST_MODE,
    S_LATCHED,
    S_MASS,
    S_MODE_EFF,
    S_STALE_T,
    S_VALVE_ADAPT,
    S_VREF,
    S_VT_K,
    S_WSP_STATE,
    U_AIR_FORCE_N,
    U_AIR_SPRING_PA,
    U_BLEND_VALID,
    U_BLENDED,
    U_DEMAND_M_S2,
    U_INPUTS_VALID,
    U_MODE,
    U_PWM_ON_S,
    U_PWM_PERIOD_S,
    U_PWM_VALVE,
    U_V1_PRESSURE_PA,
    WSP_DUMP,
    WSP_HOLD,
    WSP_IDLE,
    WSP_REAPPLY,
    WSP_TIMEOUT,
    Y_ADHESION_CAP_N,
    Y_AIR_FORCE_N,
    Y_CAR_MASS_KG,
    Y_DECEL_CMD_M_S2,
    Y_ELECTRIC_OK,
    Y_EXHAUST,
    Y_FAULTS,
    Y_FORCE_DEMAND_N,
    Y_INLET,
    Y_MODE,
    Y_PREFILL,
    Y_REF_SPEED_M_S,
    Y_TARGET_PA,
    Y_VALVE_STATE,
    Y_WSP_ACTIVE,
    Y_WSP_STATE,
)
from hilbench.control.pack import (
    P_A_EMERGENCY,
    P_A_SERVICE_MAX,
    P_BC_MAX_PA,
    P_CMD_DELAY_K,
    P_CYCLE_S,
    P_ERROR_BAND_PA,
    P_FADE_START_M_S,
    P_G,
    P_JERK_MAX,
    P_LATCH_EMERGENCY,
    P_LOAD_FALLBACK_AW3,
    P_LOAD_FILTER_S,
    P_LOAD_MARGIN_PA,
    P_MU_DESIGN,
    P_P_ATM,
    P_PREFILL_LEAD_S,
    P_PREFILL_MARGIN_PA,
    P_RHO_MOTOR,
    P_RHO_TRAILER,
    P_STALE_EMERGENCY,
    P_STALE_HOLD_S,
    P_VT_MAX_SPEED_M_S,
    PC_IS_MOTOR,
    PC_MASS_AW0,
    PC_MASS_AW3,
    PC_SPRING_AW0_PA,
    PC_SPRING_AW3_PA,
    car_base,
)
from hilbench.control.valves import (
    target_pressure_pa,
    valve_reset,
    valve_state_report,
    valve_step,
    zero_force_pressure_pa,
)
from hilbench.control.wsp import wsp_detect, wsp_reference, wsp_valves
from hilbench.jit import njit

__all__ = [
    "bcu_init",
    "bcu_demand",
    "bcu_control",
    "emergency_target_pa",
    "load_weighed_mass_kg",
    "rotating_mass_factor",
]


@njit(cache=True)
def bcu_init(p: np.ndarray, bogie_index: int) -> np.ndarray:
    """Fresh state of the controller of bogie ``bogie_index`` (0-based): released, no history."""
    s = np.zeros(N_S)
    s[S_BOGIE] = bogie_index
    s[S_CAR] = bogie_index // 2
    s[S_LAST_MODE] = MODE_RELEASE
    s[S_MODE_EFF] = MODE_RELEASE
    s[S_WSP_STATE] = WSP_IDLE
    valve_reset(s, p)
    return s


@njit(cache=True, inline="always")
def rotating_mass_factor(p: np.ndarray, car: int) -> float:
    """ρ of car ``car`` (by its type)."""
    return p[P_RHO_MOTOR] if p[car_base(p, car) + PC_IS_MOTOR] > 0.5 else p[P_RHO_TRAILER]


@njit(cache=True, inline="always")
def load_weighed_mass_kg(p: np.ndarray, car: int, air_spring_pa: float) -> float:
    """Car mass from the air-spring pressure: linear AW0→AW3, clamped to [m_AW0, m_AW3]."""
    c = car_base(p, car)
    p0, p3 = p[c + PC_SPRING_AW0_PA], p[c + PC_SPRING_AW3_PA]
    m0, m3 = p[c + PC_MASS_AW0], p[c + PC_MASS_AW3]
    x = min(1.0, max(0.0, (air_spring_pa - p0) / (p3 - p0)))
    return m0 + x * (m3 - m0)


@njit(cache=True, inline="always")
def _load(s: np.ndarray, p: np.ndarray, u: np.ndarray, dt_s: float) -> int:
    """Filter the load signal, check plausibility, update S_MASS; returns fault bits."""
    car = int(s[S_CAR])
    c = car_base(p, car)
    raw = u[U_AIR_SPRING_PA]
    margin = p[P_LOAD_MARGIN_PA]
    if not (p[c + PC_SPRING_AW0_PA] - margin <= raw <= p[c + PC_SPRING_AW3_PA] + margin):
        s[S_MASS] = p[c + PC_MASS_AW3] if p[P_LOAD_FALLBACK_AW3] > 0.5 else p[c + PC_MASS_AW0]
        return FAULT_LOAD_SIGNAL
    if s[S_INIT] == 0.0 or s[S_AIR_SPRING_F] <= 0.0:
        s[S_AIR_SPRING_F] = raw
    else:
        s[S_AIR_SPRING_F] += dt_s / (p[P_LOAD_FILTER_S] + dt_s) * (raw - s[S_AIR_SPRING_F])
    s[S_MASS] = load_weighed_mass_kg(p, car, s[S_AIR_SPRING_F])
    return 0


@njit(cache=True, inline="always")
def _delayed_command(s: np.ndarray, p: np.ndarray, u: np.ndarray) -> tuple[float, float, float]:
    """The train command ``command_delay_s`` ago (a ring of CMD_RING_CAP cycles in ``s``).

    Emergency passes at once (hard-wired loop); until the ring has history the delayed
    command is a release.
    """
    k = int(p[P_CMD_DELAY_K])
    if k <= 0:
        return u[U_MODE], u[U_DEMAND_M_S2], u[U_BLENDED]
    pos = int(s[S_CMD_POS])
    w = S_CMD_RING0 + 3 * pos
    s[w] = u[U_MODE]
    s[w + 1] = u[U_DEMAND_M_S2]
    s[w + 2] = u[U_BLENDED]
    r = S_CMD_RING0 + 3 * ((pos - k) % CMD_RING_CAP)
    s[S_CMD_POS] = (pos + 1) % CMD_RING_CAP
    if u[U_MODE] == MODE_EMERGENCY:
        return u[U_MODE], u[U_DEMAND_M_S2], u[U_BLENDED]
    return s[r], s[r + 1], s[r + 2]


@njit(cache=True, inline="always")
def _command(s: np.ndarray, p: np.ndarray, u: np.ndarray, dt_s: float) -> int:
    """Validate the train command, apply the stale/bad-command fallback; sets S_MODE_EFF."""
    mode, demand, blended = _delayed_command(s, p, u)
    known = mode == MODE_RELEASE or mode == MODE_SERVICE or mode == MODE_EMERGENCY or mode == MODE_VALVE_TEST
    sane = known and np.isfinite(demand) and not (mode == MODE_VALVE_TEST and s[S_VREF] > p[P_VT_MAX_SPEED_M_S])
    valid = u[U_INPUTS_VALID] > 0.5
    faults = 0
    fallback = False
    if valid and sane:
        s[S_STALE_T] = 0.0
        s[S_LAST_MODE] = mode
        s[S_LAST_DEMAND] = demand
        s[S_LAST_BLENDED] = blended
        if mode == MODE_RELEASE:
            s[S_LATCHED] = 0.0
    else:
        faults |= FAULT_STALE_COMMAND if not valid else FAULT_BAD_COMMAND
        s[S_STALE_T] += dt_s
        if s[S_STALE_T] > p[P_STALE_HOLD_S] + 1e-9 and p[P_STALE_EMERGENCY] > 0.5:  # 1e-9: sum of dt
            fallback = True
            if p[P_LATCH_EMERGENCY] > 0.5:
                s[S_LATCHED] = 1.0
    s[S_MODE_EFF] = s[S_LAST_MODE]
    if fallback or s[S_LATCHED] > 0.5:
        s[S_MODE_EFF] = MODE_EMERGENCY
        faults |= FAULT_FALLBACK_EMERGENCY
    return faults


@njit(cache=True, inline="always")
def _jerk_limited_decel(s: np.ndarray, p: np.ndarray, dt_s: float) -> None:
    """a_cmd → the mode's deceleration at ±j_max; emergency jumps (not jerk-limited)."""
    mode = int(s[S_MODE_EFF])
    if mode == MODE_EMERGENCY:
        s[S_A_CMD] = p[P_A_EMERGENCY]
        return
    if mode == MODE_VALVE_TEST:
        s[S_A_CMD] = 0.0
        return
    goal = 0.0
    if mode == MODE_SERVICE:
        goal = min(max(s[S_LAST_DEMAND], 0.0), p[P_A_SERVICE_MAX])
    step = p[P_JERK_MAX] * dt_s
    s[S_A_CMD] = min(max(goal, s[S_A_CMD] - step), s[S_A_CMD] + step)


@njit(cache=True, inline="always")
def bcu_demand(s: np.ndarray, p: np.ndarray, u: np.ndarray, y: np.ndarray, dt_s: float) -> None:
    """Stage 1: command + fallback, load weighing, jerk-limited force demand, WSP detection."""
    car = int(s[S_CAR])
    faults = wsp_reference(s, p, u, dt_s)
    faults |= _load(s, p, u, dt_s)
    s[S_INIT] = 1.0
    faults |= _command(s, p, u, dt_s)
    _jerk_limited_decel(s, p, dt_s)
    mode = int(s[S_MODE_EFF])
    m = s[S_MASS]
    s[S_FORCE_DEMAND] = (1.0 + rotating_mass_factor(p, car)) * m * s[S_A_CMD] / 2.0
    # blended service, and the jerk-limited ramp-down after a blended release
    blendable = mode == MODE_SERVICE or mode == MODE_RELEASE
    s[S_ELECTRIC_OK] = 1.0 if (blendable and s[S_LAST_BLENDED] > 0.5) else 0.0
    braking = (mode == MODE_SERVICE or mode == MODE_EMERGENCY) and s[S_A_CMD] > 0.0
    wsp_detect(s, p, dt_s, braking)
    s[S_FAULTS] = faults
    y[Y_FORCE_DEMAND_N] = s[S_FORCE_DEMAND]
    y[Y_ADHESION_CAP_N] = p[P_MU_DESIGN] * m * p[P_G] / 2.0
    y[Y_ELECTRIC_OK] = s[S_ELECTRIC_OK]
    y[Y_DECEL_CMD_M_S2] = s[S_A_CMD]
    y[Y_CAR_MASS_KG] = m
    y[Y_MODE] = mode
    y[Y_REF_SPEED_M_S] = s[S_VREF]
    y[Y_FAULTS] = faults


@njit(cache=True, inline="always")
def _valve_test(s: np.ndarray, p: np.ndarray, u: np.ndarray) -> tuple[bool, bool]:
    """PWM pass-through: the chosen valve is on for the first on-time cycles of every period."""
    cyc = p[P_CYCLE_S]
    period_k = max(1, int(np.floor(u[U_PWM_PERIOD_S] / cyc + 0.5)))
    on_k = min(period_k, max(0, int(np.floor(u[U_PWM_ON_S] / cyc + 0.5))))
    k = int(s[S_VT_K]) % period_k
    s[S_VT_K] = (k + 1) % period_k
    on = k < on_k
    valve = int(u[U_PWM_VALVE])
    return on and valve == PWM_VALVE_INLET, on and valve == PWM_VALVE_EXHAUST


@njit(cache=True, inline="always")
def emergency_target_pa(p: np.ndarray, bogie: int, mass_kg: float, speed_m_s: float) -> float:
    """The bogie's emergency target [Pa abs] for a weighed car mass: (1+ρ)·m·a_e/2 as a target
    pressure (``speed_m_s`` < 0: unknown, nominal shoe μ), within the BC ceiling; also the
    load's maximum of every target."""
    f_emergency = (1.0 + rotating_mass_factor(p, bogie // 2)) * mass_kg * p[P_A_EMERGENCY] / 2.0
    return min(target_pressure_pa(p, bogie, f_emergency, speed_m_s), p[P_BC_MAX_PA])


@njit(cache=True, inline="always")
def _target(s: np.ndarray, p: np.ndarray, force_n: float) -> tuple[float, bool, int]:
    """Air force → (target Pa abs, release?, fault bits); clamped to the load's emergency maximum."""
    bogie = int(s[S_BOGIE])
    if force_n <= 0.0:
        return p[P_P_ATM], True, 0
    p_max = emergency_target_pa(p, bogie, s[S_MASS], s[S_VREF])
    target = target_pressure_pa(p, bogie, force_n, s[S_VREF])
    if target > p_max * (1.0 + 1e-12):
        return p_max, False, FAULT_TARGET_CLAMPED
    return target, False, 0


@njit(cache=True, inline="always")
def bcu_control(s: np.ndarray, p: np.ndarray, u: np.ndarray, y: np.ndarray, dt_s: float) -> None:
    """Stage 3: air force → target BC pressure → inlet/exhaust (with WSP, valve test, pre-fill)."""
    faults = int(s[S_FAULTS])
    mode = int(s[S_MODE_EFF])
    meas = u[U_V1_PRESSURE_PA]
    prefill = False
    force = 0.0
    if mode == MODE_VALVE_TEST:
        valve_reset(s, p)
        s[S_WSP_STATE] = WSP_IDLE
        inlet, exhaust = _valve_test(s, p, u)
        target = p[P_P_ATM]
    else:
        s[S_VT_K] = 0.0
        ok = s[S_ELECTRIC_OK] > 0.5
        if ok and u[U_BLEND_VALID] > 0.5:
            force = max(u[U_AIR_FORCE_N], 0.0)
        else:
            force = s[S_FORCE_DEMAND]
            if ok:
                faults |= FAULT_BLEND_STALE
        target, release, tf = _target(s, p, force)
        faults |= tf
        a = s[S_A_CMD]
        if ok and a > 0.0 and s[S_VREF] <= p[P_FADE_START_M_S] + a * p[P_PREFILL_LEAD_S]:
            p_fill = zero_force_pressure_pa(p, int(s[S_BOGIE])) + p[P_PREFILL_MARGIN_PA]
            if target < p_fill:
                target, release, prefill = p_fill, False, True
        if not (meas >= 0.5 * p[P_P_ATM]):  # also catches NaN: no trustworthy pressure, hold
            faults |= FAULT_SENSOR
            valve_reset(s, p)
            inlet, exhaust = False, False
        else:
            inlet, exhaust = valve_step(s, p, target, meas, release)
            need_more = not release and target - meas > p[P_ERROR_BAND_PA]
            inlet, exhaust, overriding = wsp_valves(s, p, inlet, exhaust, need_more)
            if overriding:  # WSP has the valves: nothing to learn from this pulse
                s[S_VALVE_ADAPT] = 0.0
                if int(s[S_WSP_STATE]) != WSP_HOLD:
                    valve_reset(s, p)
    wsp = int(s[S_WSP_STATE])
    if wsp == WSP_TIMEOUT:
        faults |= FAULT_WSP_TIMEOUT
    y[Y_INLET] = 1.0 if inlet else 0.0
    y[Y_EXHAUST] = 1.0 if (exhaust and not inlet) else 0.0
    if wsp == WSP_DUMP and mode != MODE_VALVE_TEST and y[Y_EXHAUST] > 0.0:
        y[Y_EXHAUST] = 2.0  # the WSP dump valve at the cylinder opens too (ep_step: exhaust command 2)
    y[Y_TARGET_PA] = target
    y[Y_WSP_STATE] = wsp
    y[Y_WSP_ACTIVE] = 1.0 if (wsp == WSP_HOLD or wsp == WSP_DUMP or wsp == WSP_REAPPLY) else 0.0
    y[Y_AIR_FORCE_N] = force
    y[Y_PREFILL] = 1.0 if prefill else 0.0
    y[Y_VALVE_STATE] = valve_state_report(s)
    y[Y_FAULTS] = faults
