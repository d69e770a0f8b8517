"""bcu_demand: load weighing, jerk-limited force demand, emergency, stale/bad-command fallback."""

from __future__ import annotations

import numpy as np
import pytest

from hilbench.control import bcu_demand, bcu_init, service_step_decel
from hilbench.control.layout import (
    FAULT_BAD_COMMAND,
    FAULT_FALLBACK_EMERGENCY,
    FAULT_LOAD_SIGNAL,
    FAULT_STALE_COMMAND,
    MODE_EMERGENCY,
    MODE_RELEASE,
    MODE_SERVICE,
    N_Y,
    U_AIR_SPRING_PA,
    U_BLENDED,
    U_DEMAND_M_S2,
    U_INPUTS_VALID,
    U_MODE,
    Y_CAR_MASS_KG,
    Y_ELECTRIC_OK,
    Y_FAULTS,
    Y_FORCE_DEMAND_N,
    Y_MODE,
)
from hilbench.units import P_ATM_PA

DT = 0.01
P_AW0 = P_ATM_PA + 340e3  # the test chain's calibration points (conftest)
P_AW3 = P_ATM_PA + 630e3
MASS = {True: (33000.0, 53900.0), False: (31000.0, 50400.0)}


def run(p, bogie, u, n):
    s, y = bcu_init(p, bogie), np.zeros(N_Y)
    rows = []
    for _ in range(n):
        bcu_demand(s, p, u, y, DT)
        rows.append(y.copy())
    return s, np.array(rows)


@pytest.mark.parametrize("bogie, motor", [(0, True), (2, False), (5, True)])
@pytest.mark.parametrize(
    "pressure_pa, share",
    [
        (P_AW0, 0.0),
        (P_AW3, 1.0),
        (P_AW0 + 0.25 * (P_AW3 - P_AW0), 0.25),
        (P_AW0 + 0.6 * (P_AW3 - P_AW0), 0.6),
        (P_AW0 - 50e3, 0.0),
        (P_AW3 + 50e3, 1.0),  # outside AW0..AW3 but within the 100 kPa margin: clamped
    ],
)
def test_load_weighing_interpolates_and_clamps(packed, inputs, bogie, motor, pressure_pa, share):
    p = packed(load__filter_s=0.0)
    u = inputs()
    u[U_AIR_SPRING_PA] = pressure_pa
    _, ys = run(p, bogie, u, 3)
    m0, m3 = MASS[motor]
    assert ys[-1, Y_CAR_MASS_KG] == pytest.approx(m0 + share * (m3 - m0), rel=1e-12)
    assert int(ys[-1, Y_FAULTS]) & FAULT_LOAD_SIGNAL == 0


@pytest.mark.parametrize("fallback, index", [("AW3", 1), ("AW0", 0)])
def test_implausible_load_signal_uses_the_fallback_load(packed, inputs, fallback, index):
    p = packed(load__fallback_load=fallback)
    u = inputs()
    u[U_AIR_SPRING_PA] = P_AW0 - 150e3  # beyond the 100 kPa margin: e.g. a broken pipe
    _, ys = run(p, 2, u, 2)
    assert ys[-1, Y_CAR_MASS_KG] == MASS[False][index]
    assert int(ys[-1, Y_FAULTS]) & FAULT_LOAD_SIGNAL


def test_load_filter_is_first_order(packed, inputs):
    tau = 1.0
    p = packed(load__filter_s=tau)
    u = inputs()
    s, y = bcu_init(p, 2), np.zeros(N_Y)
    bcu_demand(s, p, u, y, DT)  # initialises at AW0
    u[U_AIR_SPRING_PA] = P_AW3
    for _ in range(100):  # 1 s
        bcu_demand(s, p, u, y, DT)
    share = 1.0 - (tau / (tau + DT)) ** 100  # discrete first-order step response
    assert y[Y_CAR_MASS_KG] == pytest.approx(MASS[False][0] + share * (MASS[False][1] - MASS[False][0]), rel=1e-9)


