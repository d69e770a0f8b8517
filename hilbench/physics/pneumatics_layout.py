"""Memory layout of the EP brake kernels: index constants into the state ``x`` and the
parameter vector ``p`` (module-level ints are compile-time constants in numba), and the
gas constants.  See :mod:`hilbench.physics.pneumatics` for the model.

``x`` = [ACC_* accumulators, X_TIME_S][unit 0 .. n-1: UX_N each][reservoir 0 .. g-1: RX_N each];
unit i starts at ``X_UNIT0 + i*UX_N``, reservoir k at ``ep_reservoir_base(n_units) + k*RX_N``.
"""

from __future__ import annotations

import numpy as np

from hilbench.jit import njit
from hilbench.physics.pneumatic_params import GAMMA_AIR, R_AIR_J_KG_K

GAMMA = GAMMA_AIR
R_GAS = R_AIR_J_KG_K
CV = R_GAS / (GAMMA - 1.0)
CP = GAMMA * CV

# --- state: accumulators (whole model, since ep_initial_state) -----------------------
ACC_M_SUPPLY = 0  # kg entered from the main-reservoir pipe / fixed supply
ACC_M_ATM = 1  # kg net exhausted to atmosphere
ACC_H_SUPPLY = 2  # J enthalpy entered with ACC_M_SUPPLY
ACC_H_ATM = 3  # J enthalpy left with ACC_M_ATM
ACC_Q_WALL = 4  # J heat from the walls into the gas
ACC_W_PISTON = 5  # J work done by the gas on the pistons (∫p dV)
X_TIME_S = 6  # s simulated time
X_UNIT0 = 8

# --- state: per unit (offsets from X_UNIT0 + i*UX_N) ---------------------------------
U_M1 = 0  # kg, output chamber V1
U_E1 = 1  # J internal energy of V1
U_P1 = 2  # Pa abs (sensor pressure)
U_T1 = 3  # K
U_M2 = 4  # kg, brake cylinder(s) V2
U_E2 = 5  # J
U_P2 = 6  # Pa abs (brake-cylinder pressure)
U_T2 = 7  # K
U_V2 = 8  # m³, total cylinder volume (varies in vehicle mode)
U_XP = 9  # m, piston stroke (vehicle mode; 0 on the bench)
U_IN_OPEN = 10  # inlet valve opening fraction 0..1
U_IN_TARGET = 11  # inlet valve latched command (after the dead time)
U_IN_PENDING = 12  # last inlet command seen
U_IN_TIMER = 13  # s since the pending inlet command differs from the target
U_EX_OPEN = 14
U_EX_TARGET = 15
U_EX_PENDING = 16
U_EX_TIMER = 17
U_MDOT_IN = 18  # kg/s, last sub-step: supply → V1
U_MDOT_TUBE = 19  # kg/s, V1 → V2
U_MDOT_EX = 20  # kg/s, V1 → atmosphere
U_DUMP_OPEN = 21  # WSP dump valve at the cylinder: opening fraction 0..1 (then TARGET, PENDING, TIMER)
U_DUMP_TARGET = 22
U_DUMP_PENDING = 23
U_DUMP_TIMER = 24
U_MDOT_DUMP = 25  # kg/s, V2 → atmosphere through the dump valve
UX_N = 28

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
P_SUPPLY_FIXED = 5  # 1.0: reservoir held at P_SUPPLY_P0
P_SUPPLY_P0 = 6
P_PIPE_P = 7
P_VR = 8  # m³, reservoir share of one modelled group
P_HA_R = 9  # W/K, reservoir h·A_w (same share)
P_V1 = 10
P_HA_1 = 11
P_HA_2 = 12  # W/K, all cylinders of a unit
P_VEHICLE = 13  # 1.0: piston cylinders
P_V2_DEAD = 14  # m³, rigid volume (bench) / dead volume (vehicle), all cylinders
P_KAPPA = 15  # m³/Pa, dV/dp on the stroke, all cylinders
P_P_THR = 16  # Pa abs, piston starts moving
P_P_CONTACT = 17  # Pa abs, slack taken up
P_V2_MAX = 18  # m³
P_AREA_TOTAL = 19  # m², piston area of all cylinders
P_BETA_LAM = 20
P_IN_DEAD = 21
P_IN_TAU = 22
P_EX_DEAD = 23
P_EX_TAU = 24
P_H_MAX = 25  # s, longest sub-step that resolves the fastest chamber (see _max_substep_s)
P_ORI_IN = 28  # 4 orifice constants each: k, b, 1/(1-b), laminar slope
P_ORI_TUBE = 32
P_ORI_EX = 36
P_ORI_CHOKE = 40  # k already scaled by the reservoir share
P_ORI_DUMP = 44  # WSP dump valve orifice at the cylinder (k = 0: none)
P_DUMP_DEAD = 48
P_DUMP_TAU = 49
P_N = 52


@njit(cache=True)
def ep_reservoir_base(n_units: int) -> int:
    """Index of reservoir 0 in ``x``."""
    return X_UNIT0 + n_units * UX_N


@njit(cache=True)
def ep_state_size(p: np.ndarray, n_units: int) -> int:
    return X_UNIT0 + n_units * UX_N + int(p[P_N_RES]) * RX_N


__all__ = [n for n in tuple(globals()) if n.isupper() and n not in ("GAMMA_AIR", "R_AIR_J_KG_K")]
__all__ += ["ep_reservoir_base", "ep_state_size"]
