"""Helpers for the train-model tests: parameters, an independent brake chain, a stepping loop.

Everything here is written from physics.md, not from the model code, so tests compare
the model against it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from hilbench.config.loader import load_section
from hilbench.paths import DEFAULT_CONFIG
from hilbench.physics import train as tr
from hilbench.physics.train_params import CarTypeParams, Track, TrainParams
from hilbench.units import G_M_S2, P_ATM_PA

__all__ = ["default_params", "no_resistance", "car_masses", "j_eff", "shoe_torque", "step_until", "pack"]


def default_params() -> TrainParams:
    return load_section(TrainParams, DEFAULT_CONFIG, "train")


def no_resistance(params: TrainParams) -> TrainParams:
    return dataclasses.replace(
        params, resistance=dataclasses.replace(params.resistance, davis_a_n=0.0, davis_b_n_s_m=0.0, davis_c_n_s2_m2=0.0)
    )


def pack(
    params: TrainParams, load_case: str = "AW0", gradient_permille: float = 0.0, adhesion: str | float = "dry"
) -> np.ndarray:
    return tr.pack_train(params, load_case, Track(gradient_permille=gradient_permille, adhesion=adhesion))


def j_eff(car: CarTypeParams) -> float:
    """Spin inertia per wheelset incl. the motor rotor seen through the gear (physics.md §3.2)."""
    j = car.bogie.wheelset_spin_inertia_kg_m2
    if car.motored:
        assert car.drive is not None
        j += car.drive.gear_ratio**2 * car.drive.rotor_inertia_kg_m2
    return j


def car_masses(car: CarTypeParams, load_case: str) -> tuple[float, float, float]:
    """(body, frame, wheelset) masses, kg."""
    body = getattr(car.body, load_case.lower()).mass_kg
    return body, car.bogie.frame_mass_kg, car.bogie.wheelset_mass_kg


def shoe_torque(car: CarTypeParams, p_bc_pa: float, speed_m_s: float) -> float:
    """T_p = n_u·μ_s(v)·η_r·i_r·[(p − p_a)·A_p − F_rs]₊·Rbr per wheelset (physics.md §1.6);
    μ_s(v) = the blocks' actual level × the μ_s(v) table."""
    br = car.brake
    f = (p_bc_pa - P_ATM_PA) * br.bc_piston_area_m2 - br.return_spring_force_n
    fs = br.lever_ratio * br.lever_efficiency * max(f, 0.0)
    mu = br.friction_level * float(np.interp(speed_m_s * 3.6, br.friction_speed_kmh, br.friction_coefficient))
    rbr = br.friction_radius_m or car.bogie.wheel_radius_m
    return br.units_per_wheelset * mu * fs * rbr


def static_axle_load(car: CarTypeParams, load_case: str) -> float:
    mc, mb, mw = car_masses(car, load_case)
    return (mc / 4 + mb / 2 + mw) * G_M_S2


def step_until(
    p: np.ndarray,
    x: np.ndarray,
    bc: np.ndarray | Callable[[float], np.ndarray],
    eb: np.ndarray | Callable[[float], np.ndarray],
    t_max_s: float,
    dt_s: float = 0.001,
    every: Callable[[np.ndarray], None] | None = None,
    until_stopped: bool = True,
) -> np.ndarray:
    """Step the kernel from Python until standstill (or ``t_max_s``); returns the last ``y``."""
    y = np.zeros(tr.N_Y)
    n = int(round(t_max_s / dt_s))
    for _ in range(n):
        t = x[tr.X_TIME]
        u_bc = bc(t) if callable(bc) else bc
        u_eb = eb(t) if callable(eb) else eb
        tr.train_step(x, p, u_bc, u_eb, dt_s, y)
        if every is not None:
            every(y)
        if until_stopped and y[tr.Y_STOPPED] == 1.0:
            break
    return y
