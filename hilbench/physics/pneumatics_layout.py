"""Memory layout of the EP brake kernels: the state ``x`` and the parameter vector ``p``, and
the gas constants.  See :mod:`hilbench.physics.pneumatics` for the model.

``x`` = [EP_X: accumulators, time][unit 0 .. n-1: EP_UNIT, UX_N each][reservoir 0 .. g-1:
EP_RESERVOIR, RX_N each]; unit i starts at ``X_UNIT0 + i*UX_N``, reservoir k at
``ep_reservoir_base(n_units) + k*RX_N``.  Each block is declared once below as a
:class:`~hilbench.layout.Block`; the index constants (module-level ints: compile-time constants
in numba), the named views (``ep_unit_view(x, X_UNIT0, n_units).p2_pa``: the brake-cylinder
pressure of every unit, a strided view) and the tables below are generated from it by
``python -m hilbench.layout``.

.. >>> table EP_X
============  ===  ====  =====================================================================
constant      at   unit  meaning
============  ===  ====  =====================================================================
ACC_M_SUPPLY  0    kg    m_supply_kg: entered from the main-reservoir pipe / fixed supply
ACC_M_ATM     1    kg    m_atm_kg: net exhausted to atmosphere
ACC_H_SUPPLY  2    J     h_supply_j: enthalpy entered with ACC_M_SUPPLY
ACC_H_ATM     3    J     h_atm_j: enthalpy left with ACC_M_ATM
ACC_Q_WALL    4    J     q_wall_j: heat from the walls into the gas
ACC_W_PISTON  5    J     w_piston_j: work done by the gas on the pistons (∫p dV)
X_TIME_S      6    s     time_s: simulated time
X_UNIT0       8..        units: the unit records (EP_UNIT), then the reservoirs (EP_RESERVOIR)
============  ===  ====  =====================================================================
.. <<< table EP_X

One unit (offsets from ``X_UNIT0 + i*UX_N``):

.. >>> table EP_UNIT
==============  ==  ====  ======================================================================
constant        at  unit  meaning
==============  ==  ====  ======================================================================
U_M1            0   kg    m1_kg: gas mass in the output chamber V1
U_E1            1   J     e1_j: internal energy of V1
U_P1            2   Pa    p1_pa: V1 pressure, absolute (sensor pressure)
U_T1            3   K     t1_k: V1 temperature
U_M2            4   kg    m2_kg: gas mass in the brake cylinder(s) V2
U_E2            5   J     e2_j: internal energy of V2
U_P2            6   Pa    p2_pa: brake-cylinder pressure, absolute
U_T2            7   K     t2_k: V2 temperature
U_V2            8   m³    v2_m3: total cylinder volume (varies in vehicle mode)
U_XP            9   m     stroke_m: piston stroke (vehicle mode; 0 on the bench)
U_IN_OPEN       10        inlet_open: inlet valve opening fraction 0..1
U_IN_TARGET     11        inlet_target: inlet valve latched command (after the dead time)
U_IN_PENDING    12        inlet_pending: last inlet command seen
U_IN_TIMER      13  s     inlet_timer_s: since the pending inlet command differs from the target
U_EX_OPEN       14        exhaust_open: exhaust valve opening fraction 0..1
U_EX_TARGET     15        exhaust_target: exhaust valve latched command
U_EX_PENDING    16        exhaust_pending: last exhaust command seen
U_EX_TIMER      17  s     exhaust_timer_s: since the pending exhaust command differs
U_MDOT_IN       18  kg/s  mdot_in_kg_s: last sub-step: supply → V1
U_MDOT_TUBE     19  kg/s  mdot_tube_kg_s: last sub-step: V1 → V2
U_MDOT_EX       20  kg/s  mdot_ex_kg_s: last sub-step: V1 → atmosphere
U_DUMP_OPEN     21        dump_open: WSP dump valve at the cylinder: opening fraction 0..1
U_DUMP_TARGET   22        dump_target: dump valve latched command
U_DUMP_PENDING  23        dump_pending: last dump command seen
U_DUMP_TIMER    24  s     dump_timer_s: since the pending dump command differs
U_MDOT_DUMP     25  kg/s  mdot_dump_kg_s: V2 → atmosphere through the dump valve
==============  ==  ====  ======================================================================
.. <<< table EP_UNIT

One reservoir:

.. >>> table EP_RESERVOIR
========  ==  ====  ========================
constant  at  unit  meaning
========  ==  ====  ========================
R_M       0   kg    m_kg: gas mass
R_E       1   J     e_j: internal energy
R_P       2   Pa    p_pa: pressure, absolute
R_T       3   K     t_k: temperature
========  ==  ====  ========================
.. <<< table EP_RESERVOIR

Parameters ``p`` (``pack_ep``):

.. >>> table EP_P
===============  ====  =====  =======================================================================
constant         at    unit   meaning
===============  ====  =====  =======================================================================
P_N_UNITS        0            n_units: modelled units
P_UNITS_PER_RES  1            units_per_reservoir: units sharing one modelled reservoir
P_N_RES          2            n_reservoirs: modelled reservoir groups
P_SUBSTEPS       3            substeps: sub-steps per step
P_T_AMB          4     K      t_ambient_k: ambient temperature
P_SUPPLY_FIXED   5     0/1    supply_fixed: 1.0: reservoir held at P_SUPPLY_P0
P_SUPPLY_P0      6     Pa     supply_p0_pa: initial/fixed supply pressure, absolute
P_PIPE_P         7     Pa     pipe_p_pa: main-reservoir pipe pressure, absolute
P_VR             8     m³     reservoir_v_m3: reservoir share of one modelled group
P_HA_R           9     W/K    reservoir_ha_w_k: reservoir h·A_w (same share)
P_V1             10    m³     v1_m3: output chamber volume
P_HA_1           11    W/K    ha1_w_k: V1 h·A_w
P_HA_2           12    W/K    ha2_w_k: h·A_w of all cylinders of a unit
P_VEHICLE        13    0/1    vehicle: 1.0: piston cylinders
P_V2_DEAD        14    m³     v2_dead_m3: rigid volume (bench) / dead volume (vehicle), all cylinders
P_KAPPA          15    m³/Pa  kappa_m3_pa: dV/dp on the stroke, all cylinders
P_P_THR          16    Pa     p_threshold_pa: piston starts moving, absolute
P_P_CONTACT      17    Pa     p_contact_pa: slack taken up, absolute
P_V2_MAX         18    m³     v2_max_m3: largest cylinder volume
P_AREA_TOTAL     19    m²     piston_area_m2: piston area of all cylinders
P_BETA_LAM       20           beta_laminar: laminar transition pressure ratio
P_IN_DEAD        21    s      inlet_dead_s: inlet valve dead time
P_IN_TAU         22    s      inlet_tau_s: inlet valve opening time constant
P_EX_DEAD        23    s      exhaust_dead_s: exhaust valve dead time
P_EX_TAU         24    s      exhaust_tau_s: exhaust valve opening time constant
P_H_MAX          25    s      h_max_s: longest sub-step that resolves the fastest chamber
P_ORI_IN         28+4         orifice_in: orifice constants k, b, 1/(1-b), laminar slope
P_ORI_TUBE       32+4         orifice_tube: V1 → V2 orifice
P_ORI_EX         36+4         orifice_ex: exhaust orifice
P_ORI_CHOKE      40+4         orifice_choke: supply choke, k already scaled by the reservoir share
P_ORI_DUMP       44+4         orifice_dump: WSP dump valve orifice at the cylinder (k = 0: none)
P_DUMP_DEAD      48    s      dump_dead_s: dump valve dead time
P_DUMP_TAU       49    s      dump_tau_s: dump valve opening time constant
===============  ====  =====  =======================================================================
.. <<< table EP_P
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hilbench.jit import njit
from hilbench.layout import Block, Field, FloatArray
from hilbench.physics.pneumatic_params import GAMMA_AIR, R_AIR_J_KG_K

GAMMA = GAMMA_AIR
R_GAS = R_AIR_J_KG_K
CV = R_GAS / (GAMMA - 1.0)
CP = GAMMA * CV

EP_X = Block(
    "EP_X",
    (
        Field("m_supply_kg", "ACC_M_SUPPLY", unit="kg", doc="entered from the main-reservoir pipe / fixed supply"),
        Field("m_atm_kg", "ACC_M_ATM", unit="kg", doc="net exhausted to atmosphere"),
        Field("h_supply_j", "ACC_H_SUPPLY", unit="J", doc="enthalpy entered with ACC_M_SUPPLY"),
        Field("h_atm_j", "ACC_H_ATM", unit="J", doc="enthalpy left with ACC_M_ATM"),
        Field("q_wall_j", "ACC_Q_WALL", unit="J", doc="heat from the walls into the gas"),
        Field("w_piston_j", "ACC_W_PISTON", unit="J", doc="work done by the gas on the pistons (∫p dV)"),
        Field("time_s", "X_TIME_S", unit="s", doc="simulated time"),
        Field("units", "X_UNIT0", 0, doc="the unit records (EP_UNIT), then the reservoirs (EP_RESERVOIR)", at=8),
    ),
    view="EpStateView",
)

EP_UNIT = Block(
    "EP_UNIT",
    (
        Field("m1_kg", "U_M1", unit="kg", doc="gas mass in the output chamber V1"),
        Field("e1_j", "U_E1", unit="J", doc="internal energy of V1"),
        Field("p1_pa", "U_P1", unit="Pa", doc="V1 pressure, absolute (sensor pressure)"),
        Field("t1_k", "U_T1", unit="K", doc="V1 temperature"),
        Field("m2_kg", "U_M2", unit="kg", doc="gas mass in the brake cylinder(s) V2"),
        Field("e2_j", "U_E2", unit="J", doc="internal energy of V2"),
        Field("p2_pa", "U_P2", unit="Pa", doc="brake-cylinder pressure, absolute"),
        Field("t2_k", "U_T2", unit="K", doc="V2 temperature"),
        Field("v2_m3", "U_V2", unit="m³", doc="total cylinder volume (varies in vehicle mode)"),
        Field("stroke_m", "U_XP", unit="m", doc="piston stroke (vehicle mode; 0 on the bench)"),
        Field("inlet_open", "U_IN_OPEN", doc="inlet valve opening fraction 0..1"),
        Field("inlet_target", "U_IN_TARGET", doc="inlet valve latched command (after the dead time)"),
        Field("inlet_pending", "U_IN_PENDING", doc="last inlet command seen"),
        Field("inlet_timer_s", "U_IN_TIMER", unit="s", doc="since the pending inlet command differs from the target"),
        Field("exhaust_open", "U_EX_OPEN", doc="exhaust valve opening fraction 0..1"),
        Field("exhaust_target", "U_EX_TARGET", doc="exhaust valve latched command"),
        Field("exhaust_pending", "U_EX_PENDING", doc="last exhaust command seen"),
        Field("exhaust_timer_s", "U_EX_TIMER", unit="s", doc="since the pending exhaust command differs"),
        Field("mdot_in_kg_s", "U_MDOT_IN", unit="kg/s", doc="last sub-step: supply → V1"),
        Field("mdot_tube_kg_s", "U_MDOT_TUBE", unit="kg/s", doc="last sub-step: V1 → V2"),
        Field("mdot_ex_kg_s", "U_MDOT_EX", unit="kg/s", doc="last sub-step: V1 → atmosphere"),
        Field("dump_open", "U_DUMP_OPEN", doc="WSP dump valve at the cylinder: opening fraction 0..1"),
        Field("dump_target", "U_DUMP_TARGET", doc="dump valve latched command"),
        Field("dump_pending", "U_DUMP_PENDING", doc="last dump command seen"),
        Field("dump_timer_s", "U_DUMP_TIMER", unit="s", doc="since the pending dump command differs"),
        Field("mdot_dump_kg_s", "U_MDOT_DUMP", unit="kg/s", doc="V2 → atmosphere through the dump valve"),
    ),
    size=28,
    size_const="UX_N",
    view="EpUnitView",
    repeated=True,
)

EP_RESERVOIR = Block(
    "EP_RESERVOIR",
    (
        Field("m_kg", "R_M", unit="kg", doc="gas mass"),
        Field("e_j", "R_E", unit="J", doc="internal energy"),
        Field("p_pa", "R_P", unit="Pa", doc="pressure, absolute"),
        Field("t_k", "R_T", unit="K", doc="temperature"),
    ),
    size_const="RX_N",
    view="EpReservoirView",
    repeated=True,
)

EP_P = Block(
    "EP_P",
    (
        Field("n_units", "P_N_UNITS", doc="modelled units"),
        Field("units_per_reservoir", "P_UNITS_PER_RES", doc="units sharing one modelled reservoir"),
        Field("n_reservoirs", "P_N_RES", doc="modelled reservoir groups"),
        Field("substeps", "P_SUBSTEPS", doc="sub-steps per step"),
        Field("t_ambient_k", "P_T_AMB", unit="K", doc="ambient temperature"),
        Field("supply_fixed", "P_SUPPLY_FIXED", unit="0/1", doc="1.0: reservoir held at P_SUPPLY_P0"),
        Field("supply_p0_pa", "P_SUPPLY_P0", unit="Pa", doc="initial/fixed supply pressure, absolute"),
        Field("pipe_p_pa", "P_PIPE_P", unit="Pa", doc="main-reservoir pipe pressure, absolute"),
        Field("reservoir_v_m3", "P_VR", unit="m³", doc="reservoir share of one modelled group"),
        Field("reservoir_ha_w_k", "P_HA_R", unit="W/K", doc="reservoir h·A_w (same share)"),
        Field("v1_m3", "P_V1", unit="m³", doc="output chamber volume"),
        Field("ha1_w_k", "P_HA_1", unit="W/K", doc="V1 h·A_w"),
        Field("ha2_w_k", "P_HA_2", unit="W/K", doc="h·A_w of all cylinders of a unit"),
        Field("vehicle", "P_VEHICLE", unit="0/1", doc="1.0: piston cylinders"),
        Field("v2_dead_m3", "P_V2_DEAD", unit="m³", doc="rigid volume (bench) / dead volume (vehicle), all cylinders"),
        Field("kappa_m3_pa", "P_KAPPA", unit="m³/Pa", doc="dV/dp on the stroke, all cylinders"),
        Field("p_threshold_pa", "P_P_THR", unit="Pa", doc="piston starts moving, absolute"),
        Field("p_contact_pa", "P_P_CONTACT", unit="Pa", doc="slack taken up, absolute"),
        Field("v2_max_m3", "P_V2_MAX", unit="m³", doc="largest cylinder volume"),
        Field("piston_area_m2", "P_AREA_TOTAL", unit="m²", doc="piston area of all cylinders"),
        Field("beta_laminar", "P_BETA_LAM", doc="laminar transition pressure ratio"),
        Field("inlet_dead_s", "P_IN_DEAD", unit="s", doc="inlet valve dead time"),
        Field("inlet_tau_s", "P_IN_TAU", unit="s", doc="inlet valve opening time constant"),
        Field("exhaust_dead_s", "P_EX_DEAD", unit="s", doc="exhaust valve dead time"),
        Field("exhaust_tau_s", "P_EX_TAU", unit="s", doc="exhaust valve opening time constant"),
        Field("h_max_s", "P_H_MAX", unit="s", doc="longest sub-step that resolves the fastest chamber"),
        Field("orifice_in", "P_ORI_IN", 4, doc="orifice constants k, b, 1/(1-b), laminar slope", at=28),
        Field("orifice_tube", "P_ORI_TUBE", 4, doc="V1 → V2 orifice"),
        Field("orifice_ex", "P_ORI_EX", 4, doc="exhaust orifice"),
        Field("orifice_choke", "P_ORI_CHOKE", 4, doc="supply choke, k already scaled by the reservoir share"),
        Field("orifice_dump", "P_ORI_DUMP", 4, doc="WSP dump valve orifice at the cylinder (k = 0: none)"),
        Field("dump_dead_s", "P_DUMP_DEAD", unit="s", doc="dump valve dead time"),
        Field("dump_tau_s", "P_DUMP_TAU", unit="s", doc="dump valve opening time constant"),
    ),
    size=52,
    size_const="P_N",
    view="EpParamView",
)

# >>> constants EP_X
ACC_M_SUPPLY = 0  # m_supply_kg kg
ACC_M_ATM = 1  # m_atm_kg kg
ACC_H_SUPPLY = 2  # h_supply_j J
ACC_H_ATM = 3  # h_atm_j J
ACC_Q_WALL = 4  # q_wall_j J
ACC_W_PISTON = 5  # w_piston_j J
X_TIME_S = 6  # time_s s
X_UNIT0 = 8  # units [tail]
# <<< constants EP_X

# >>> constants EP_UNIT
U_M1 = 0  # m1_kg kg
U_E1 = 1  # e1_j J
U_P1 = 2  # p1_pa Pa
U_T1 = 3  # t1_k K
U_M2 = 4  # m2_kg kg
U_E2 = 5  # e2_j J
U_P2 = 6  # p2_pa Pa
U_T2 = 7  # t2_k K
U_V2 = 8  # v2_m3 m³
U_XP = 9  # stroke_m m
U_IN_OPEN = 10  # inlet_open
U_IN_TARGET = 11  # inlet_target
U_IN_PENDING = 12  # inlet_pending
U_IN_TIMER = 13  # inlet_timer_s s
U_EX_OPEN = 14  # exhaust_open
U_EX_TARGET = 15  # exhaust_target
U_EX_PENDING = 16  # exhaust_pending
U_EX_TIMER = 17  # exhaust_timer_s s
U_MDOT_IN = 18  # mdot_in_kg_s kg/s
U_MDOT_TUBE = 19  # mdot_tube_kg_s kg/s
U_MDOT_EX = 20  # mdot_ex_kg_s kg/s
U_DUMP_OPEN = 21  # dump_open
U_DUMP_TARGET = 22  # dump_target
U_DUMP_PENDING = 23  # dump_pending
U_DUMP_TIMER = 24  # dump_timer_s s
U_MDOT_DUMP = 25  # mdot_dump_kg_s kg/s
UX_N = 28
# <<< constants EP_UNIT

# >>> constants EP_RESERVOIR
R_M = 0  # m_kg kg
R_E = 1  # e_j J
R_P = 2  # p_pa Pa
R_T = 3  # t_k K
RX_N = 4
# <<< constants EP_RESERVOIR

# >>> constants EP_P
P_N_UNITS = 0  # n_units
P_UNITS_PER_RES = 1  # units_per_reservoir
P_N_RES = 2  # n_reservoirs
P_SUBSTEPS = 3  # substeps
P_T_AMB = 4  # t_ambient_k K
P_SUPPLY_FIXED = 5  # supply_fixed 0/1
P_SUPPLY_P0 = 6  # supply_p0_pa Pa
P_PIPE_P = 7  # pipe_p_pa Pa
P_VR = 8  # reservoir_v_m3 m³
P_HA_R = 9  # reservoir_ha_w_k W/K
P_V1 = 10  # v1_m3 m³
P_HA_1 = 11  # ha1_w_k W/K
P_HA_2 = 12  # ha2_w_k W/K
P_VEHICLE = 13  # vehicle 0/1
P_V2_DEAD = 14  # v2_dead_m3 m³
P_KAPPA = 15  # kappa_m3_pa m³/Pa
P_P_THR = 16  # p_threshold_pa Pa
P_P_CONTACT = 17  # p_contact_pa Pa
P_V2_MAX = 18  # v2_max_m3 m³
P_AREA_TOTAL = 19  # piston_area_m2 m²
P_BETA_LAM = 20  # beta_laminar
P_IN_DEAD = 21  # inlet_dead_s s
P_IN_TAU = 22  # inlet_tau_s s
P_EX_DEAD = 23  # exhaust_dead_s s
P_EX_TAU = 24  # exhaust_tau_s s
P_H_MAX = 25  # h_max_s s
P_ORI_IN = 28  # orifice_in [4]
P_ORI_TUBE = 32  # orifice_tube [4]
P_ORI_EX = 36  # orifice_ex [4]
P_ORI_CHOKE = 40  # orifice_choke [4]
P_ORI_DUMP = 44  # orifice_dump [4]
P_DUMP_DEAD = 48  # dump_dead_s s
P_DUMP_TAU = 49  # dump_tau_s s
P_N = 52
# <<< constants EP_P


# >>> view EP_X
class EpStateView(NamedTuple):
    """Named views of ``EP_X`` (:func:`ep_state_view`)."""

    m_supply_kg: FloatArray  # kg entered from the main-reservoir pipe / fixed supply
    m_atm_kg: FloatArray  # kg net exhausted to atmosphere
    h_supply_j: FloatArray  # J enthalpy entered with ACC_M_SUPPLY
    h_atm_j: FloatArray  # J enthalpy left with ACC_M_ATM
    q_wall_j: FloatArray  # J heat from the walls into the gas
    w_piston_j: FloatArray  # J work done by the gas on the pistons (∫p dV)
    time_s: FloatArray  # s simulated time
    units: FloatArray  # the unit records (EP_UNIT), then the reservoirs (EP_RESERVOIR)


def ep_state_view(a: FloatArray) -> EpStateView:
    """Views of the EP_X fields of ``a[..., i]``: a vector or rows of them."""
    return EpStateView(
        a[..., ACC_M_SUPPLY],
        a[..., ACC_M_ATM],
        a[..., ACC_H_SUPPLY],
        a[..., ACC_H_ATM],
        a[..., ACC_Q_WALL],
        a[..., ACC_W_PISTON],
        a[..., X_TIME_S],
        a[..., X_UNIT0:],
    )


# <<< view EP_X


# >>> view EP_UNIT
class EpUnitView(NamedTuple):
    """Named views of ``EP_UNIT`` (:func:`ep_unit_view`)."""

    m1_kg: FloatArray  # kg gas mass in the output chamber V1
    e1_j: FloatArray  # J internal energy of V1
    p1_pa: FloatArray  # Pa V1 pressure, absolute (sensor pressure)
    t1_k: FloatArray  # K V1 temperature
    m2_kg: FloatArray  # kg gas mass in the brake cylinder(s) V2
    e2_j: FloatArray  # J internal energy of V2
    p2_pa: FloatArray  # Pa brake-cylinder pressure, absolute
    t2_k: FloatArray  # K V2 temperature
    v2_m3: FloatArray  # m³ total cylinder volume (varies in vehicle mode)
    stroke_m: FloatArray  # m piston stroke (vehicle mode; 0 on the bench)
    inlet_open: FloatArray  # inlet valve opening fraction 0..1
    inlet_target: FloatArray  # inlet valve latched command (after the dead time)
    inlet_pending: FloatArray  # last inlet command seen
    inlet_timer_s: FloatArray  # s since the pending inlet command differs from the target
    exhaust_open: FloatArray  # exhaust valve opening fraction 0..1
    exhaust_target: FloatArray  # exhaust valve latched command
    exhaust_pending: FloatArray  # last exhaust command seen
    exhaust_timer_s: FloatArray  # s since the pending exhaust command differs
    mdot_in_kg_s: FloatArray  # kg/s last sub-step: supply → V1
    mdot_tube_kg_s: FloatArray  # kg/s last sub-step: V1 → V2
    mdot_ex_kg_s: FloatArray  # kg/s last sub-step: V1 → atmosphere
    dump_open: FloatArray  # WSP dump valve at the cylinder: opening fraction 0..1
    dump_target: FloatArray  # dump valve latched command
    dump_pending: FloatArray  # last dump command seen
    dump_timer_s: FloatArray  # s since the pending dump command differs
    mdot_dump_kg_s: FloatArray  # kg/s V2 → atmosphere through the dump valve


def ep_unit_view(a: FloatArray, base: int, n: int) -> EpUnitView:
    """Views of the EP_UNIT fields of n records at ``a[..., base + k·size]``."""
    return EpUnitView(
        a[..., base + U_M1 : base + n * UX_N : UX_N],
        a[..., base + U_E1 : base + n * UX_N : UX_N],
        a[..., base + U_P1 : base + n * UX_N : UX_N],
        a[..., base + U_T1 : base + n * UX_N : UX_N],
        a[..., base + U_M2 : base + n * UX_N : UX_N],
        a[..., base + U_E2 : base + n * UX_N : UX_N],
        a[..., base + U_P2 : base + n * UX_N : UX_N],
        a[..., base + U_T2 : base + n * UX_N : UX_N],
        a[..., base + U_V2 : base + n * UX_N : UX_N],
        a[..., base + U_XP : base + n * UX_N : UX_N],
        a[..., base + U_IN_OPEN : base + n * UX_N : UX_N],
        a[..., base + U_IN_TARGET : base + n * UX_N : UX_N],
        a[..., base + U_IN_PENDING : base + n * UX_N : UX_N],
        a[..., base + U_IN_TIMER : base + n * UX_N : UX_N],
        a[..., base + U_EX_OPEN : base + n * UX_N : UX_N],
        a[..., base + U_EX_TARGET : base + n * UX_N : UX_N],
        a[..., base + U_EX_PENDING : base + n * UX_N : UX_N],
        a[..., base + U_EX_TIMER : base + n * UX_N : UX_N],
        a[..., base + U_MDOT_IN : base + n * UX_N : UX_N],
        a[..., base + U_MDOT_TUBE : base + n * UX_N : UX_N],
        a[..., base + U_MDOT_EX : base + n * UX_N : UX_N],
        a[..., base + U_DUMP_OPEN : base + n * UX_N : UX_N],
        a[..., base + U_DUMP_TARGET : base + n * UX_N : UX_N],
        a[..., base + U_DUMP_PENDING : base + n * UX_N : UX_N],
        a[..., base + U_DUMP_TIMER : base + n * UX_N : UX_N],
        a[..., base + U_MDOT_DUMP : base + n * UX_N : UX_N],
    )


# <<< view EP_UNIT


# >>> view EP_RESERVOIR
class EpReservoirView(NamedTuple):
    """Named views of ``EP_RESERVOIR`` (:func:`ep_reservoir_view`)."""

    m_kg: FloatArray  # kg gas mass
    e_j: FloatArray  # J internal energy
    p_pa: FloatArray  # Pa pressure, absolute
    t_k: FloatArray  # K temperature


def ep_reservoir_view(a: FloatArray, base: int, n: int) -> EpReservoirView:
    """Views of the EP_RESERVOIR fields of n records at ``a[..., base + k·size]``."""
    return EpReservoirView(
        a[..., base + R_M : base + n * RX_N : RX_N],
        a[..., base + R_E : base + n * RX_N : RX_N],
        a[..., base + R_P : base + n * RX_N : RX_N],
        a[..., base + R_T : base + n * RX_N : RX_N],
    )


# <<< view EP_RESERVOIR


# >>> view EP_P
class EpParamView(NamedTuple):
    """Named views of ``EP_P`` (:func:`ep_param_view`)."""

    n_units: FloatArray  # modelled units
    units_per_reservoir: FloatArray  # units sharing one modelled reservoir
    n_reservoirs: FloatArray  # modelled reservoir groups
    substeps: FloatArray  # sub-steps per step
    t_ambient_k: FloatArray  # K ambient temperature
    supply_fixed: FloatArray  # 0/1 1.0: reservoir held at P_SUPPLY_P0
    supply_p0_pa: FloatArray  # Pa initial/fixed supply pressure, absolute
    pipe_p_pa: FloatArray  # Pa main-reservoir pipe pressure, absolute
    reservoir_v_m3: FloatArray  # m³ reservoir share of one modelled group
    reservoir_ha_w_k: FloatArray  # W/K reservoir h·A_w (same share)
    v1_m3: FloatArray  # m³ output chamber volume
    ha1_w_k: FloatArray  # W/K V1 h·A_w
    ha2_w_k: FloatArray  # W/K h·A_w of all cylinders of a unit
    vehicle: FloatArray  # 0/1 1.0: piston cylinders
    v2_dead_m3: FloatArray  # m³ rigid volume (bench) / dead volume (vehicle), all cylinders
    kappa_m3_pa: FloatArray  # m³/Pa dV/dp on the stroke, all cylinders
    p_threshold_pa: FloatArray  # Pa piston starts moving, absolute
    p_contact_pa: FloatArray  # Pa slack taken up, absolute
    v2_max_m3: FloatArray  # m³ largest cylinder volume
    piston_area_m2: FloatArray  # m² piston area of all cylinders
    beta_laminar: FloatArray  # laminar transition pressure ratio
    inlet_dead_s: FloatArray  # s inlet valve dead time
    inlet_tau_s: FloatArray  # s inlet valve opening time constant
    exhaust_dead_s: FloatArray  # s exhaust valve dead time
    exhaust_tau_s: FloatArray  # s exhaust valve opening time constant
    h_max_s: FloatArray  # s longest sub-step that resolves the fastest chamber
    orifice_in: FloatArray  # orifice constants k, b, 1/(1-b), laminar slope
    orifice_tube: FloatArray  # V1 → V2 orifice
    orifice_ex: FloatArray  # exhaust orifice
    orifice_choke: FloatArray  # supply choke, k already scaled by the reservoir share
    orifice_dump: FloatArray  # WSP dump valve orifice at the cylinder (k = 0: none)
    dump_dead_s: FloatArray  # s dump valve dead time
    dump_tau_s: FloatArray  # s dump valve opening time constant


def ep_param_view(a: FloatArray) -> EpParamView:
    """Views of the EP_P fields of ``a[..., i]``: a vector or rows of them."""
    return EpParamView(
        a[..., P_N_UNITS],
        a[..., P_UNITS_PER_RES],
        a[..., P_N_RES],
        a[..., P_SUBSTEPS],
        a[..., P_T_AMB],
        a[..., P_SUPPLY_FIXED],
        a[..., P_SUPPLY_P0],
        a[..., P_PIPE_P],
        a[..., P_VR],
        a[..., P_HA_R],
        a[..., P_V1],
        a[..., P_HA_1],
        a[..., P_HA_2],
        a[..., P_VEHICLE],
        a[..., P_V2_DEAD],
        a[..., P_KAPPA],
        a[..., P_P_THR],
        a[..., P_P_CONTACT],
        a[..., P_V2_MAX],
        a[..., P_AREA_TOTAL],
        a[..., P_BETA_LAM],
        a[..., P_IN_DEAD],
        a[..., P_IN_TAU],
        a[..., P_EX_DEAD],
        a[..., P_EX_TAU],
        a[..., P_H_MAX],
        a[..., P_ORI_IN : P_ORI_IN + 4],
        a[..., P_ORI_TUBE : P_ORI_TUBE + 4],
        a[..., P_ORI_EX : P_ORI_EX + 4],
        a[..., P_ORI_CHOKE : P_ORI_CHOKE + 4],
        a[..., P_ORI_DUMP : P_ORI_DUMP + 4],
        a[..., P_DUMP_DEAD],
        a[..., P_DUMP_TAU],
    )


# <<< view EP_P


@njit(cache=True)
def ep_reservoir_base(n_units: int) -> int:
    """Index of reservoir 0 in ``x``."""
    return X_UNIT0 + n_units * UX_N


@njit(cache=True)
def ep_state_size(p: np.ndarray, n_units: int) -> int:
    return X_UNIT0 + n_units * UX_N + int(p[P_N_RES]) * RX_N


__all__ = [n for n, v in tuple(globals().items()) if n.isupper() and isinstance(v, (int, float))]
__all__ = [n for n in __all__ if n not in ("GAMMA_AIR", "R_AIR_J_KG_K")]
__all__ += ["ep_reservoir_base", "ep_state_size"]
