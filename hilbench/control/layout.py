"""Layouts of the per-bogie BCU vectors: inputs ``u``, outputs ``y``, state ``s``, blending state ``bs``.

All vectors are float64; flags are 0.0/1.0; pressures absolute Pa; speeds m/s.  Each vector
is declared once below as a :class:`~hilbench.layout.Block`; the index constants (module-level
ints: compile-time constants inside numba kernels), the named views (``bcu_input_view(u)``,
``bcu_output_view(y)``, ``bcu_state_view(s)``; ``..._jit`` inside kernels) and the tables
below are generated from it by ``python -m hilbench.layout``.

Inputs ``u`` (written by the caller before each stage; a service step n of N maps to the
demand n/N·a_max: ``service_step_decel``):

.. >>> table BCU_U
=================  ==  ====  ======================================================================
constant           at  unit  meaning
=================  ==  ====  ======================================================================
U_MODE             0   enum  mode: train command: Mode (RELEASE/SERVICE/EMERGENCY/VALVE_TEST)
U_DEMAND_M_S2      1   m/s²  demand_m_s2: service demand as a continuous deceleration, 0..a_max
U_BLENDED          2   0/1   blended: 1 = electropneumatic compound (blending), 0 = pure air
U_INPUTS_VALID     3   0/1   inputs_valid: 0 = train command stale (fallback, FallbackParams)
U_AIR_SPRING_PA    4   Pa    air_spring_pa: air-spring (load) pressure of the bogie's car, absolute
U_REF_SPEED_M_S    5   m/s   ref_speed_m_s: train reference speed from the train side (≥ 0)
U_AXLE_SPEED0_M_S  6   m/s   axle_speed0_m_s: surface speed Ω·Rw of the bogie's front axle
U_AXLE_SPEED1_M_S  7   m/s   axle_speed1_m_s: surface speed of the rear axle
U_V1_PRESSURE_PA   8   Pa    v1_pressure_pa: sensor pressure in the output chamber V1, absolute
U_AIR_FORCE_N      9   N     air_force_n: air force allocated to this bogie by ``blend`` (≥ 0)
U_BLEND_VALID      10  0/1   blend_valid: 0 = no allocation from the blending master: pure air
U_PWM_PERIOD_S     11  s     pwm_period_s: valve test: PWM period
U_PWM_ON_S         12  s     pwm_on_s: valve test: on-time per period
U_PWM_VALVE        13  enum  pwm_valve: valve test: PwmValve (NONE/INLET/EXHAUST)
=================  ==  ====  ======================================================================
.. <<< table BCU_U

Outputs ``y`` (bcu_demand fills the demand part, bcu_control the valve part; ``exhaust`` = 2
while WSP dumps: EP exhaust and the dump valve at the cylinder):

.. >>> table BCU_Y
================  ==  =====  ======================================================================
constant          at  unit   meaning
================  ==  =====  ======================================================================
Y_INLET           0   0/1    inlet: inlet valve command (never with the exhaust)
Y_EXHAUST         1   0/1/2  exhaust: exhaust valve command; 2: WSP dump valve too
Y_TARGET_PA       2   Pa     target_pa: target BC pressure (absolute; atmosphere = release)
Y_WSP_ACTIVE      3   0/1    wsp_active: WSP holding, dumping or re-applying
Y_WSP_STATE       4   enum   wsp_state: WspState (IDLE/HOLD/DUMP/REAPPLY/TIMEOUT)
Y_FORCE_DEMAND_N  5   N      force_demand_n: load-weighed, jerk-limited force demand of the bogie
Y_ADHESION_CAP_N  6   N      adhesion_cap_n: μ_design·m_car·g/2 (what the bogie's wheels may carry)
Y_ELECTRIC_OK     7   0/1    electric_ok: the bogie may be blended (service, blended, valid)
Y_DECEL_CMD_M_S2  8   m/s²   decel_cmd_m_s2: jerk-limited deceleration command a_cmd
Y_CAR_MASS_KG     9   kg     car_mass_kg: load-weighed car mass
Y_MODE            10  enum   mode: effective Mode after fallback
Y_FAULTS          11  bits   faults: FAULT_* bitmask (as float)
Y_REF_SPEED_M_S   12  m/s    ref_speed_m_s: slope-limited WSP reference speed
Y_AIR_FORCE_N     13  N      air_force_n: air force the target pressure was computed from
Y_PREFILL         14  0/1    prefill: target raised to the pre-fill pressure
Y_VALVE_STATE     15  enum   valve_state: ValveState of the valve controller
================  ==  =====  ======================================================================
.. <<< table BCU_Y

State ``s`` (private to the kernels; listed for inspection):

.. >>> table BCU_S
=========================  ======  ======  ==================================================================
constant                   at      unit    meaning
=========================  ======  ======  ==================================================================
S_BOGIE                    0               bogie: bogie index 0..n-1
S_CAR                      1               car: car index
S_INIT                     2       0/1     initialised: 0 until the first bcu_demand call initialised filters
S_LAST_MODE                3       enum    last_mode: last valid command
S_LAST_DEMAND              4       m/s²    last_demand_m_s2: its demand
S_LAST_BLENDED             5       0/1     last_blended: its blended flag
S_STALE_T                  6       s       stale_s: time since the last valid command
S_LATCHED                  7       0/1     latched: fallback emergency latched
S_MODE_EFF                 8       enum    mode_eff: effective mode
S_A_CMD                    9       m/s²    decel_cmd_m_s2: jerk-limited deceleration command
S_AIR_SPRING_F             10      Pa      air_spring_filtered_pa: filtered air-spring pressure
S_MASS                     11      kg      car_mass_kg: load-weighed car mass
S_FORCE_DEMAND             12      N       force_demand_n: force demand of the bogie
S_ELECTRIC_OK              13      0/1     electric_ok: the bogie may be blended
S_FAULTS                   14      bits    faults: faults found by bcu_demand this cycle
S_VREF                     15      m/s     ref_speed_m_s: slope-limited WSP reference speed
S_AXLE_PREV0 S_AXLE_PREV1  16+2    m/s     axle_speed_m_s: axle speeds used this cycle (front, rear)
S_DECEL0 S_DECEL1          18+2    m/s²    wheel_decel_m_s2: filtered wheel deceleration (+ = slowing)
S_WSP_STATE                20      enum    wsp_state: WspState
S_WSP_T                    21      s       wsp_s: continuous hold/dump time
S_WSP_PULSE_K              22      cycles  wsp_pulse_k: re-apply pulse cycle counter
S_VALVE_STATE              23      enum    valve_state: ValveState
S_VALVE_K                  24      cycles  valve_k: cycles since the current pulse started
S_VALVE_ON_K               25      cycles  valve_on_k: pulse length of the current period (fractional)
S_VALVE_DIR                26      ±1/0    valve_dir: +1 filling, -1 venting, 0 lapped (hysteresis memory)
S_TARGET_REF               27      Pa      target_ref_pa: target the current pulse was sized for
S_VT_K                     28      cycles  valve_test_k: valve-test cycle counter
S_WSP_CRITERIA             29      bits    wsp_criteria: 1 Δv, 2 slip, 4 wheel decel (diagnostic)
S_VALVE_PERIOD_K           30      cycles  valve_period_k: pulse + lap length of the current period
S_VALVE_P_START            31      Pa      valve_p_start_pa: V1 when the pulse was decided
S_VALVE_ADAPT              32      0/1     valve_adapt: the coming rate measurement is usable
S_RATE_FILL                33      Pa/s    rate_fill_pa_s: BC rate estimate with the inlet open
S_RATE_VENT                34      Pa/s    rate_vent_pa_s: BC rate estimate with the exhaust open
S_V1_PREV                  35      Pa      v1_prev_pa: V1 of the previous cycle (settle detection)
S_CMD_POS                  36              cmd_pos: write index of the command dead-time ring
S_CMD_RING0                37+300          cmd_ring: (mode, demand, blended) per cycle, CMD_RING_CAP entries
=========================  ======  ======  ==================================================================
.. <<< table BCU_S

Blending state ``bs`` (one per train, kept by the blending master; see blending.py):
channels 0..n_cars-1 are the electric brake of car k (TCU model), channel n_cars the shaped
blended demand (its ring gives the reference the total follows); after the channels the last
air allocation of each bogie (``blending.air_base``).

.. >>> table BLEND_S
=========  ===  ====  ===========================================================================
constant   at   unit  meaning
=========  ===  ====  ===========================================================================
BS_W_F     0    N     wanted_shaped_n: shaped wanted electric force (lags a rise, follows a fall)
BS_W_RATE  1    N/s   wanted_rate_n_s: its filtered rate (must follow BS_W_F)
BS_D_F     2    N     demand_shaped_n: shaped blended demand
BS_D_RATE  3    N/s   demand_rate_n_s: its filtered rate (must follow BS_D_F)
BS_POS     4          ring_pos: write index of the input rings (all channels)
BS_CH0     5..        channels: channel blocks (BLEND_CHANNEL), then the air allocations
=========  ===  ====  ===========================================================================
.. <<< table BLEND_S

One channel block (channel c at ``BS_CH0 + c·NBSC``):

.. >>> table BLEND_CHANNEL
============  =====  ====  ====================================================================
constant      at     unit  meaning
============  =====  ====  ====================================================================
BSC_MODEL     0      N     model_n: electric: modelled achieved force now
BSC_PRED      1      N     pred_n: electric: prediction air_response_time ahead; reference: it
BSC_CAP_PREV  2      N     cap_prev_n: reported availability of the previous cycle
BSC_CAP_RATE  3      N/s   cap_rate_n_s: its filtered rate
BSC_RING0     4+100  N     ring_n: ring of the channel's inputs (requests), EB_RING_CAP entries
============  =====  ====  ====================================================================
.. <<< table BLEND_CHANNEL
"""

