"""Valve-test mode: PWM pass-through from (period, on-time, valve), timed in controller cycles."""

from __future__ import annotations

import numpy as np
import pytest

from hilbench.control import Bcu
from hilbench.control.layout import (
    FAULT_BAD_COMMAND,
    MODE_RELEASE,
    MODE_VALVE_TEST,
    PWM_VALVE_EXHAUST,
    PWM_VALVE_INLET,
    PWM_VALVE_NONE,
    WSP_IDLE,
    Y_EXHAUST,
    Y_FAULTS,
    Y_INLET,
    Y_MODE,
    Y_WSP_STATE,
)
from hilbench.units import P_ATM_PA

P_AW0 = P_ATM_PA + 340e3


def run(p, n, **inputs):
    bcu = Bcu(p, 3)
    bcu.set_inputs(air_spring_pa=P_AW0, v1_pressure_pa=P_ATM_PA, **inputs)
    rows = []
    for _ in range(n):
        bcu.step()
        rows.append((bcu.y[Y_INLET], bcu.y[Y_EXHAUST], bcu.y[Y_MODE], bcu.y[Y_WSP_STATE], bcu.y[Y_FAULTS]))
    return bcu, np.array(rows)


@pytest.mark.parametrize("period_s, on_s", [(1.6, 0.4), (0.1, 0.03), (0.5, 0.0), (0.2, 0.2)])
@pytest.mark.parametrize("valve, column", [(PWM_VALVE_INLET, 0), (PWM_VALVE_EXHAUST, 1)])
def test_chosen_valve_is_on_for_the_on_time_of_every_period(packed, period_s, on_s, valve, column):
    period_k, on_k = round(period_s / 0.01), round(on_s / 0.01)
    _, r = run(packed(), 3 * period_k + 7, mode=MODE_VALVE_TEST, pwm_period_s=period_s, pwm_on_s=on_s, pwm_valve=valve)
    k = np.arange(len(r))
    assert np.array_equal(r[:, column], (k % period_k < on_k).astype(float))
    assert np.all(r[:, 1 - column] == 0.0)
    assert np.all(r[:, 2] == MODE_VALVE_TEST) and np.all(r[:, 3] == WSP_IDLE)


def test_no_valve_selected_means_both_closed(packed):
    _, r = run(packed(), 50, mode=MODE_VALVE_TEST, pwm_period_s=0.2, pwm_on_s=0.1, pwm_valve=PWM_VALVE_NONE)
    assert np.all(r[:, :2] == 0.0)


def test_valve_test_restarts_its_period_when_entered(packed):
    bcu, _ = run(packed(), 37, mode=MODE_VALVE_TEST, pwm_period_s=0.5, pwm_on_s=0.1, pwm_valve=PWM_VALVE_INLET)
    bcu.set_inputs(mode=MODE_RELEASE)
    bcu.step()
    bcu.set_inputs(mode=MODE_VALVE_TEST)
    ons = []
    for _ in range(50):
        bcu.step()
        ons.append(bcu.y[Y_INLET])
    assert ons == [1.0] * 10 + [0.0] * 40


def test_valve_test_refused_while_moving(packed, control_params):
    v = (control_params.valve_test.max_speed_kmh + 5.0) / 3.6
    _, r = run(
        packed(),
        10,
        mode=MODE_VALVE_TEST,
        pwm_period_s=0.2,
        pwm_on_s=0.1,
        pwm_valve=PWM_VALVE_INLET,
        ref_speed_m_s=v,
        axle_speed0_m_s=v,
        axle_speed1_m_s=v,
    )
    assert np.all(r[:, 0] == 0.0) and np.all(r[:, 2] == MODE_RELEASE)
    assert np.all(r[:, 4].astype(int) & FAULT_BAD_COMMAND)
