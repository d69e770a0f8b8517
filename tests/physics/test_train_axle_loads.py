"""Quasi-static axle loads under constant braking (physics.md §1.8) against the dynamic model.

The model runs the scenario configs/scenarios/axle_load_80kmh.yaml (constant 1 m/s², equal
torque on every axle, so the couplers carry the Mc/T mass difference).  The test recomputes
every quantity from the parameters and the recorded BC pressures: shoe torques → rail
forces → bogie longitudinal forces → rigid-train coupler forces → body and bogie load
transfer → N1..N12, and compares after the transients, within 1 %.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from train_support import car_masses, default_params, j_eff, no_resistance, shoe_torque

from hilbench.paths import SCENARIO_DIR
from hilbench.sim.model_only import ModelOnlyRun
from hilbench.sim.scenario import load_scenario
from hilbench.units import G_M_S2, P_ATM_PA


def quasi_static_loads(params, load_case, bc_pa, axle_speed_m_s):
    """N per axle (12) and the deceleration a, physics.md §1.8 with coupler forces."""
    cars = [params.car(k) for k in range(3)]
    torques = np.array([shoe_torque(cars[a // 4], bc_pa[a // 2], axle_speed_m_s[a]) for a in range(12)])
    rw = np.array([cars[a // 4].bogie.wheel_radius_m for a in range(12)])
    j = np.array([j_eff(cars[a // 4]) for a in range(12)])
    m_total = sum(sum(np.array(car_masses(c, load_case)) * (1, 2, 4)) for c in cars)
    a = np.sum(torques / rw) / (m_total + np.sum(j / rw**2))  # level track, no resistance
    f_rail = (torques - j * a / rw) / rw  # J·Ω̇ = Rw·F_r − T with Ω̇ = −a/Rw
    loads = np.zeros(12)
    x_front = 0.0  # coupler force on the car from the car ahead (+ forward)
    for k, car in enumerate(cars):
        mc, mb, mw = car_masses(car, load_case)
        body = getattr(car.body, load_case.lower())
        hc, hb, rwk = body.cg_height_m, car.bogie.frame_cg_height_m, car.bogie.wheel_radius_m
        geo = car.geometry
        hbc = (geo.traction_link_height_front_m, geo.traction_link_height_rear_m)
        lc, lb, hcp, jk = geo.bogie_half_distance_m, car.bogie.half_wheelbase_m, geo.coupler_height_m, j_eff(car)
        fb = [f_rail[4 * k + 2 * i] + f_rail[4 * k + 2 * i + 1] - (mb + 2 * mw) * a for i in range(2)]
        x_sum = fb[0] + fb[1] - mc * a  # X_f + X_r (body: ΣFb = m_c a + X_f + X_r)
        x_rear = x_sum - x_front
        dv = (fb[0] * (hc - hbc[0]) + fb[1] * (hc - hbc[1]) - x_sum * (hc - hcp)) / lc  # V1 − V2
        v = (0.5 * (mc * G_M_S2 + dv), 0.5 * (mc * G_M_S2 - dv))
        for i in range(2):
            s = v[i] + (mb + 2 * mw) * G_M_S2
            d = (fb[i] * hbc[i] + mb * a * hb + 2 * mw * a * rwk + 2 * jk * a / rwk) / lb
            loads[4 * k + 2 * i] = 0.5 * (s + d)
            loads[4 * k + 2 * i + 1] = 0.5 * (s - d)
        x_front = -x_rear
    assert abs(x_front) < 1e-6 * m_total  # the rear car has no coupler behind it
    return loads, a


@pytest.mark.parametrize("load_case, distribution", [("AW0", "uniform"), ("AW3", "uniform"), ("AW2", "per_car")])
def test_axle_loads_match_quasi_static_formula(load_case, distribution):
    sc = load_scenario(SCENARIO_DIR / "axle_load_80kmh.yaml")
    assert sc.brake.deceleration_m_s2 == 1.0 and sc.load_case == "AW0"
    sc = dataclasses.replace(sc, load_case=load_case, brake=dataclasses.replace(sc.brake, distribution=distribution))
    params = no_resistance(default_params())
    run = ModelOnlyRun(sc, params)
    run.run()
    rec = run.recording()
    assert rec.stopped
    t = rec.column("time_s")
    checked = 0
    for t_check in (rec.t_init_s + 6.0, rec.t_init_s + 12.0, rec.t_init_s + 18.0):
        i = int(np.argmin(np.abs(t - t_check)))
        bc = [rec.column(f"bc_pressure_kpa_{b}")[i] * 1e3 + P_ATM_PA for b in range(1, 7)]
        v_ax = [rec.column(f"axle_speed_m_s_{a}")[i] for a in range(1, 13)]
        expected, a = quasi_static_loads(params, load_case, bc, v_ax)
        assert a == pytest.approx(1.0, rel=0.01)  # the inversion reaches the target
        assert -rec.column("train_accel_m_s2")[i] == pytest.approx(a, rel=0.01)
        model = np.array([rec.column(f"axle_load_kn_{a}")[i] * 1e3 for a in range(1, 13)])
        np.testing.assert_allclose(model, expected, rtol=0.01)
        checked += 1
    assert checked == 3


def test_axle_order_is_1_3_2_4_for_a_realistic_traction_link():
    params = default_params()
    for k in range(3):
        hbc = params.car(k).geometry.traction_link_height_front_m
        assert 0.1 <= hbc <= 0.5  # physics.md §4: realistic traction-link heights
    sc = load_scenario(SCENARIO_DIR / "axle_load_80kmh.yaml")
    run = ModelOnlyRun(sc, params)
    run.run()
    rec = run.recording()
    i = int(np.argmin(np.abs(rec.column("time_s") - (rec.t_init_s + 10.0))))
    for k in range(3):
        n1, n2, n3, n4 = (rec.column(f"axle_load_kn_{4 * k + j}")[i] for j in range(1, 5))
        assert n1 > n3 > n2 > n4, f"car {k + 1}: {n1:.2f} {n2:.2f} {n3:.2f} {n4:.2f}"