from __future__ import annotations

from enum import IntEnum
from typing import NamedTuple

from hilbench.jit import njit
from hilbench.layout import Block, Field, FloatArray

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

# --- the vectors ----------------------------------------------------------------------------
CMD_RING_CAP = 100  # cycles: the longest command dead time (1 s at a 10 ms cycle)
EB_RING_CAP = 100  # cycles: the longest modelled TCU dead time + 2 cycles

BCU_U = Block(
    "BCU_U",
    (
        Field("mode", "U_MODE", unit="enum", doc="train command: Mode (RELEASE/SERVICE/EMERGENCY/VALVE_TEST)"),
        Field("demand_m_s2", "U_DEMAND_M_S2", unit="m/s²", doc="service demand as a continuous deceleration, 0..a_max"),
        Field("blended", "U_BLENDED", unit="0/1", doc="1 = electropneumatic compound (blending), 0 = pure air"),
        Field("inputs_valid", "U_INPUTS_VALID", unit="0/1", doc="0 = train command stale (fallback, FallbackParams)"),
        Field(
            "air_spring_pa", "U_AIR_SPRING_PA", unit="Pa", doc="air-spring (load) pressure of the bogie's car, absolute"
        ),
        Field("ref_speed_m_s", "U_REF_SPEED_M_S", unit="m/s", doc="train reference speed from the train side (≥ 0)"),
        Field("axle_speed0_m_s", "U_AXLE_SPEED0_M_S", unit="m/s", doc="surface speed Ω·Rw of the bogie's front axle"),
        Field("axle_speed1_m_s", "U_AXLE_SPEED1_M_S", unit="m/s", doc="surface speed of the rear axle"),
        Field(
            "v1_pressure_pa", "U_V1_PRESSURE_PA", unit="Pa", doc="sensor pressure in the output chamber V1, absolute"
        ),
        Field("air_force_n", "U_AIR_FORCE_N", unit="N", doc="air force allocated to this bogie by ``blend`` (≥ 0)"),
        Field("blend_valid", "U_BLEND_VALID", unit="0/1", doc="0 = no allocation from the blending master: pure air"),
        Field("pwm_period_s", "U_PWM_PERIOD_S", unit="s", doc="valve test: PWM period"),
        Field("pwm_on_s", "U_PWM_ON_S", unit="s", doc="valve test: on-time per period"),
        Field("pwm_valve", "U_PWM_VALVE", unit="enum", doc="valve test: PwmValve (NONE/INLET/EXHAUST)"),
    ),
    size_const="N_U",
    view="BcuInputView",
    jit=True,
)

