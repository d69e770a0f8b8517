"""Coasting: Davis resistance and gradient decelerate the train by F/M_eff (sign conventions, §0)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from train_support import car_masses, default_params, j_eff, no_resistance, pack, step_until

from hilbench.physics import train as tr
from hilbench.units import G_M_S2, P_ATM_PA, kmh_to_m_s


def masses(params, load_case):
    m = sum(sum(np.array(car_masses(params.car(k), load_case)) * (1, 2, 4)) for k in range(3))
    rot = sum(4 * j_eff(params.car(k)) / params.car(k).bogie.wheel_radius_m ** 2 for k in range(3))
    return m, m + rot


def coast(params, gradient, v_kmh, t_s=3.0):
    p = pack(params, "AW1", gradient)
    x = tr.train_initial_state(p, kmh_to_m_s(v_kmh))
    return step_until(p, x, np.full(6, P_ATM_PA), np.zeros(3), t_s, until_stopped=False)


def test_davis_resistance_decelerates_by_r_over_m_eff():
    params = default_params()
    res = params.resistance
    y = coast(params, 0.0, 80.0)
    v = y[tr.Y_SPEED]
    _, m_eff = masses(params, "AW1")
    expected = -(res.davis_a_n + res.davis_b_n_s_m * v + res.davis_c_n_s2_m2 * v * v) / m_eff
    assert y[tr.Y_ACCEL_COM] == pytest.approx(expected, rel=0.01)
    assert y[tr.Y_ACCEL_COM] < 0


@pytest.mark.parametrize("gradient", [20.0, -20.0])
def test_gradient_decelerates_uphill_and_accelerates_downhill(gradient):
    params = no_resistance(default_params())
    y = coast(params, gradient, 50.0)
    m, m_eff = masses(params, "AW1")
    expected = -m * G_M_S2 * math.sin(math.atan(gradient / 1000.0)) / m_eff
    assert y[tr.Y_ACCEL_COM] == pytest.approx(expected, rel=0.01)


def test_no_forces_no_motion_change():
    params = no_resistance(default_params())
    y = coast(params, 0.0, 50.0, 1.0)
    assert y[tr.Y_SPEED] == pytest.approx(kmh_to_m_s(50.0), rel=1e-12)
    assert abs(y[tr.Y_ACCEL_COM]) < 1e-9


def _with_davis(params, a_n=0.0, b=0.0, c=0.0):
    return dataclasses.replace(
        params, resistance=dataclasses.replace(params.resistance, davis_a_n=a_n, davis_b_n_s_m=b, davis_c_n_s2_m2=c)
    )


def test_aerodynamic_drag_acts_on_the_bodies_not_through_the_rail():
    """C·v² only: the rails carry just what spins the wheelsets down, Σ J_eff·a/Rw² (a < 0);
    drag routed through the wheels (the old model) would add C·v² to the rail force."""
    params = _with_davis(default_params(), c=60.0)
    y = coast(params, 0.0, 80.0)
    v = y[tr.Y_SPEED]
    _, m_eff = masses(params, "AW1")
    a = -60.0 * v * v / m_eff
    spin = sum(4 * j_eff(params.car(k)) / params.car(k).bogie.wheel_radius_m ** 2 for k in range(3))
    assert y[tr.Y_ACCEL_COM] == pytest.approx(a, rel=0.01)
    assert y[tr.Y_RAIL_FORCE] == pytest.approx(spin * a, rel=0.03)
    assert abs(y[tr.Y_RAIL_FORCE]) < 0.1 * 60.0 * v * v


def _quasi_static_rolling(params, load_case, a_n):
    """Axle loads (physics.md §1.8) when a rolling resistance A, shared by static axle load,
    is the only retarding force: an axle torque T_r whose reaction is on the frame (internal
    to the bogie, like a brake)."""
    cars = [params.car(k) for k in range(3)]
    n_static = np.array(
        [
            (
                car_masses(cars[a // 4], load_case)[0] / 4
                + car_masses(cars[a // 4], load_case)[1] / 2
                + car_masses(cars[a // 4], load_case)[2]
            )
            for a in range(12)
        ]
    )
    share = n_static / n_static.sum()
    rw = np.array([cars[a // 4].bogie.wheel_radius_m for a in range(12)])
    torques = a_n * share * rw
    j = np.array([j_eff(cars[a // 4]) for a in range(12)])
    m_total = sum(sum(np.array(car_masses(c, load_case)) * (1, 2, 4)) for c in cars)
    a = np.sum(torques / rw) / (m_total + np.sum(j / rw**2))
    f_rail = (torques - j * a / rw) / rw
    loads = np.zeros(12)
    x_front = 0.0
    for k, car in enumerate(cars):
        mc, mb, mw = car_masses(car, load_case)
        body = getattr(car.body, load_case.lower())
        hc, hb, rwk = body.cg_height_m, car.bogie.frame_cg_height_m, car.bogie.wheel_radius_m
        geo = car.geometry
        hbc = (geo.traction_link_height_front_m, geo.traction_link_height_rear_m)
        lc, lb, hcp, jk = geo.bogie_half_distance_m, car.bogie.half_wheelbase_m, geo.coupler_height_m, j_eff(car)
        fb = [f_rail[4 * k + 2 * i] + f_rail[4 * k + 2 * i + 1] - (mb + 2 * mw) * a for i in range(2)]
        x_sum = fb[0] + fb[1] - mc * a
        x_rear = x_sum - x_front
        dv = (fb[0] * (hc - hbc[0]) + fb[1] * (hc - hbc[1]) - x_sum * (hc - hcp)) / lc
        v = (0.5 * (mc * G_M_S2 + dv), 0.5 * (mc * G_M_S2 - dv))
        for i in range(2):
            s = v[i] + (mb + 2 * mw) * G_M_S2
            d = (fb[i] * hbc[i] + mb * a * hb + 2 * mw * a * rwk + 2 * jk * a / rwk) / lb
            loads[4 * k + 2 * i] = 0.5 * (s + d)
            loads[4 * k + 2 * i + 1] = 0.5 * (s - d)
        x_front = -x_rear
    return loads, a


def test_rolling_resistance_reaction_acts_on_the_frame():
    """A large rolling resistance (A = 100 kN, no brakes): after the transients the axle loads
    follow the quasi-static §1.8 formula with the axle torques internal to each bogie (the
    frame takes the reaction); without it every bogie would pitch by 2·T_r/lb more (≈ 4 %)."""
    params = _with_davis(default_params(), a_n=100e3)
    p = pack(params, "AW1", 0.0)
    x = tr.train_initial_state(p, kmh_to_m_s(80.0))
    y = step_until(p, x, np.full(6, P_ATM_PA), np.zeros(3), 8.0, until_stopped=False)
    expected, a = _quasi_static_rolling(params, "AW1", 100e3)
    assert -y[tr.Y_ACCEL_COM] == pytest.approx(a, rel=0.01)
    model = np.array([y[tr.Y_AXLE_LOAD0 + i] for i in range(12)])
    np.testing.assert_allclose(model, expected, rtol=0.01)
