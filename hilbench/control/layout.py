"""Index constants of the per-bogie BCU vectors: inputs ``u``, outputs ``y``, state ``s``.

All vectors are float64; flags are 0.0/1.0; pressures absolute Pa; speeds m/s.
Module-level ints are compile-time constants inside numba kernels.

Inputs ``u`` (written by the caller before each stage):

=====================  =====  =========================================================
U_MODE                 enum   train command: MODE_RELEASE/SERVICE/EMERGENCY/VALVE_TEST
U_DEMAND_M_S2          m/s²   service demand as a continuous deceleration, 0..a_max
                              (a step n of N maps to n/N·a_max: ``service_step_decel``)
U_BLENDED              0/1    1 = electropneumatic compound (blending), 0 = pure air
U_INPUTS_VALID         0/1    0 = train command stale (fallback, see FallbackParams)
U_AIR_SPRING_PA        Pa     air-spring (load) pressure of this bogie's car, absolute
U_REF_SPEED_M_S        m/s    train reference speed from the train side (≥ 0)
U_AXLE_SPEED0_M_S      m/s    surface speed Ω·Rw of the bogie's front axle
U_AXLE_SPEED1_M_S      m/s    surface speed of the rear axle
U_V1_PRESSURE_PA       Pa     sensor pressure in the output chamber V1, absolute
U_AIR_FORCE_N          N      air force allocated to this bogie by ``blend`` (≥ 0)
U_BLEND_VALID          0/1    0 = no allocation from the blending master: pure air
U_PWM_PERIOD_S         s      valve test: PWM period
U_PWM_ON_S             s      valve test: on-time per period
U_PWM_VALVE            enum   valve test: PWM_VALVE_NONE/INLET/EXHAUST
=====================  =====  =========================================================

Outputs ``y`` (bcu_demand fills the demand part, bcu_control the valve part):

=====================  =====  =========================================================
Y_INLET, Y_EXHAUST     0/1    valve commands (never both 1); Y_EXHAUST = 2 while WSP dumps:
                              EP exhaust and the dump valve at the cylinder
Y_TARGET_PA            Pa     target BC pressure (absolute; atmosphere = release)
Y_WSP_ACTIVE           0/1    WSP holding, dumping or re-applying
Y_WSP_STATE            enum   WSP_IDLE/HOLD/DUMP/REAPPLY/TIMEOUT
Y_FORCE_DEMAND_N       N      load-weighed, jerk-limited force demand of this bogie
Y_ADHESION_CAP_N       N      μ_design·m_car·g/2 (what this bogie's wheels may carry)
Y_ELECTRIC_OK          0/1    this bogie may be blended (service, blended, command valid)
Y_DECEL_CMD_M_S2       m/s²   jerk-limited deceleration command a_cmd
Y_CAR_MASS_KG          kg     load-weighed car mass
Y_MODE                 enum   effective mode after fallback
Y_FAULTS               bits   FAULT_* bitmask (as float)
Y_REF_SPEED_M_S        m/s    slope-limited WSP reference speed
Y_AIR_FORCE_N          N      air force the target pressure was computed from
Y_PREFILL              0/1    target raised to the pre-fill pressure
Y_VALVE_STATE          enum   VS_* state of the valve controller
=====================  =====  =========================================================
"""

from __future__ import annotations

from enum import IntEnum

# --- modes, valve-test valves, WSP states, valve-controller states, faults ---------------
# Each family is declared once as an IntEnum (names on the Python side: ``Mode(n).name``);
# the kernels read the plain module-level ints below, derived from it (numba takes module
# ints as compile-time constants).


class Mode(IntEnum):
    """Train command / effective mode (``U_MODE``, ``Y_MODE``)."""

    RELEASE = 0
    SERVICE = 1
    EMERGENCY = 2
    VALVE_TEST = 3


class PwmValve(IntEnum):
    """Valve driven by the PWM valve test (``U_PWM_VALVE``)."""

    NONE = 0
    INLET = 1
    EXHAUST = 2


class WspState(IntEnum):
    """Wheel-slide protection state (``Y_WSP_STATE``)."""

    IDLE = 0
    HOLD = 1
    DUMP = 2
    REAPPLY = 3
    TIMEOUT = 4