BCU_Y = Block(
    "BCU_Y",
    (
        Field("inlet", "Y_INLET", unit="0/1", doc="inlet valve command (never with the exhaust)"),
        Field("exhaust", "Y_EXHAUST", unit="0/1/2", doc="exhaust valve command; 2: WSP dump valve too"),
        Field("target_pa", "Y_TARGET_PA", unit="Pa", doc="target BC pressure (absolute; atmosphere = release)"),
        Field("wsp_active", "Y_WSP_ACTIVE", unit="0/1", doc="WSP holding, dumping or re-applying"),
        Field("wsp_state", "Y_WSP_STATE", unit="enum", doc="WspState (IDLE/HOLD/DUMP/REAPPLY/TIMEOUT)"),
        Field(
            "force_demand_n", "Y_FORCE_DEMAND_N", unit="N", doc="load-weighed, jerk-limited force demand of the bogie"
        ),
        Field(
            "adhesion_cap_n", "Y_ADHESION_CAP_N", unit="N", doc="μ_design·m_car·g/2 (what the bogie's wheels may carry)"
        ),
        Field("electric_ok", "Y_ELECTRIC_OK", unit="0/1", doc="the bogie may be blended (service, blended, valid)"),
        Field("decel_cmd_m_s2", "Y_DECEL_CMD_M_S2", unit="m/s²", doc="jerk-limited deceleration command a_cmd"),
        Field("car_mass_kg", "Y_CAR_MASS_KG", unit="kg", doc="load-weighed car mass"),
        Field("mode", "Y_MODE", unit="enum", doc="effective Mode after fallback"),
        Field("faults", "Y_FAULTS", unit="bits", doc="FAULT_* bitmask (as float)"),
        Field("ref_speed_m_s", "Y_REF_SPEED_M_S", unit="m/s", doc="slope-limited WSP reference speed"),
        Field("air_force_n", "Y_AIR_FORCE_N", unit="N", doc="air force the target pressure was computed from"),
        Field("prefill", "Y_PREFILL", unit="0/1", doc="target raised to the pre-fill pressure"),
        Field("valve_state", "Y_VALVE_STATE", unit="enum", doc="ValveState of the valve controller"),
    ),
    size_const="N_Y",
    view="BcuOutputView",
    jit=True,
)

