"""Wheel–rail adhesion: slide and lock above μ·N·Rw, rolling below, the μ·N bound, re-stick, standstill.

Brake torques and adhesion limits are computed here from the parameters (physics.md §1.5,
§1.6); only bogie 3 (car 2, front bogie: axles 5 and 6) is braked.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from train_support import default_params, pack, shoe_torque, static_axle_load, step_until

from hilbench.physics import train as tr
from hilbench.units import P_ATM_PA, kmh_to_m_s, kpa_gauge_to_pa_abs

V0 = kmh_to_m_s(60.0)
BRAKED = (4, 5)  # axles 5, 6 (0-based)


def one_bogie(p_kpa):
    bc = np.full(6, P_ATM_PA)
    bc[2] = kpa_gauge_to_pa_abs(p_kpa)
    return bc


def run(mu, p_kpa, t_s, bc=None):
    params = default_params()
    p = pack(params, "AW0", 0.0, mu)
    x = tr.train_initial_state(p, V0)
    rows = []
    step_until(
        p,
        x,
        bc if bc is not None else one_bogie(p_kpa),
        np.zeros(3),
        t_s,
        every=lambda y: rows.append(y.copy()),
        until_stopped=False,
    )
    return params, p, x, np.array(rows)


def test_torque_above_adhesion_slides_and_locks():
    mu, p_kpa = 0.05, 400.0
    params, _, _, ys = run(mu, p_kpa, 3.0)
    car = params.car(1)
    t_brake = shoe_torque(car, kpa_gauge_to_pa_abs(p_kpa), V0)
    t_adh = mu * static_axle_load(car, "AW0") * car.bogie.wheel_radius_m
    assert t_brake > 2.0 * t_adh  # precondition: clearly above μ·N·Rw
    end = ys[-1]
    assert end[tr.Y_SPEED] > 0.8 * V0  # the train is still running...
    for a in BRAKED:
        assert end[tr.Y_SLIDING0 + a] == 1.0
        assert end[tr.Y_AXLE_SPEED0 + a] == 0.0  # ...on locked wheels (Ω exactly 0, no chatter)
        assert end[tr.Y_SLIP0 + a] == 1.0
        locked = np.flatnonzero(ys[:, tr.Y_AXLE_SPEED0 + a] == 0.0)
        assert locked.size and np.all(ys[locked[0] :, tr.Y_AXLE_SPEED0 + a] == 0.0)  # stays locked
    for a in set(range(12)) - set(BRAKED):
        assert np.all(ys[:, tr.Y_SLIDING0 + a] == 0.0)
        assert np.max(np.abs(ys[:, tr.Y_SLIP0 + a])) < 1e-9


def test_same_torque_at_high_adhesion_keeps_rolling():
    mu, p_kpa = 0.4, 300.0
    params, _, _, ys = run(mu, p_kpa, 3.0)
    car = params.car(1)
    t_brake = shoe_torque(car, kpa_gauge_to_pa_abs(p_kpa), V0)
    assert t_brake < 0.8 * mu * static_axle_load(car, "AW0") * car.bogie.wheel_radius_m  # precondition
    assert np.all(ys[:, tr.Y_SLIDING0 : tr.Y_SLIDING0 + 12] == 0.0)
    assert np.max(np.abs(ys[:, tr.Y_SLIP0 : tr.Y_SLIP0 + 12])) < 1e-9
    # rolling: the rail force is F_cr, which at steady deceleration carries almost the whole torque
    for a in BRAKED:
        assert ys[-1, tr.Y_RAIL_FORCE0 + a] > 0.9 * t_brake / car.bogie.wheel_radius_m


def check_rail_force_bound(ys):
    f = ys[:, tr.Y_RAIL_FORCE0 : tr.Y_RAIL_FORCE0 + 12]
    limit = ys[:, tr.Y_MU_LIMIT0 : tr.Y_MU_LIMIT0 + 12] * np.maximum(ys[:, tr.Y_AXLE_LOAD0 : tr.Y_AXLE_LOAD0 + 12], 0)
    assert np.all(np.abs(f) <= limit * (1 + 1e-9) + 1e-6)
    assert np.all(f.sum(axis=1) <= limit.sum(axis=1) * (1 + 1e-9) + 1e-6)


def test_retarding_force_never_exceeds_sum_mu_n():
    for mu, p_kpa in ((0.05, 300.0), (0.1, 450.0), (0.4, 300.0)):
        _, _, _, ys = run(mu, p_kpa, 3.0, bc=np.full(6, kpa_gauge_to_pa_abs(p_kpa)))
        check_rail_force_bound(ys)


def test_released_wheel_spins_up_and_re_sticks():
    def bc(t):  # lock with 400 kPa, release at 1.5 s (a WSP dump)
        return one_bogie(400.0 if t < 1.5 else 0.0)

    params = default_params()
    p = pack(params, "AW0", 0.0, 0.05)
    x = tr.train_initial_state(p, V0)
    rows = []
    step_until(p, x, bc, np.zeros(3), 12.0, every=lambda y: rows.append(y.copy()), until_stopped=False)
    ys = np.array(rows)
    i_rel = 1499
    for a in BRAKED:
        assert ys[i_rel, tr.Y_AXLE_SPEED0 + a] == 0.0  # locked before the release
        assert ys[-1, tr.Y_SLIDING0 + a] == 0.0  # rolling again
        assert abs(ys[-1, tr.Y_SLIP0 + a]) < 1e-9
        assert ys[-1, tr.Y_AXLE_SPEED0 + a] > 0.9 * V0
    check_rail_force_bound(ys)


def test_standstill_is_held_without_chatter():
    params = default_params()
    p = pack(params, "AW0", 20.0, "dry")  # uphill: the brakes must hold the train
    x = tr.train_initial_state(p, kmh_to_m_s(30.0))
    # 350 kPa(g): a holding torque well above the largest transient axle force of the stopping
    # jolt (the body swinging back on the suspension); at a marginal torque the wheels would
    # legitimately creep back a few µm/s while the jolt decays.
    bc = np.full(6, kpa_gauge_to_pa_abs(350.0))
    y = step_until(p, x, bc, np.zeros(3), 60.0)
    assert y[tr.Y_STOPPED] == 1.0
    rows = []
    step_until(p, x, bc, np.zeros(3), 5.0, every=lambda yy: rows.append(yy.copy()), until_stopped=False)
    ys = np.array(rows)
    assert np.all(ys[:, tr.Y_AXLE_SPEED0 : tr.Y_AXLE_SPEED0 + 12] == 0.0)
    assert np.all(ys[:, tr.Y_STOPPED] == 1.0)
    assert np.all(x[tr.X_WV0 : tr.X_WV0 + 12] == 0.0)
    assert abs(ys[-1, tr.Y_SPEED]) < 1e-3  # body oscillation on the suspension decays


@settings(max_examples=12, deadline=None)
@given(
    p_kpa=st.floats(40.0, 450.0),
    mu=st.floats(0.03, 0.4),
    grad=st.floats(-20.0, 20.0),
    v_kmh=st.floats(5.0, 100.0),
    bogie=st.integers(0, 5),
)
def test_speed_never_negative_while_braking(p_kpa, mu, grad, v_kmh, bogie):
    params = default_params()
    p = pack(params, "AW0", grad, mu)
    x = tr.train_initial_state(p, kmh_to_m_s(v_kmh))
    bc = np.full(6, kpa_gauge_to_pa_abs(p_kpa))
    bc[bogie] = kpa_gauge_to_pa_abs(min(450.0, 2 * p_kpa))  # one bogie braking harder
    low = [np.inf, np.inf]

    def watch(y):
        low[0] = min(low[0], float(np.min(y[tr.Y_AXLE_SPEED0 : tr.Y_AXLE_SPEED0 + 12])))
        low[1] = min(low[1], float(np.min(x[tr.X_WV0 : tr.X_WV0 + 12])))

    step_until(p, x, bc, np.zeros(3), 30.0, every=watch)
    assert low[0] >= 0.0 and low[1] >= 0.0
