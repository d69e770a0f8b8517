"""Coasting: Davis resistance and gradient decelerate the train by F/M_eff (sign conventions, §0)."""

from __future__ import annotations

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