BCU_S = Block(
    "BCU_S",
    (
        Field("bogie", "S_BOGIE", doc="bogie index 0..n-1"),
        Field("car", "S_CAR", doc="car index"),
        Field("initialised", "S_INIT", unit="0/1", doc="0 until the first bcu_demand call initialised filters"),
        Field("last_mode", "S_LAST_MODE", unit="enum", doc="last valid command"),
        Field("last_demand_m_s2", "S_LAST_DEMAND", unit="m/s²", doc="its demand"),
        Field("last_blended", "S_LAST_BLENDED", unit="0/1", doc="its blended flag"),
        Field("stale_s", "S_STALE_T", unit="s", doc="time since the last valid command"),
        Field("latched", "S_LATCHED", unit="0/1", doc="fallback emergency latched"),
        Field("mode_eff", "S_MODE_EFF", unit="enum", doc="effective mode"),
        Field("decel_cmd_m_s2", "S_A_CMD", unit="m/s²", doc="jerk-limited deceleration command"),
        Field("air_spring_filtered_pa", "S_AIR_SPRING_F", unit="Pa", doc="filtered air-spring pressure"),
        Field("car_mass_kg", "S_MASS", unit="kg", doc="load-weighed car mass"),
        Field("force_demand_n", "S_FORCE_DEMAND", unit="N", doc="force demand of the bogie"),
        Field("electric_ok", "S_ELECTRIC_OK", unit="0/1", doc="the bogie may be blended"),
        Field("faults", "S_FAULTS", unit="bits", doc="faults found by bcu_demand this cycle"),
        Field("ref_speed_m_s", "S_VREF", unit="m/s", doc="slope-limited WSP reference speed"),
        Field(
            "axle_speed_m_s",
            "S_AXLE_PREV0",
            2,
            "m/s",
            "axle speeds used this cycle (front, rear)",
            elements=("S_AXLE_PREV1",),
        ),
        Field(
            "wheel_decel_m_s2",
            "S_DECEL0",
            2,
            "m/s²",
            "filtered wheel deceleration (+ = slowing)",
            elements=("S_DECEL1",),
        ),
        Field("wsp_state", "S_WSP_STATE", unit="enum", doc="WspState"),
        Field("wsp_s", "S_WSP_T", unit="s", doc="continuous hold/dump time"),
        Field("wsp_pulse_k", "S_WSP_PULSE_K", unit="cycles", doc="re-apply pulse cycle counter"),
        Field("valve_state", "S_VALVE_STATE", unit="enum", doc="ValveState"),
        Field("valve_k", "S_VALVE_K", unit="cycles", doc="cycles since the current pulse started"),
        Field("valve_on_k", "S_VALVE_ON_K", unit="cycles", doc="pulse length of the current period (fractional)"),
        Field("valve_dir", "S_VALVE_DIR", unit="±1/0", doc="+1 filling, -1 venting, 0 lapped (hysteresis memory)"),
        Field("target_ref_pa", "S_TARGET_REF", unit="Pa", doc="target the current pulse was sized for"),
        Field("valve_test_k", "S_VT_K", unit="cycles", doc="valve-test cycle counter"),
        Field("wsp_criteria", "S_WSP_CRITERIA", unit="bits", doc="1 Δv, 2 slip, 4 wheel decel (diagnostic)"),
        Field("valve_period_k", "S_VALVE_PERIOD_K", unit="cycles", doc="pulse + lap length of the current period"),
        Field("valve_p_start_pa", "S_VALVE_P_START", unit="Pa", doc="V1 when the pulse was decided"),
        Field("valve_adapt", "S_VALVE_ADAPT", unit="0/1", doc="the coming rate measurement is usable"),
        Field("rate_fill_pa_s", "S_RATE_FILL", unit="Pa/s", doc="BC rate estimate with the inlet open"),
        Field("rate_vent_pa_s", "S_RATE_VENT", unit="Pa/s", doc="BC rate estimate with the exhaust open"),
        Field("v1_prev_pa", "S_V1_PREV", unit="Pa", doc="V1 of the previous cycle (settle detection)"),
        Field("cmd_pos", "S_CMD_POS", doc="write index of the command dead-time ring"),
        Field(
            "cmd_ring", "S_CMD_RING0", 3 * CMD_RING_CAP, doc="(mode, demand, blended) per cycle, CMD_RING_CAP entries"
        ),
    ),
    size_const="N_S",
    view="BcuStateView",
)