class ValveState(IntEnum):
    """Valve-controller state (``Y_VALVE_STATE``)."""

    LAP = 0
    PULSE_FILL = 1  # inlet pulse, then lap (settle) until the period ends
    PULSE_VENT = 2
    RELEASE_VENT = 3  # full release: exhaust open to near atmosphere (+ tail)
    SETTLE = 4  # reported in y while a pulse period is in its lap part


MODE_RELEASE = int(Mode.RELEASE)
MODE_SERVICE = int(Mode.SERVICE)
MODE_EMERGENCY = int(Mode.EMERGENCY)
MODE_VALVE_TEST = int(Mode.VALVE_TEST)

PWM_VALVE_NONE = int(PwmValve.NONE)
PWM_VALVE_INLET = int(PwmValve.INLET)
PWM_VALVE_EXHAUST = int(PwmValve.EXHAUST)

WSP_IDLE = int(WspState.IDLE)
WSP_HOLD = int(WspState.HOLD)
WSP_DUMP = int(WspState.DUMP)
WSP_REAPPLY = int(WspState.REAPPLY)
WSP_TIMEOUT = int(WspState.TIMEOUT)

VS_LAP = int(ValveState.LAP)
VS_PULSE_FILL = int(ValveState.PULSE_FILL)
VS_PULSE_VENT = int(ValveState.PULSE_VENT)
VS_RELEASE_VENT = int(ValveState.RELEASE_VENT)
VS_SETTLE = int(ValveState.SETTLE)

#: (enum, prefix of its module-level int constants) for every family above
INT_ENUMS: tuple[tuple[type[IntEnum], str], ...] = (
    (Mode, "MODE_"),
    (PwmValve, "PWM_VALVE_"),
    (WspState, "WSP_"),
    (ValveState, "VS_"),
)

FAULT_STALE_COMMAND = 1
FAULT_BAD_COMMAND = 2
FAULT_FALLBACK_EMERGENCY = 4
FAULT_LOAD_SIGNAL = 8
FAULT_WSP_TIMEOUT = 16
FAULT_SENSOR = 32
FAULT_TARGET_CLAMPED = 64
FAULT_BLEND_STALE = 128
FAULT_SPEED_SIGNAL = 256

# --- inputs u -----------------------------------------------------------------------------
U_MODE = 0
U_DEMAND_M_S2 = 1
U_BLENDED = 2
U_INPUTS_VALID = 3
U_AIR_SPRING_PA = 4
U_REF_SPEED_M_S = 5
U_AXLE_SPEED0_M_S = 6
U_AXLE_SPEED1_M_S = 7
U_V1_PRESSURE_PA = 8
U_AIR_FORCE_N = 9
U_BLEND_VALID = 10
U_PWM_PERIOD_S = 11
U_PWM_ON_S = 12
U_PWM_VALVE = 13
N_U = 14

# --- outputs y ----------------------------------------------------------------------------
Y_INLET = 0
Y_EXHAUST = 1
Y_TARGET_PA = 2
Y_WSP_ACTIVE = 3
Y_WSP_STATE = 4
Y_FORCE_DEMAND_N = 5
Y_ADHESION_CAP_N = 6
Y_ELECTRIC_OK = 7
Y_DECEL_CMD_M_S2 = 8
Y_CAR_MASS_KG = 9
Y_MODE = 10
Y_FAULTS = 11
Y_REF_SPEED_M_S = 12
Y_AIR_FORCE_N = 13
Y_PREFILL = 14
Y_VALVE_STATE = 15
N_Y = 16

