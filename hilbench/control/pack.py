"""Pack ControlParams + BrakeChain into the flat float64 vector ``p`` the kernels read.

Everything is converted to SI absolute values here, once.  Layout: scalar block
(``P_*``), then ``n_cars`` car blocks (``PC_*`` offsets, stride ``NPC``) starting at
``P_BLOCKS``, then ``2·n_cars`` bogie blocks (``PB_*``, stride ``NPB``).
"""

from __future__ import annotations

import numpy as np

from hilbench.control.brake_chain import BrakeChain
from hilbench.control.params import ControlParams
from hilbench.jit import njit
from hilbench.units import G_M_S2, P_ATM_PA, kmh_to_m_s

__all__ = ["pack_control", "service_step_decel"]

P_CYCLE_S = 0
P_A_SERVICE_MAX = 1
P_A_EMERGENCY = 2
P_JERK_MAX = 3
P_RHO_TRAILER = 4
P_RHO_MOTOR = 5
P_LOAD_FILTER_S = 6
P_LOAD_MARGIN_PA = 7
P_LOAD_FALLBACK_AW3 = 8
P_MU_DESIGN = 9
P_COVER_TRAILER = 10
P_FADE_START_M_S = 11
P_FADE_END_M_S = 12
P_PREFILL_LEAD_S = 13
P_PREFILL_MARGIN_PA = 14
P_BC_MAX_PA = 15
P_LAP_BAND_PA = 16
P_ERROR_BAND_PA = 17
P_PULSE_GAIN = 18
P_PWM_PERIOD_K = 19
P_MAX_PULSE_K = 20
P_MIN_PULSE_K = 21
P_SETTLE_K = 22
P_RELEASE_BAND_PA = 23
P_WSP_DV_ABS_M_S = 24
P_WSP_DV_REL = 25
P_WSP_SLIP_MAX = 26
P_WSP_DECEL_MAX = 27
P_WSP_REACCEL = 28
P_WSP_REAPPLY_DV_M_S = 29
P_WSP_PULSE_K = 30
P_WSP_PERIOD_K = 31
P_WSP_TIMER_S = 32
P_WSP_MIN_SPEED_M_S = 33
P_WSP_REF_DECEL = 34
P_WSP_REF_ACCEL = 35
P_WSP_DECEL_FILTER_S = 36
P_STALE_HOLD_S = 37
P_STALE_EMERGENCY = 38
P_LATCH_EMERGENCY = 39
P_VT_MAX_SPEED_M_S = 40
P_N_CARS = 41
P_P_ATM = 42
P_G = 43
P_FILL_RATE_PA_S = 44
P_VENT_RATE_PA_S = 45
P_VALVE_LAG_S = 46
P_RATE_ADAPT = 47
P_SETTLE_STEP_PA = 48
P_SETTLE_MAX_K = 49
P_RELEASE_TAIL_K = 50
P_CMD_DELAY_K = 51
P_EB_DEAD_K = 52  # modelled TCU dead time, cycles
P_EB_LAG_S = 53  # modelled TCU lag, s
P_AIR_HORIZON_K = 54  # prediction horizon of the electric force for the air, cycles
P_EB_RATE_FILTER_S = 55
P_SLACK_FILL_S = 56
P_BUILD_UP_LAG_S = 57  # s
P_EB_RAIL_PER_REPORTED = 58  # rail force per unit of the TCU's reported/requested force
P_AIR_CREDIT = 59  # share of the estimated air force the emergency hand-over counts on
P_BLOCKS = 60

PC_IS_MOTOR = 0
PC_MASS_AW0 = 1
PC_MASS_AW3 = 2
PC_SPRING_AW0_PA = 3
PC_SPRING_AW3_PA = 4
NPC = 5

PB_AREA_M2 = 0
PB_SPRING_N = 1
PB_GAIN = 2
PB_MU_SLOPE = 3  # relative shoe-μ change per m/s above the nominal speed (1/(m/s))
PB_MU_V_NOM = 4  # speed of the nominal μ (m/s)
NPB = 5


@njit(cache=True, inline="always")
def car_base(p: np.ndarray, car: int) -> int:
    """Offset of car block ``car`` in ``p``."""
    return P_BLOCKS + car * NPC


@njit(cache=True, inline="always")
def bogie_base(p: np.ndarray, bogie: int) -> int:
    """Offset of bogie block ``bogie`` in ``p``."""
    return P_BLOCKS + int(p[P_N_CARS]) * NPC + bogie * NPB


def _cycles(period_s: float, cycle_s: float) -> float:
    return float(max(1, round(period_s / cycle_s)))