BLEND_S = Block(
    "BLEND_S",
    (
        Field("wanted_shaped_n", "BS_W_F", unit="N", doc="shaped wanted electric force (lags a rise, follows a fall)"),
        Field("wanted_rate_n_s", "BS_W_RATE", unit="N/s", doc="its filtered rate (must follow BS_W_F)"),
        Field("demand_shaped_n", "BS_D_F", unit="N", doc="shaped blended demand"),
        Field("demand_rate_n_s", "BS_D_RATE", unit="N/s", doc="its filtered rate (must follow BS_D_F)"),
        Field("ring_pos", "BS_POS", doc="write index of the input rings (all channels)"),
        Field("channels", "BS_CH0", 0, doc="channel blocks (BLEND_CHANNEL), then the air allocations"),
    ),
    view="BlendStateView",
)

BLEND_CHANNEL = Block(
    "BLEND_CHANNEL",
    (
        Field("model_n", "BSC_MODEL", unit="N", doc="electric: modelled achieved force now"),
        Field("pred_n", "BSC_PRED", unit="N", doc="electric: prediction air_response_time ahead; reference: it"),
        Field("cap_prev_n", "BSC_CAP_PREV", unit="N", doc="reported availability of the previous cycle"),
        Field("cap_rate_n_s", "BSC_CAP_RATE", unit="N/s", doc="its filtered rate"),
        Field("ring_n", "BSC_RING0", EB_RING_CAP, "N", "ring of the channel's inputs (requests), EB_RING_CAP entries"),
    ),
    size_const="NBSC",
)

# >>> constants BCU_U
U_MODE = 0  # mode enum
U_DEMAND_M_S2 = 1  # demand_m_s2 m/s²
U_BLENDED = 2  # blended 0/1
U_INPUTS_VALID = 3  # inputs_valid 0/1
U_AIR_SPRING_PA = 4  # air_spring_pa Pa
U_REF_SPEED_M_S = 5  # ref_speed_m_s m/s
U_AXLE_SPEED0_M_S = 6  # axle_speed0_m_s m/s
U_AXLE_SPEED1_M_S = 7  # axle_speed1_m_s m/s
U_V1_PRESSURE_PA = 8  # v1_pressure_pa Pa
U_AIR_FORCE_N = 9  # air_force_n N
U_BLEND_VALID = 10  # blend_valid 0/1
U_PWM_PERIOD_S = 11  # pwm_period_s s
U_PWM_ON_S = 12  # pwm_on_s s
U_PWM_VALVE = 13  # pwm_valve enum
N_U = 14
# <<< constants BCU_U

# >>> constants BCU_Y
Y_INLET = 0  # inlet 0/1
Y_EXHAUST = 1  # exhaust 0/1/2
Y_TARGET_PA = 2  # target_pa Pa
Y_WSP_ACTIVE = 3  # wsp_active 0/1
Y_WSP_STATE = 4  # wsp_state enum
Y_FORCE_DEMAND_N = 5  # force_demand_n N
Y_ADHESION_CAP_N = 6  # adhesion_cap_n N
Y_ELECTRIC_OK = 7  # electric_ok 0/1
Y_DECEL_CMD_M_S2 = 8  # decel_cmd_m_s2 m/s²
Y_CAR_MASS_KG = 9  # car_mass_kg kg
Y_MODE = 10  # mode enum
Y_FAULTS = 11  # faults bits
Y_REF_SPEED_M_S = 12  # ref_speed_m_s m/s
Y_AIR_FORCE_N = 13  # air_force_n N
Y_PREFILL = 14  # prefill 0/1
Y_VALVE_STATE = 15  # valve_state enum
N_Y = 16
# <<< constants BCU_Y