# --- state s (private to the kernels; listed for inspection) -------------------------------
S_BOGIE = 0  # bogie index 0..n-1
S_CAR = 1  # car index
S_INIT = 2  # 0 until the first bcu_demand call initialised filters
S_LAST_MODE = 3  # last valid command
S_LAST_DEMAND = 4
S_LAST_BLENDED = 5
S_STALE_T = 6  # s since the last valid command
S_LATCHED = 7  # fallback emergency latched
S_MODE_EFF = 8
S_A_CMD = 9  # jerk-limited deceleration command, m/s²
S_AIR_SPRING_F = 10  # filtered air-spring pressure, Pa
S_MASS = 11  # load-weighed car mass, kg
S_FORCE_DEMAND = 12
S_ELECTRIC_OK = 13
S_FAULTS = 14  # faults found by bcu_demand this cycle
S_VREF = 15
S_AXLE_PREV0 = 16
S_AXLE_PREV1 = 17
S_DECEL0 = 18  # filtered wheel deceleration, m/s² (+ = slowing)
S_DECEL1 = 19
S_WSP_STATE = 20
S_WSP_T = 21  # continuous hold/dump time, s
S_WSP_PULSE_K = 22  # re-apply pulse cycle counter
S_VALVE_STATE = 23
S_VALVE_K = 24  # cycles since the current pulse started
S_VALVE_ON_K = 25  # pulse length of the current period, cycles (fractional)
S_VALVE_DIR = 26  # +1 filling, -1 venting, 0 lapped (hysteresis memory)
S_TARGET_REF = 27  # target the current pulse was sized for, Pa
S_VT_K = 28  # valve-test cycle counter
S_WSP_CRITERIA = 29  # bit 1 Δv, 2 slip, 4 wheel decel (diagnostic)
S_VALVE_PERIOD_K = 30  # pulse + lap length of the current period, cycles
S_VALVE_P_START = 31  # V1 when the pulse was decided, Pa
S_VALVE_ADAPT = 32  # 1 if the coming rate measurement is usable
S_RATE_FILL = 33  # BC rate estimate with the inlet open, Pa/s
S_RATE_VENT = 34  # BC rate estimate with the exhaust open, Pa/s
S_V1_PREV = 35  # V1 of the previous cycle (settle detection), Pa
S_CMD_POS = 36  # write index of the command dead-time ring
S_CMD_RING0 = 37  # ring of (mode, demand, blended) per cycle, CMD_RING_CAP entries
CMD_RING_CAP = 100  # cycles: the longest command dead time (1 s at a 10 ms cycle)
N_S = S_CMD_RING0 + 3 * CMD_RING_CAP

# --- blending state bs (one per train, kept by the blending master; see blending.py) -------
# Channels 0..n_cars-1: the electric brake of car k (TCU model); channel n_cars: the shaped
# blended demand (its ring gives the reference the total follows, see blending.py).
# After the channels: the last air allocation of each bogie (blending.air_base).
BS_W_F = 0  # shaped wanted electric force, N (lags a rise, follows a fall)
BS_W_RATE = 1  # its filtered rate, N/s (must follow BS_W_F)
BS_D_F = 2  # shaped blended demand, N
BS_D_RATE = 3  # its filtered rate, N/s (must follow BS_D_F)
BS_POS = 4  # write index of the input rings (all channels)
BS_CH0 = 5  # first channel block; channel c at BS_CH0 + c·NBSC
BSC_MODEL = 0  # electric: modelled achieved force now, N
BSC_PRED = 1  # electric: corrected prediction air_response_time ahead; reference: the reference, N
BSC_CAP_PREV = 2  # reported availability of the previous cycle, N
BSC_CAP_RATE = 3  # its filtered rate, N/s
BSC_RING0 = 4  # ring of the inputs (requests) of the channel, EB_RING_CAP entries, N
EB_RING_CAP = 100  # cycles: the longest modelled TCU dead time + 2 cycles
NBSC = BSC_RING0 + EB_RING_CAP

U_NAMES = (
    "mode",
    "demand_m_s2",
    "blended",
    "inputs_valid",
    "air_spring_pa",
    "ref_speed_m_s",
    "axle_speed0_m_s",
    "axle_speed1_m_s",
    "v1_pressure_pa",
    "air_force_n",
    "blend_valid",
    "pwm_period_s",
    "pwm_on_s",
    "pwm_valve",
)
Y_NAMES = (
    "inlet",
    "exhaust",
    "target_pa",
    "wsp_active",
    "wsp_state",
    "force_demand_n",
    "adhesion_cap_n",
    "electric_ok",
    "decel_cmd_m_s2",
    "car_mass_kg",
    "mode",
    "faults",
    "ref_speed_m_s",
    "air_force_n",
    "prefill",
    "valve_state",
)
