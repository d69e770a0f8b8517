"""Electric brake actuator: dead time, first-order lag (63 % at T_e), availability cap (physics.md §1.6)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from train_support import default_params, pack, step_until

from hilbench.physics import train as tr
from hilbench.physics.train_params import Track
from hilbench.units import P_ATM_PA, kmh_to_m_s

DT = 0.001


def step_response(v_kmh, demand_n, t_step_s=0.5, t_end_s=2.0, pack_step_s=None):
    """Electric step response at 1 ms steps; ``pack_step_s``: pack for another nominal step, so the
    kernel discretises the actuator per step instead of using the packed constants."""
    params = default_params()
    p = pack(params, "AW0") if pack_step_s is None else tr.pack_train(params, "AW0", Track(), step_s=pack_step_s)
    x = tr.train_initial_state(p, kmh_to_m_s(v_kmh))
    rows = []
    on = np.full(3, demand_n)  # also to car 2, a trailer: its demand must be ignored

    def cmd(t):
        return on if t >= t_step_s - 0.5 * DT else np.zeros(3)

    step_until(p, x, np.full(6, P_ATM_PA), cmd, t_end_s, DT, every=lambda y: rows.append(y.copy()), until_stopped=False)
    ys = np.array(rows)
    t = ys[:, tr.Y_TIME]  # time at the end of each step
    return params, t, ys


@pytest.mark.parametrize("pack_step_s", [None, 0.0005], ids=["nominal step", "step not the packed one"])
def test_dead_time_and_63_percent_at_the_lag_constant(pack_step_s):
    f_cmd = 10e3
    params, t, ys = step_response(60.0, f_cmd, pack_step_s=pack_step_s)
    eb = params.car(0).electric_brake
    assert eb is not None and params.car(2).electric_brake == eb and not params.car(1).motored
    tau_d, t_e = eb.dead_time_s, eb.lag_s
    t0 = 0.5
    for k in (0, 2):
        f = ys[:, tr.Y_EBRAKE_ACHIEVED0 + k]
        assert np.all(f[t <= t0 + tau_d + 1e-9] == 0.0)  # nothing during the dead time
        assert f[np.searchsorted(t, t0 + tau_d + 1e-9)] > 0.0  # ...and a response right after it
        assert np.interp(t0 + tau_d + t_e, t, f) == pytest.approx((1 - math.exp(-1)) * f_cmd, rel=0.005)
        assert np.interp(t0 + tau_d + 3 * t_e, t, f) == pytest.approx((1 - math.exp(-3)) * f_cmd, rel=0.005)
        assert np.all(np.diff(f) >= -1e-9) and f.max() <= f_cmd
    assert np.all(ys[:, tr.Y_EBRAKE_ACHIEVED0 + 1] == 0.0)  # trailer
    # the achieved force acts on the wheels: total brake force = Σ achieved (Rebr = Rw)
    f_sum = ys[-1, tr.Y_EBRAKE_ACHIEVED0] + ys[-1, tr.Y_EBRAKE_ACHIEVED0 + 2]
    assert ys[-1, tr.Y_BRAKE_FORCE] == pytest.approx(f_sum, rel=1e-9)


@pytest.mark.parametrize("v_kmh", [2.0, 5.0, 8.0, 30.0, 80.0, 100.0])
def test_availability_cap(v_kmh):
    params = default_params()
    eb = params.car(0).electric_brake
    v = kmh_to_m_s(v_kmh)
    phi = min(1.0, max(0.0, (v_kmh - eb.fade_end_speed_kmh) / (eb.fade_start_speed_kmh - eb.fade_end_speed_kmh)))
    expected = min(eb.max_force_n, eb.max_power_w / v) * phi
    p = pack(params, "AW0")
    x = tr.train_initial_state(p, v)
    y = np.zeros(tr.N_Y)
    demand = np.full(3, 200e3)
    tr.train_step(x, p, np.full(6, P_ATM_PA), demand, DT, y)
    assert y[tr.Y_EBRAKE_AVAILABLE0] == pytest.approx(expected, rel=1e-3, abs=1e-6)
    step_until(p, x, np.full(6, P_ATM_PA), demand, 3.0, until_stopped=False)
    tr.train_step(x, p, np.full(6, P_ATM_PA), demand, DT, y)
    assert y[tr.Y_EBRAKE_ACHIEVED0] <= y[tr.Y_EBRAKE_AVAILABLE0] + 1e-9
