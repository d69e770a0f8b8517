"""Packing :class:`TrainParams` into the flat ``p`` vector, and the initial state ``x``.

Per-element values (axle box, air spring, damper) are summed to per-wheelset / per-bogie
totals here; static preloads come from the load case and the gradient.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from hilbench.physics.train_layout import (
    N_CARS,
    P_CAR0,
    P_CAR_STRIDE,
    P_LEN,
    P_N_X,
    TRAIN_P,
    TRAIN_P_CAR,
    X_QD0,
    X_RING0,
    car_dof_view,
    train_car_param_view,
    train_state_view,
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
    speeds = [kmh_to_m_s(v_kmh) for v_kmh in br.friction_speed_kmh]
    mus = [mu * br.friction_level for mu in br.friction_coefficient]
    TRAIN_P_CAR.write(
        p,
        c,
        motored=1.0 if car.motored else 0.0,
        body_mass_kg=body.mass_kg,
        body_pitch_inertia_kg_m2=body.pitch_inertia_kg_m2,
        body_h_m=body.cg_height_m,
        frame_mass_kg=bg.frame_mass_kg,
        frame_pitch_inertia_kg_m2=bg.frame_pitch_inertia_kg_m2,
        frame_h_m=bg.frame_cg_height_m,
        wheelset_mass_kg=bg.wheelset_mass_kg,
        wheelset_inertia_kg_m2=jw,
        wheel_radius_m=rw,
        body_half_base_m=car.geometry.bogie_half_distance_m,
        bogie_half_base_m=bg.half_wheelbase_m,
        hbc_front_m=car.geometry.traction_link_height_front_m,
        hbc_rear_m=car.geometry.traction_link_height_rear_m,
        coupler_h_m=car.geometry.coupler_height_m,
        primary_kx_n_m=pri.boxes_per_wheelset * pri.long_stiffness_n_m,
        primary_cx_n_s_m=pri.boxes_per_wheelset * pri.long_damping_n_s_m,
        primary_kz_n_m=pri.boxes_per_wheelset * pri.vert_stiffness_n_m,
        primary_cz_n_s_m=pri.boxes_per_wheelset * pri.vert_damping_n_s_m,
        secondary_kx_n_m=sec.traction_rod_stiffness_n_m
        + sec.air_springs_per_bogie * sec.air_spring_shear_stiffness_n_m,
        secondary_cx_n_s_m=sec.traction_rod_damping_n_s_m,
        secondary_kz_n_m=sec.air_springs_per_bogie * sec.air_spring_vert_stiffness_n_m,
        secondary_cz_n_s_m=sec.vert_dampers_per_bogie * sec.vert_damping_n_s_m,
        secondary_load_n=0.5 * body.mass_kg * g_cos,
        primary_load_n=0.5 * (0.5 * body.mass_kg + bg.frame_mass_kg) * g_cos,
        axle_static_load_n=(0.25 * body.mass_kg + 0.5 * bg.frame_mass_kg + bg.wheelset_mass_kg) * g_cos,
        air_spring_area_m2=2.0 * sec.air_springs_per_bogie * sec.air_spring_effective_area_m2,
        bc_area_m2=br.bc_piston_area_m2,
        bc_spring_n=br.return_spring_force_n,
        bc_gain=br.lever_ratio * br.lever_efficiency,
        bc_units=float(br.units_per_wheelset),
        brake_radius_m=br.friction_radius_m if br.friction_radius_m is not None else rw,
        car_mass_kg=m_car,
        car_mass_eff_kg=m_car + 4.0 * jw / rw**2,
        mu_points=float(len(br.friction_speed_kmh)),
        mu_speed_m_s=speeds,
        mu=mus,
        mu_slope=[0.0] + [(b - a) / (vb - va) for a, b, va, vb in zip(mus, mus[1:], speeds, speeds[1:])],
    )
    eb = car.electric_brake
    if car.motored and eb is not None:
        TRAIN_P_CAR.write(
            p,
            c,
            ebrake_dead_s=eb.dead_time_s,
            ebrake_lag_s=eb.lag_s,
            ebrake_f0_n=eb.max_force_n,
            ebrake_power_w=eb.max_power_w,
            ebrake_fade_v1_m_s=kmh_to_m_s(eb.fade_start_speed_kmh),
            ebrake_fade_v0_m_s=kmh_to_m_s(eb.fade_end_speed_kmh),
            ebrake_radius_m=eb.torque_radius_m if eb.torque_radius_m is not None else rw,
            ebrake_rail_per_reported=eb.achieved_per_reported,
        )
    else:
        TRAIN_P_CAR.write(p, c, ebrake_lag_s=1.0)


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
    adh = params.adhesion
    if isinstance(track.adhesion, str):
        fixed, scale = 0.0, (adh.dry_scale if track.adhesion == "dry" else adh.wet_scale)
    else:
        fixed, scale = float(track.adhesion), 1.0
    TRAIN_P.write(
        p,
        0,
        g_cos_m_s2=g_cos,
        g_sin_m_s2=G_M_S2 * math.sin(alpha),
        coupler_k_n_m=params.coupler.stiffness_n_m,
        coupler_c_n_s_m=params.coupler.damping_n_s_m,
        davis_a_n=params.resistance.davis_a_n,
        davis_b_n_s_m=params.resistance.davis_b_n_s_m,
        davis_c_n_s2_m2=params.resistance.davis_c_n_s2_m2,
        adhesion_fixed=fixed,
        adhesion_scale=scale,
        polach_a=adh.polach_a,
        polach_b_s_m=adh.polach_b_s_m,
        p_atm_pa=P_ATM_PA,
        step_nom_s=step_s,
    )
    dead = 0.0
    for k in range(N_CARS):
        car = params.car(k)
        _pack_car(p, P_CAR0 + k * P_CAR_STRIDE, car, load_case, g_cos)
        if car.motored and car.electric_brake is not None:
            dead = max(dead, car.electric_brake.dead_time_s)
    cap = int(round(dead / step_s)) + 1
    cars = [P_CAR0 + k * P_CAR_STRIDE for k in range(N_CARS)]
    views = [train_car_param_view(p[c : c + P_CAR_STRIDE]) for c in cars]
    n_total = sum(4.0 * float(v.axle_static_load_n) for v in views)
    for c, v in zip(cars, views):
        TRAIN_P_CAR.write(p, c, resistance_share=float(v.axle_static_load_n) / n_total, aero_share=1.0 / N_CARS)
    TRAIN_P.write(
        p,
        0,
        ring_cap=float(cap),
        n_x=float(X_RING0 + N_CARS * cap),
        mass_total_kg=sum(float(v.car_mass_kg) for v in views),
        mass_eff_total_kg=sum(float(v.car_mass_eff_kg) for v in views),
    )
    for c in cars:
        _pack_derived(p, c, step_s, cap)
    return p


def _pack_derived(p: FloatArray, c: int, step_s: float, cap: int) -> None:
    """The car block's derived slots: reciprocals and the electric actuator's discretisation at
    the nominal step (what ``train_step`` would otherwise divide or exponentiate every step)."""
    v = train_car_param_view(p[c : c + P_CAR_STRIDE])
    jw, mw, rw = float(v.wheelset_inertia_kg_m2), float(v.wheelset_mass_kg), float(v.wheel_radius_m)
    TRAIN_P_CAR.write(
        p,
        c,
        ebrake_alpha_nom=1.0 - math.exp(-step_s / float(v.ebrake_lag_s)),
        ebrake_dead_steps=float(min(int(float(v.ebrake_dead_s) / step_s + 0.5), cap - 1)),
        inv_body_mass=1.0 / float(v.body_mass_kg),
        inv_body_pitch_inertia=1.0 / float(v.body_pitch_inertia_kg_m2),
        inv_frame_mass=1.0 / float(v.frame_mass_kg),
        inv_frame_pitch_inertia=1.0 / float(v.frame_pitch_inertia_kg_m2),
        inv_wheelset_mass=1.0 / mw,
        inv_wheelset_inertia=1.0 / jw,
        inv_wheel_radius=1.0 / rw,
        inv_roll=1.0 / (jw + mw * rw * rw),
    )


def train_initial_state(p: FloatArray, speed_m_s: float) -> FloatArray:
    """Static equilibrium at ``speed_m_s`` (≥ 0): every body moving at v, every wheel rolling."""
    if not speed_m_s >= 0.0:
        raise ValueError(f"speed_m_s: expected a value >= 0 m/s, got {speed_m_s!r}")
    x = np.zeros(int(p[P_N_X]), dtype=np.float64)
    rates = car_dof_view(x, X_QD0, N_CARS)  # the rates of the body coordinates, per car
    rates.body_x_m[:] = speed_m_s
    rates.bogie0_x_m[:] = speed_m_s
    rates.bogie1_x_m[:] = speed_m_s
    state = train_state_view(x)
    state.wheel_v_m_s[:] = speed_m_s
    for k in range(N_CARS):
        rw = float(train_car_param_view(p[P_CAR0 + k * P_CAR_STRIDE :]).wheel_radius_m)
        state.wheel_omega_rad_s[4 * k : 4 * k + 4] = speed_m_s / rw
    return x