# >>> constants BCU_S
S_BOGIE = 0  # bogie
S_CAR = 1  # car
S_INIT = 2  # initialised 0/1
S_LAST_MODE = 3  # last_mode enum
S_LAST_DEMAND = 4  # last_demand_m_s2 m/s²
S_LAST_BLENDED = 5  # last_blended 0/1
S_STALE_T = 6  # stale_s s
S_LATCHED = 7  # latched 0/1
S_MODE_EFF = 8  # mode_eff enum
S_A_CMD = 9  # decel_cmd_m_s2 m/s²
S_AIR_SPRING_F = 10  # air_spring_filtered_pa Pa
S_MASS = 11  # car_mass_kg kg
S_FORCE_DEMAND = 12  # force_demand_n N
S_ELECTRIC_OK = 13  # electric_ok 0/1
S_FAULTS = 14  # faults bits
S_VREF = 15  # ref_speed_m_s m/s
S_AXLE_PREV0 = 16  # axle_speed_m_s [2] m/s
S_AXLE_PREV1 = 17  # axle_speed_m_s[1]
S_DECEL0 = 18  # wheel_decel_m_s2 [2] m/s²
S_DECEL1 = 19  # wheel_decel_m_s2[1]
S_WSP_STATE = 20  # wsp_state enum
S_WSP_T = 21  # wsp_s s
S_WSP_PULSE_K = 22  # wsp_pulse_k cycles
S_VALVE_STATE = 23  # valve_state enum
S_VALVE_K = 24  # valve_k cycles
S_VALVE_ON_K = 25  # valve_on_k cycles
S_VALVE_DIR = 26  # valve_dir ±1/0
S_TARGET_REF = 27  # target_ref_pa Pa
S_VT_K = 28  # valve_test_k cycles
S_WSP_CRITERIA = 29  # wsp_criteria bits
S_VALVE_PERIOD_K = 30  # valve_period_k cycles
S_VALVE_P_START = 31  # valve_p_start_pa Pa
S_VALVE_ADAPT = 32  # valve_adapt 0/1
S_RATE_FILL = 33  # rate_fill_pa_s Pa/s
S_RATE_VENT = 34  # rate_vent_pa_s Pa/s
S_V1_PREV = 35  # v1_prev_pa Pa
S_CMD_POS = 36  # cmd_pos
S_CMD_RING0 = 37  # cmd_ring [300]
N_S = 337
# <<< constants BCU_S

# >>> constants BLEND_S
BS_W_F = 0  # wanted_shaped_n N
BS_W_RATE = 1  # wanted_rate_n_s N/s
BS_D_F = 2  # demand_shaped_n N
BS_D_RATE = 3  # demand_rate_n_s N/s
BS_POS = 4  # ring_pos
BS_CH0 = 5  # channels [tail]
# <<< constants BLEND_S

# >>> constants BLEND_CHANNEL
BSC_MODEL = 0  # model_n N
BSC_PRED = 1  # pred_n N
BSC_CAP_PREV = 2  # cap_prev_n N
BSC_CAP_RATE = 3  # cap_rate_n_s N/s
BSC_RING0 = 4  # ring_n [100] N
NBSC = 104
# <<< constants BLEND_CHANNEL

U_NAMES = BCU_U.names
Y_NAMES = BCU_Y.names


# >>> view BCU_U
class BcuInputView(NamedTuple):
    """Named views of ``BCU_U`` (:func:`bcu_input_view`)."""

    mode: FloatArray  # enum train command: Mode (RELEASE/SERVICE/EMERGENCY/VALVE_TEST)
    demand_m_s2: FloatArray  # m/s² service demand as a continuous deceleration, 0..a_max
    blended: FloatArray  # 0/1 1 = electropneumatic compound (blending), 0 = pure air
    inputs_valid: FloatArray  # 0/1 0 = train command stale (fallback, FallbackParams)
    air_spring_pa: FloatArray  # Pa air-spring (load) pressure of the bogie's car, absolute
    ref_speed_m_s: FloatArray  # m/s train reference speed from the train side (≥ 0)
    axle_speed0_m_s: FloatArray  # m/s surface speed Ω·Rw of the bogie's front axle
    axle_speed1_m_s: FloatArray  # m/s surface speed of the rear axle
    v1_pressure_pa: FloatArray  # Pa sensor pressure in the output chamber V1, absolute
    air_force_n: FloatArray  # N air force allocated to this bogie by ``blend`` (≥ 0)
    blend_valid: FloatArray  # 0/1 0 = no allocation from the blending master: pure air
    pwm_period_s: FloatArray  # s valve test: PWM period
    pwm_on_s: FloatArray  # s valve test: on-time per period
    pwm_valve: FloatArray  # enum valve test: PwmValve (NONE/INLET/EXHAUST)