@pytest.mark.parametrize("bogie, motor", [(2, False), (1, True)])
@pytest.mark.parametrize("a_req", [0.3, 0.8])
def test_service_demand_is_jerk_limited(packed, inputs, control_params, bogie, motor, a_req):
    p = packed(load__filter_s=0.0)
    rho = control_params.load.rotating_mass_factor_motor if motor else control_params.load.rotating_mass_factor_trailer
    j = control_params.demand.jerk_max_m_s3
    m = MASS[motor][0]
    u = inputs()
    u[U_MODE], u[U_DEMAND_M_S2] = MODE_SERVICE, a_req
    _, ys = run(p, bogie, u, 200)
    f = ys[:, Y_FORCE_DEMAND_N]
    slope_max = j * (1 + rho) * m / 2  # per bogie; the car's two bogies: j·(1+ρ)·m
    slopes = np.diff(np.concatenate([[0.0], f])) / DT
    assert slopes.max() == pytest.approx(slope_max, rel=1e-9)
    assert np.all(slopes <= slope_max * (1 + 1e-9)) and np.all(slopes >= -1e-9)
    final = (1 + rho) * m * a_req / 2
    assert f[-1] == pytest.approx(final, rel=1e-12)
    n_ramp = int(np.ceil(a_req / j / DT - 1e-9))
    assert f[n_ramp - 2] < final and f[n_ramp] == pytest.approx(final)
    # release ramps down at the same limit
    s, y = bcu_init(p, bogie), np.zeros(N_Y)
    for _ in range(200):
        bcu_demand(s, p, u, y, DT)
    u[U_MODE] = MODE_RELEASE
    prev = y[Y_FORCE_DEMAND_N]
    bcu_demand(s, p, u, y, DT)
    assert prev - y[Y_FORCE_DEMAND_N] == pytest.approx(slope_max * DT, rel=1e-9)


def test_emergency_is_not_jerk_limited_and_is_pure_air(packed, inputs, control_params):
    p = packed(load__filter_s=0.0)
    u = inputs()
    u[U_MODE], u[U_BLENDED] = MODE_EMERGENCY, 1.0
    u[U_AIR_SPRING_PA] = P_AW3
    _, ys = run(p, 2, u, 1)
    rho = control_params.load.rotating_mass_factor_trailer
    expected = (1 + rho) * MASS[False][1] * control_params.demand.emergency_decel_m_s2 / 2
    assert ys[0, Y_FORCE_DEMAND_N] == pytest.approx(expected, rel=1e-12)
    assert ys[0, Y_ELECTRIC_OK] == 0.0


@pytest.mark.parametrize("demand, expected", [(-0.5, 0.0), (3.0, 1.0), (0.5, 0.5)])
def test_service_demand_clamped_to_zero_and_full_service(packed, inputs, control_params, demand, expected):
    p = packed(load__filter_s=0.0)
    u = inputs()
    u[U_MODE], u[U_DEMAND_M_S2] = MODE_SERVICE, demand
    _, ys = run(p, 2, u, 300)
    rho = control_params.load.rotating_mass_factor_trailer
    a = expected * control_params.demand.service_decel_max_m_s2
    assert ys[-1, Y_FORCE_DEMAND_N] == pytest.approx((1 + rho) * MASS[False][0] * a / 2, abs=1e-9)


def test_service_steps_map_linearly(control_params):
    n, a_max = control_params.demand.service_steps, control_params.demand.service_decel_max_m_s2
    assert [service_step_decel(k, control_params) for k in range(n + 1)] == pytest.approx(
        [k * a_max / n for k in range(n + 1)]
    )
    with pytest.raises(ValueError, match="step: expected 0..7"):
        service_step_decel(8, control_params)