def pack_control(params: ControlParams, rigging: BrakeChain) -> np.ndarray:
    """Flat parameter vector for the BCU kernels (SI, absolute pressures, cycle counts)."""
    c, kpa = params.cycle_s, 1000.0
    d, ld, bl, v, w, fb = (params.demand, params.load, params.blending, params.valves, params.wsp, params.fallback)
    n_cars = len(rigging.cars)
    p = np.zeros(P_BLOCKS + n_cars * NPC + 2 * n_cars * NPB)
    scalars = {
        P_CYCLE_S: c,
        P_A_SERVICE_MAX: d.service_decel_max_m_s2,
        P_A_EMERGENCY: d.emergency_decel_m_s2,
        P_JERK_MAX: d.jerk_max_m_s3,
        P_RHO_TRAILER: ld.rotating_mass_factor_trailer,
        P_RHO_MOTOR: ld.rotating_mass_factor_motor,
        P_LOAD_FILTER_S: ld.filter_s,
        P_LOAD_MARGIN_PA: ld.implausible_margin_kpa * kpa,
        P_LOAD_FALLBACK_AW3: ld.fallback_load == "AW3",
        P_MU_DESIGN: bl.design_adhesion,
        P_COVER_TRAILER: bl.trailer_cover_fraction,
        P_FADE_START_M_S: kmh_to_m_s(bl.fade_start_kmh),
        P_FADE_END_M_S: kmh_to_m_s(bl.fade_end_kmh),
        P_PREFILL_LEAD_S: bl.prefill_lead_time_s,
        P_PREFILL_MARGIN_PA: bl.prefill_margin_kpa * kpa,
        P_BC_MAX_PA: P_ATM_PA + params.pressure.bc_max_kpa_g * kpa,
        P_LAP_BAND_PA: v.lap_band_kpa * kpa,
        P_ERROR_BAND_PA: v.error_band_kpa * kpa,
        P_PULSE_GAIN: v.pulse_gain,
        P_PWM_PERIOD_K: _cycles(v.pwm_period_s, c),
        P_MAX_PULSE_K: _cycles(v.max_pulse_s, c),
        P_MIN_PULSE_K: _cycles(v.min_pulse_s, c),
        P_SETTLE_K: float(round(v.settle_s / c)),
        P_RELEASE_BAND_PA: v.release_band_kpa * kpa,
        P_FILL_RATE_PA_S: v.fill_rate_kpa_s * kpa,
        P_VENT_RATE_PA_S: v.vent_rate_kpa_s * kpa,
        P_VALVE_LAG_S: v.valve_lag_s,
        P_RATE_ADAPT: v.rate_adapt_gain,
        P_SETTLE_STEP_PA: v.settle_rate_kpa_s * kpa * c,
        P_SETTLE_MAX_K: float(round(v.settle_max_s / c)),
        P_RELEASE_TAIL_K: float(round(v.release_tail_s / c)),
        P_CMD_DELAY_K: float(round(d.command_delay_s / c)),
        P_EB_DEAD_K: float(round(bl.ebrake_dead_time_s / c)),
        P_EB_LAG_S: bl.ebrake_lag_s,
        P_AIR_HORIZON_K: float(round(bl.air_response_time_s / c)),
        P_EB_RATE_FILTER_S: bl.rate_filter_s,
        P_BUILD_UP_LAG_S: bl.build_up_lag_s,
        P_SLACK_FILL_S: v.slack_fill_s,
        P_WSP_DV_ABS_M_S: kmh_to_m_s(w.speed_diff_abs_kmh),
        P_WSP_DV_REL: w.speed_diff_rel,
        P_WSP_SLIP_MAX: w.slip_max,
        P_WSP_DECEL_MAX: w.wheel_decel_max_m_s2,
        P_WSP_REACCEL: w.reaccel_m_s2,
        P_WSP_REAPPLY_DV_M_S: kmh_to_m_s(w.reapply_speed_diff_kmh),
        P_WSP_PULSE_K: _cycles(w.reapply_pulse_s, c),
        P_WSP_PERIOD_K: _cycles(w.reapply_period_s, c),
        P_WSP_TIMER_S: w.safety_timer_s,
        P_WSP_MIN_SPEED_M_S: kmh_to_m_s(w.min_speed_kmh),
        P_WSP_REF_DECEL: w.ref_decel_limit_m_s2,
        P_WSP_REF_ACCEL: w.ref_accel_limit_m_s2,
        P_WSP_DECEL_FILTER_S: w.decel_filter_s,
        P_STALE_HOLD_S: fb.stale_hold_s,
        P_STALE_EMERGENCY: fb.stale_action == "emergency",
        P_LATCH_EMERGENCY: fb.latch_emergency,
        P_VT_MAX_SPEED_M_S: kmh_to_m_s(params.valve_test.max_speed_kmh),
        P_N_CARS: n_cars,
        P_P_ATM: P_ATM_PA,
        P_G: G_M_S2,
        P_EB_RAIL_PER_REPORTED: rigging.ebrake_rail_per_reported,
        P_AIR_CREDIT: rigging.air_credit_fraction,
    }
    for i, value in scalars.items():
        p[i] = float(value)
    for k, car in enumerate(rigging.cars):
        b = P_BLOCKS + k * NPC
        p[b + PC_IS_MOTOR] = float(car.is_motor)
        p[b + PC_MASS_AW0] = car.mass_aw0_kg
        p[b + PC_MASS_AW3] = car.mass_aw3_kg
        p[b + PC_SPRING_AW0_PA] = car.air_spring_aw0_pa
        p[b + PC_SPRING_AW3_PA] = car.air_spring_aw3_pa
    for j, bogie in enumerate(rigging.bogies):
        b = P_BLOCKS + n_cars * NPC + j * NPB
        p[b + PB_AREA_M2] = bogie.piston_area_m2
        p[b + PB_SPRING_N] = bogie.return_spring_n
        p[b + PB_GAIN] = bogie.force_gain
        p[b + PB_MU_SLOPE] = kmh_to_m_s(1.0) ** -1 * bogie.shoe_mu_slope_per_kmh / bogie.shoe_mu
        p[b + PB_MU_V_NOM] = kmh_to_m_s(bogie.shoe_mu_speed_kmh)
    return p


def service_step_decel(step: int, params: ControlParams) -> float:
    """Deceleration demand [m/s²] of master-controller service step ``step`` (0..N): n/N·a_max."""
    n = params.demand.service_steps
    if not 0 <= step <= n:
        raise ValueError(f"step: expected 0..{n}, got {step}")
    return step / n * params.demand.service_decel_max_m_s2