def bcu_input_view(a: FloatArray) -> BcuInputView:
    """Views of the BCU_U fields of ``a[..., i]``: a vector or rows of them."""
    return BcuInputView(
        a[..., U_MODE],
        a[..., U_DEMAND_M_S2],
        a[..., U_BLENDED],
        a[..., U_INPUTS_VALID],
        a[..., U_AIR_SPRING_PA],
        a[..., U_REF_SPEED_M_S],
        a[..., U_AXLE_SPEED0_M_S],
        a[..., U_AXLE_SPEED1_M_S],
        a[..., U_V1_PRESSURE_PA],
        a[..., U_AIR_FORCE_N],
        a[..., U_BLEND_VALID],
        a[..., U_PWM_PERIOD_S],
        a[..., U_PWM_ON_S],
        a[..., U_PWM_VALVE],
    )


bcu_input_view_jit = njit(cache=True, inline="always")(bcu_input_view)
# <<< view BCU_U


# >>> view BCU_Y
class BcuOutputView(NamedTuple):
    """Named views of ``BCU_Y`` (:func:`bcu_output_view`)."""

    inlet: FloatArray  # 0/1 inlet valve command (never with the exhaust)
    exhaust: FloatArray  # 0/1/2 exhaust valve command; 2: WSP dump valve too
    target_pa: FloatArray  # Pa target BC pressure (absolute; atmosphere = release)
    wsp_active: FloatArray  # 0/1 WSP holding, dumping or re-applying
    wsp_state: FloatArray  # enum WspState (IDLE/HOLD/DUMP/REAPPLY/TIMEOUT)
    force_demand_n: FloatArray  # N load-weighed, jerk-limited force demand of the bogie
    adhesion_cap_n: FloatArray  # N μ_design·m_car·g/2 (what the bogie's wheels may carry)
    electric_ok: FloatArray  # 0/1 the bogie may be blended (service, blended, valid)
    decel_cmd_m_s2: FloatArray  # m/s² jerk-limited deceleration command a_cmd
    car_mass_kg: FloatArray  # kg load-weighed car mass
    mode: FloatArray  # enum effective Mode after fallback
    faults: FloatArray  # bits FAULT_* bitmask (as float)
    ref_speed_m_s: FloatArray  # m/s slope-limited WSP reference speed
    air_force_n: FloatArray  # N air force the target pressure was computed from
    prefill: FloatArray  # 0/1 target raised to the pre-fill pressure
    valve_state: FloatArray  # enum ValveState of the valve controller


def bcu_output_view(a: FloatArray) -> BcuOutputView:
    """Views of the BCU_Y fields of ``a[..., i]``: a vector or rows of them."""
    return BcuOutputView(
        a[..., Y_INLET],
        a[..., Y_EXHAUST],
        a[..., Y_TARGET_PA],
        a[..., Y_WSP_ACTIVE],
        a[..., Y_WSP_STATE],
        a[..., Y_FORCE_DEMAND_N],
        a[..., Y_ADHESION_CAP_N],
        a[..., Y_ELECTRIC_OK],
        a[..., Y_DECEL_CMD_M_S2],
        a[..., Y_CAR_MASS_KG],
        a[..., Y_MODE],
        a[..., Y_FAULTS],
        a[..., Y_REF_SPEED_M_S],
        a[..., Y_AIR_FORCE_N],
        a[..., Y_PREFILL],
        a[..., Y_VALVE_STATE],
    )


bcu_output_view_jit = njit(cache=True, inline="always")(bcu_output_view)
# <<< view BCU_Y