@pytest.mark.parametrize(
    "mode, blended, ok",
    [(MODE_SERVICE, 1.0, 1.0), (MODE_SERVICE, 0.0, 0.0), (MODE_EMERGENCY, 1.0, 0.0), (MODE_RELEASE, 1.0, 1.0)],
)
def test_electric_ok_only_for_blended_service_and_its_release_ramp(packed, inputs, mode, blended, ok):
    u = inputs()
    u[U_MODE], u[U_BLENDED], u[U_DEMAND_M_S2] = mode, blended, 0.5
    _, ys = run(packed(), 0, u, 2)
    assert ys[-1, Y_ELECTRIC_OK] == ok


def test_stale_command_holds_then_emergency_latched_until_release(packed, inputs, control_params):
    hold_s = control_params.fallback.stale_hold_s
    p = packed(load__filter_s=0.0)
    u = inputs()
    u[U_MODE], u[U_DEMAND_M_S2], u[U_BLENDED] = MODE_SERVICE, 0.5, 1.0
    s, y = bcu_init(p, 2), np.zeros(N_Y)
    for _ in range(100):
        bcu_demand(s, p, u, y, DT)
    u[U_INPUTS_VALID] = 0.0
    u[U_MODE] = MODE_RELEASE  # whatever a stale slot holds, it is not used
    n_hold = round(hold_s / DT)
    modes, faults = [], []
    for _ in range(n_hold + 3):
        bcu_demand(s, p, u, y, DT)
        modes.append(y[Y_MODE])
        faults.append(int(y[Y_FAULTS]))
    assert modes[:n_hold] == [MODE_SERVICE] * n_hold
    assert modes[-1] == MODE_EMERGENCY and faults[-1] & FAULT_FALLBACK_EMERGENCY and faults[0] & FAULT_STALE_COMMAND
    rho = control_params.load.rotating_mass_factor_trailer
    assert y[Y_FORCE_DEMAND_N] == pytest.approx((1 + rho) * MASS[False][0] * 1.2 / 2)
    assert y[Y_ELECTRIC_OK] == 0.0
    u[U_INPUTS_VALID], u[U_MODE] = 1.0, MODE_SERVICE  # valid again, but not a release: stays latched
    bcu_demand(s, p, u, y, DT)
    assert y[Y_MODE] == MODE_EMERGENCY
    u[U_MODE] = MODE_RELEASE
    bcu_demand(s, p, u, y, DT)
    assert y[Y_MODE] == MODE_RELEASE and int(y[Y_FAULTS]) == 0


def test_stale_action_hold_keeps_the_last_command(packed, inputs):
    p = packed(fallback__stale_action="hold")
    u = inputs()
    u[U_MODE], u[U_DEMAND_M_S2] = MODE_SERVICE, 0.5
    s, y = bcu_init(p, 2), np.zeros(N_Y)
    bcu_demand(s, p, u, y, DT)
    u[U_INPUTS_VALID] = 0.0
    for _ in range(1000):
        bcu_demand(s, p, u, y, DT)
    assert y[Y_MODE] == MODE_SERVICE and int(y[Y_FAULTS]) & FAULT_STALE_COMMAND


@pytest.mark.parametrize("mode, demand", [(7.0, 0.5), (MODE_SERVICE, float("nan")), (-1.0, 0.0)])
def test_malformed_command_is_not_used(packed, inputs, control_params, mode, demand):
    p = packed(fallback__latch_emergency=False)
    u = inputs()
    u[U_MODE], u[U_DEMAND_M_S2] = mode, demand
    _, ys = run(p, 2, u, round(control_params.fallback.stale_hold_s / DT) + 2)
    assert ys[0, Y_MODE] == MODE_RELEASE and int(ys[0, Y_FAULTS]) & FAULT_BAD_COMMAND
    assert ys[-1, Y_MODE] == MODE_EMERGENCY
    assert np.all(np.isfinite(ys[:, Y_FORCE_DEMAND_N]))
