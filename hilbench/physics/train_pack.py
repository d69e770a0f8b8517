"""Packing :class:`TrainParams` into the flat ``p`` vector, and the initial state ``x``.

Per-element values (axle box, air spring, damper) are summed to per-wheelset / per-bogie
totals here; static preloads come from the load case and the gradient.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from hilbench.physics.train_layout import (
    C_AERO_SHARE,
    C_AS_AREA,
    C_BC_AREA,
    C_BC_FRS,
    C_BC_GAIN,
    C_BC_UNITS,
    C_CPX,
    C_CPZ,
    C_CSX,
    C_CSZ,
    C_E_ALPHA_NOM,
    C_E_DEAD,
    C_E_F0,
    C_E_LAG,
    C_E_ND_NOM,
    C_E_P,
    C_E_RAIL_PER_REP,
    C_E_VF0,
    C_E_VF1,
    C_FPZ0,
    C_FSZ0,
    C_HB,
    C_HBC1,
    C_HBC2,
    C_HC,
    C_HCP,
    C_INV_JB,
    C_INV_JC,
    C_INV_JW,
    C_INV_MB,
    C_INV_MC,
    C_INV_MW,
    C_INV_ROLL,
    C_INV_RW,
    C_JB,
    C_JC,
    C_JW,
    C_KPX,
    C_KPZ,
    C_KSX,
    C_KSZ,
    C_LB,
    C_LC,
    C_MB,
    C_MC,
    C_MCAR,
    C_MEFF,
    C_MOTORED,
    C_MU0,
    C_MU_N,
    C_MU_V0,
    C_MW,
    C_N_STATIC,
    C_RBR,
    C_REBR,
    C_RES_SHARE,
    C_RW,
    D_XB,
    D_XC,
    DOF_PER_CAR,
    N_CARS,
    P_ADH_FIXED,
    P_ADH_SCALE,
    P_C_CP,
    P_CAR0,
    P_CAR_STRIDE,
    P_DAVIS_A,
    P_DAVIS_B,
    P_DAVIS_C,
    P_G_COS,
    P_G_SIN,
    P_K_CP,
    P_LEN,
    P_M_EFF_TOTAL,
    P_M_TOTAL,
    P_N_X,
    P_P_ATM,
    P_POLACH_A,
    P_POLACH_B,
    P_RING_CAP,
    P_STEP_NOM,
    X_QD0,
    X_RING0,
    X_WOM0,
    X_WV0,
)
from hilbench.physics.train_params import LOAD_CASES, CarTypeParams, Track, TrainParams
from hilbench.units import G_M_S2, P_ATM_PA, kmh_to_m_s

__all__ = [
    "pack_train",
    "train_initial_state",
    "effective_wheelset_inertia",
    "car_mass_kg",
    "static_air_spring_pressure_pa",
]

FloatArray = npt.NDArray[np.float64]


def effective_wheelset_inertia(car: CarTypeParams) -> float:
    """J_eff = J_w + i_g²·J_rotor on motored axles (one motor per axle), else J_w (kg·m²)."""
    j = car.bogie.wheelset_spin_inertia_kg_m2
    if car.motored and car.drive is not None:
        j += car.drive.gear_ratio**2 * car.drive.rotor_inertia_kg_m2
    return j


def car_mass_kg(car: CarTypeParams, load_case: str) -> float:
    """Car mass: body (with payload) + 2 frames + 4 wheelsets (kg) — ``Y_CAR_MASS0 + k``."""
    bg = car.bogie
    return car.body.for_load_case(load_case).mass_kg + 2.0 * bg.frame_mass_kg + 4.0 * bg.wheelset_mass_kg


def static_air_spring_pressure_pa(car: CarTypeParams, load_case: str) -> float:
    """Air-spring pressure at rest on level track (Pa abs) — ``Y_AIR_SPRING_P0 + k`` in equilibrium,
    the load-weighing calibration point of that load case."""
    sec = car.secondary
    area = 2.0 * sec.air_springs_per_bogie * sec.air_spring_effective_area_m2
    return P_ATM_PA + car.body.for_load_case(load_case).mass_kg * G_M_S2 / area


def _pack_car(p: FloatArray, c: int, car: CarTypeParams, load_case: str, g_cos: float) -> None:
    body = car.body.for_load_case(load_case)
    bg = car.bogie
    rw = bg.wheel_radius_m
    jw = effective_wheelset_inertia(car)
    sec = car.secondary
    pri = car.primary
    br = car.brake
    m_car = car_mass_kg(car, load_case)
    values = {
        C_MOTORED: 1.0 if car.motored else 0.0,
        C_MC: body.mass_kg,
        C_JC: body.pitch_inertia_kg_m2,
        C_HC: body.cg_height_m,
        C_MB: bg.frame_mass_kg,
        C_JB: bg.frame_pitch_inertia_kg_m2,
        C_HB: bg.frame_cg_height_m,
        C_MW: bg.wheelset_mass_kg,
        C_JW: jw,
        C_RW: rw,
        C_LC: car.geometry.bogie_half_distance_m,
        C_LB: bg.half_wheelbase_m,
        C_HBC1: car.geometry.traction_link_height_front_m,
        C_HBC2: car.geometry.traction_link_height_rear_m,
        C_HCP: car.geometry.coupler_height_m,
        C_KPX: pri.boxes_per_wheelset * pri.long_stiffness_n_m,
        C_CPX: pri.boxes_per_wheelset * pri.long_damping_n_s_m,
        C_KPZ: pri.boxes_per_wheelset * pri.vert_stiffness_n_m,
        C_CPZ: pri.boxes_per_wheelset * pri.vert_damping_n_s_m,
        C_KSX: sec.traction_rod_stiffness_n_m + sec.air_springs_per_bogie * sec.air_spring_shear_stiffness_n_m,
        C_CSX: sec.traction_rod_damping_n_s_m,
        C_KSZ: sec.air_springs_per_bogie * sec.air_spring_vert_stiffness_n_m,
        C_CSZ: sec.vert_dampers_per_bogie * sec.vert_damping_n_s_m,
        C_FSZ0: 0.5 * body.mass_kg * g_cos,
        C_FPZ0: 0.5 * (0.5 * body.mass_kg + bg.frame_mass_kg) * g_cos,
        C_N_STATIC: (0.25 * body.mass_kg + 0.5 * bg.frame_mass_kg + bg.wheelset_mass_kg) * g_cos,
        C_AS_AREA: 2.0 * sec.air_springs_per_bogie * sec.air_spring_effective_area_m2,
        C_BC_AREA: br.bc_piston_area_m2,
        C_BC_FRS: br.return_spring_force_n,
        C_BC_GAIN: br.lever_ratio * br.lever_efficiency,
        C_BC_UNITS: float(br.units_per_wheelset),
        C_RBR: br.friction_radius_m if br.friction_radius_m is not None else rw,
        C_MCAR: m_car,
        C_MEFF: m_car + 4.0 * jw / rw**2,
        C_MU_N: float(len(br.friction_speed_kmh)),
    }
    for idx, val in values.items():
        p[c + idx] = val
    for i, (v_kmh, mu) in enumerate(zip(br.friction_speed_kmh, br.friction_coefficient)):
        p[c + C_MU_V0 + i] = kmh_to_m_s(v_kmh)
        p[c + C_MU0 + i] = mu * br.friction_level
    eb = car.electric_brake
    if car.motored and eb is not None:
        p[c + C_E_DEAD] = eb.dead_time_s
        p[c + C_E_LAG] = eb.lag_s
        p[c + C_E_F0] = eb.max_force_n
        p[c + C_E_P] = eb.max_power_w
        p[c + C_E_VF1] = kmh_to_m_s(eb.fade_start_speed_kmh)
        p[c + C_E_VF0] = kmh_to_m_s(eb.fade_end_speed_kmh)
        p[c + C_REBR] = eb.torque_radius_m if eb.torque_radius_m is not None else rw
        p[c + C_E_RAIL_PER_REP] = eb.achieved_per_reported
    else:
        p[c + C_E_LAG] = 1.0


def pack_train(params: TrainParams, load_case: str, track: Track, *, step_s: float = 0.001) -> FloatArray:
    """Flat parameter vector ``p`` for ``train_step`` (layout: :mod:`train_layout`).

    ``step_s`` is the nominal step the electric-brake dead-time buffer is sized for (steps
    shorter than that cap the dead time at the buffer length).

    :raises ValueError: unknown load case or a non-positive step.
    """
    if load_case not in LOAD_CASES:
        raise ValueError(f"load_case: expected one of {', '.join(LOAD_CASES)}, got {load_case!r}")
    if not step_s > 0.0:
        raise ValueError(f"step_s: expected a value > 0 s, got {step_s!r}")
    alpha = math.atan(track.gradient_permille / 1000.0)
    g_cos = G_M_S2 * math.cos(alpha)
    p = np.zeros(P_LEN, dtype=np.float64)
    p[P_G_COS] = g_cos
    p[P_G_SIN] = G_M_S2 * math.sin(alpha)
    p[P_K_CP] = params.coupler.stiffness_n_m
    p[P_C_CP] = params.coupler.damping_n_s_m
    p[P_DAVIS_A] = params.resistance.davis_a_n
    p[P_DAVIS_B] = params.resistance.davis_b_n_s_m
    p[P_DAVIS_C] = params.resistance.davis_c_n_s2_m2
    adh = params.adhesion
    if isinstance(track.adhesion, str):
        p[P_ADH_SCALE] = adh.dry_scale if track.adhesion == "dry" else adh.wet_scale
    else:
        p[P_ADH_FIXED] = float(track.adhesion)
        p[P_ADH_SCALE] = 1.0
    p[P_POLACH_A] = adh.polach_a
    p[P_POLACH_B] = adh.polach_b_s_m
    p[P_P_ATM] = P_ATM_PA
    p[P_STEP_NOM] = step_s
    dead = 0.0
    for k in range(N_CARS):
        car = params.car(k)
        _pack_car(p, P_CAR0 + k * P_CAR_STRIDE, car, load_case, g_cos)
        if car.motored and car.electric_brake is not None:
            dead = max(dead, car.electric_brake.dead_time_s)
    cap = int(round(dead / step_s)) + 1
    p[P_RING_CAP] = float(cap)
    p[P_N_X] = float(X_RING0 + N_CARS * cap)
    cars = [P_CAR0 + k * P_CAR_STRIDE for k in range(N_CARS)]
    n_total = sum(4.0 * p[c + C_N_STATIC] for c in cars)
    for c in cars:
        p[c + C_RES_SHARE] = p[c + C_N_STATIC] / n_total
        p[c + C_AERO_SHARE] = 1.0 / N_CARS
    p[P_M_TOTAL] = sum(p[c + C_MCAR] for c in cars)
    p[P_M_EFF_TOTAL] = sum(p[c + C_MEFF] for c in cars)
    for c in cars:
        _pack_derived(p, c, step_s, cap)
    return p


def _pack_derived(p: FloatArray, c: int, step_s: float, cap: int) -> None:
    """The car block's derived slots: reciprocals and the electric actuator's discretisation at
    the nominal step (what ``train_step`` would otherwise divide or exponentiate every step)."""
    p[c + C_E_ALPHA_NOM] = 1.0 - math.exp(-step_s / p[c + C_E_LAG])
    p[c + C_E_ND_NOM] = float(min(int(p[c + C_E_DEAD] / step_s + 0.5), cap - 1))
    for inv, val in (
        (C_INV_MC, C_MC),
        (C_INV_JC, C_JC),
        (C_INV_MB, C_MB),
        (C_INV_JB, C_JB),
        (C_INV_MW, C_MW),
        (C_INV_JW, C_JW),
        (C_INV_RW, C_RW),
    ):
        p[c + inv] = 1.0 / p[c + val]
    p[c + C_INV_ROLL] = 1.0 / (p[c + C_JW] + p[c + C_MW] * p[c + C_RW] * p[c + C_RW])


def train_initial_state(p: FloatArray, speed_m_s: float) -> FloatArray:
    """Static equilibrium at ``speed_m_s`` (≥ 0): every body moving at v, every wheel rolling."""
    if not speed_m_s >= 0.0:
        raise ValueError(f"speed_m_s: expected a value >= 0 m/s, got {speed_m_s!r}")
    x = np.zeros(int(p[P_N_X]), dtype=np.float64)
    for k in range(N_CARS):
        c = P_CAR0 + k * P_CAR_STRIDE
        base = X_QD0 + DOF_PER_CAR * k
        x[base + D_XC] = speed_m_s
        x[base + D_XB] = speed_m_s
        x[base + D_XB + 3] = speed_m_s
        for a in range(4 * k, 4 * k + 4):
            x[X_WV0 + a] = speed_m_s
            x[X_WOM0 + a] = speed_m_s / p[c + C_RW]
    return x