# >>> view BCU_S
class BcuStateView(NamedTuple):
    """Named views of ``BCU_S`` (:func:`bcu_state_view`)."""

    bogie: FloatArray  # bogie index 0..n-1
    car: FloatArray  # car index
    initialised: FloatArray  # 0/1 0 until the first bcu_demand call initialised filters
    last_mode: FloatArray  # enum last valid command
    last_demand_m_s2: FloatArray  # m/s² its demand
    last_blended: FloatArray  # 0/1 its blended flag
    stale_s: FloatArray  # s time since the last valid command
    latched: FloatArray  # 0/1 fallback emergency latched
    mode_eff: FloatArray  # enum effective mode
    decel_cmd_m_s2: FloatArray  # m/s² jerk-limited deceleration command
    air_spring_filtered_pa: FloatArray  # Pa filtered air-spring pressure
    car_mass_kg: FloatArray  # kg load-weighed car mass
    force_demand_n: FloatArray  # N force demand of the bogie
    electric_ok: FloatArray  # 0/1 the bogie may be blended
    faults: FloatArray  # bits faults found by bcu_demand this cycle
    ref_speed_m_s: FloatArray  # m/s slope-limited WSP reference speed
    axle_speed_m_s: FloatArray  # m/s axle speeds used this cycle (front, rear)
    wheel_decel_m_s2: FloatArray  # m/s² filtered wheel deceleration (+ = slowing)
    wsp_state: FloatArray  # enum WspState
    wsp_s: FloatArray  # s continuous hold/dump time
    wsp_pulse_k: FloatArray  # cycles re-apply pulse cycle counter
    valve_state: FloatArray  # enum ValveState
    valve_k: FloatArray  # cycles cycles since the current pulse started
    valve_on_k: FloatArray  # cycles pulse length of the current period (fractional)
    valve_dir: FloatArray  # ±1/0 +1 filling, -1 venting, 0 lapped (hysteresis memory)
    target_ref_pa: FloatArray  # Pa target the current pulse was sized for
    valve_test_k: FloatArray  # cycles valve-test cycle counter
    wsp_criteria: FloatArray  # bits 1 Δv, 2 slip, 4 wheel decel (diagnostic)
    valve_period_k: FloatArray  # cycles pulse + lap length of the current period
    valve_p_start_pa: FloatArray  # Pa V1 when the pulse was decided
    valve_adapt: FloatArray  # 0/1 the coming rate measurement is usable
    rate_fill_pa_s: FloatArray  # Pa/s BC rate estimate with the inlet open
    rate_vent_pa_s: FloatArray  # Pa/s BC rate estimate with the exhaust open
    v1_prev_pa: FloatArray  # Pa V1 of the previous cycle (settle detection)
    cmd_pos: FloatArray  # write index of the command dead-time ring
    cmd_ring: FloatArray  # (mode, demand, blended) per cycle, CMD_RING_CAP entries


def bcu_state_view(a: FloatArray) -> BcuStateView:
    """Views of the BCU_S fields of ``a[..., i]``: a vector or rows of them."""
    return BcuStateView(
        a[..., S_BOGIE],
        a[..., S_CAR],
        a[..., S_INIT],
        a[..., S_LAST_MODE],
        a[..., S_LAST_DEMAND],
        a[..., S_LAST_BLENDED],
        a[..., S_STALE_T],
        a[..., S_LATCHED],
        a[..., S_MODE_EFF],
        a[..., S_A_CMD],
        a[..., S_AIR_SPRING_F],
        a[..., S_MASS],
        a[..., S_FORCE_DEMAND],
        a[..., S_ELECTRIC_OK],
        a[..., S_FAULTS],
        a[..., S_VREF],
        a[..., S_AXLE_PREV0 : S_AXLE_PREV0 + 2],
        a[..., S_DECEL0 : S_DECEL0 + 2],
        a[..., S_WSP_STATE],
        a[..., S_WSP_T],
        a[..., S_WSP_PULSE_K],
        a[..., S_VALVE_STATE],
        a[..., S_VALVE_K],
        a[..., S_VALVE_ON_K],
        a[..., S_VALVE_DIR],
        a[..., S_TARGET_REF],
        a[..., S_VT_K],
        a[..., S_WSP_CRITERIA],
        a[..., S_VALVE_PERIOD_K],
        a[..., S_VALVE_P_START],
        a[..., S_VALVE_ADAPT],
        a[..., S_RATE_FILL],
        a[..., S_RATE_VENT],
        a[..., S_V1_PREV],
        a[..., S_CMD_POS],
        a[..., S_CMD_RING0 : S_CMD_RING0 + 300],
    )


# <<< view BCU_S


# >>> view BLEND_S
class BlendStateView(NamedTuple):
    """Named views of ``BLEND_S`` (:func:`blend_state_view`)."""

    wanted_shaped_n: FloatArray  # N shaped wanted electric force (lags a rise, follows a fall)
    wanted_rate_n_s: FloatArray  # N/s its filtered rate (must follow BS_W_F)
    demand_shaped_n: FloatArray  # N shaped blended demand
    demand_rate_n_s: FloatArray  # N/s its filtered rate (must follow BS_D_F)
    ring_pos: FloatArray  # write index of the input rings (all channels)
    channels: FloatArray  # channel blocks (BLEND_CHANNEL), then the air allocations


def blend_state_view(a: FloatArray) -> BlendStateView:
    """Views of the BLEND_S fields of ``a[..., i]``: a vector or rows of them."""
    return BlendStateView(
        a[..., BS_W_F],
        a[..., BS_W_RATE],
        a[..., BS_D_F],
        a[..., BS_D_RATE],
        a[..., BS_POS],
        a[..., BS_CH0:],
    )


# <<< view BLEND_S
