"""WSP state machine on synthetic axle-speed traces (one bogie, simple pressure plant in the test)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hilbench.control import bcu_control, bcu_demand, bcu_init
from hilbench.control.layout import (
    FAULT_SPEED_SIGNAL,
    FAULT_WSP_TIMEOUT,
    MODE_RELEASE,
    MODE_SERVICE,
    N_Y,
    U_AXLE_SPEED0_M_S,
    U_AXLE_SPEED1_M_S,
    U_DEMAND_M_S2,
    U_MODE,
    U_REF_SPEED_M_S,
    U_V1_PRESSURE_PA,
    WSP_DUMP,
    WSP_HOLD,
    WSP_IDLE,
    WSP_REAPPLY,
    WSP_TIMEOUT,
    Y_EXHAUST,
    Y_FAULTS,
    Y_INLET,
    Y_TARGET_PA,
    Y_WSP_ACTIVE,
    Y_WSP_STATE,
)
from hilbench.units import P_ATM_PA, kmh_to_m_s

DT = 0.01
A_TRAIN = 0.8  # train deceleration in the traces, m/s²


class Bogie:
    """One BCU on a first-order BC plant (inlet → supply, exhaust → atmosphere); the time
    constants give ≈ 220 kPa/s filling at 300 kPa(g) and ≈ 150 kPa/s venting at 250 kPa(g)."""

    def __init__(self, p, inputs, tau_in=2.7, tau_ex=1.7):
        self.p, self.s, self.u, self.y = p, bcu_init(p, 2), inputs(), np.zeros(N_Y)
        self.u[U_MODE], self.u[U_DEMAND_M_S2] = MODE_SERVICE, A_TRAIN
        self.bc = P_ATM_PA
        self.k_in, self.k_ex = 1 - math.exp(-DT / tau_in), 1 - math.exp(-DT / tau_ex)
        self.log: list[tuple[float, ...]] = []

    def cycle(self, v_ref, v0, v1=None):
        u = self.u
        u[U_REF_SPEED_M_S], u[U_AXLE_SPEED0_M_S] = v_ref, v0
        u[U_AXLE_SPEED1_M_S] = v_ref if v1 is None else v1
        u[U_V1_PRESSURE_PA] = self.bc
        bcu_demand(self.s, self.p, u, self.y, DT)
        bcu_control(self.s, self.p, u, self.y, DT)
        y = self.y
        assert not (y[Y_INLET] and y[Y_EXHAUST])
        self.log.append((y[Y_WSP_STATE], y[Y_INLET], y[Y_EXHAUST], self.bc, y[Y_TARGET_PA], y[Y_FAULTS]))
        if y[Y_INLET]:
            self.bc += self.k_in * (900e3 - self.bc)
        if y[Y_EXHAUST]:
            self.bc += self.k_ex * (P_ATM_PA - self.bc)
        return int(y[Y_WSP_STATE])

    def roll(self, v, seconds):
        """Brake with every wheel rolling; returns the speed reached."""
        for _ in range(round(seconds / DT)):
            assert self.cycle(v, v) == WSP_IDLE
            v -= A_TRAIN * DT
        return v


def detect_time(bogie, v, axle0):
    """Feed axle0(t, v_ref) until WSP leaves IDLE; returns (t, v_ref, v_axle, state)."""
    t = 0.0
    while t < 5.0:
        w = axle0(t, v)
        st = bogie.cycle(v, w)
        if st != WSP_IDLE:
            return t, v, w, st
        t += DT
        v -= A_TRAIN * DT
    raise AssertionError("no slide detected")


@pytest.mark.parametrize("criterion", ["speed_difference", "slip", "wheel_deceleration"])
def test_each_criterion_detects_a_slide_on_its_own(packed, inputs, control_params, criterion):
    w = control_params.wsp
    off = dict(wsp__speed_diff_abs_kmh=1000.0, wsp__slip_max=0.99, wsp__wheel_decel_max_m_s2=50.0)
    on = {
        "speed_difference": ("wsp__speed_diff_abs_kmh", w.speed_diff_abs_kmh),
        "slip": ("wsp__slip_max", w.slip_max),
        "wheel_deceleration": ("wsp__wheel_decel_max_m_s2", w.wheel_decel_max_m_s2),
    }[criterion]
    off[on[0]] = on[1]
    p = packed(wsp__decel_filter_s=0.0, **off)
    b = Bogie(p, inputs)
    v = b.roll(kmh_to_m_s(50.0), 2.0)
    if criterion == "wheel_deceleration":
        extra = 4.0  # the axle brakes 4 m/s² harder than the train: 4.8 m/s² in all
        t, vr, va, st = detect_time(b, v, lambda t, vr: vr - extra * (t + DT))
        assert st == WSP_HOLD and b.y[Y_INLET] == 0.0
        assert A_TRAIN + extra > w.wheel_decel_max_m_s2 and t == pytest.approx(0.0, abs=1e-9)
        return
    extra = 0.5  # a slow creep-away: the axle's deceleration stays far below the decel criterion
    t, vr, va, st = detect_time(b, v, lambda t, vr: vr - extra * (t + DT))
    assert st == WSP_DUMP and b.y[Y_EXHAUST] == 2.0 and b.y[Y_WSP_ACTIVE] == 1.0  # 2: EP exhaust + dump valve
    dv = vr - va
    dv_before = dv - extra * DT
    if criterion == "speed_difference":
        threshold = kmh_to_m_s(w.speed_diff_abs_kmh) + w.speed_diff_rel * vr
    else:
        threshold = w.slip_max * vr
    assert dv > threshold and dv_before <= threshold + extra * DT + A_TRAIN * DT * w.speed_diff_rel


def test_dump_then_hold_then_pulsed_reapply_then_idle(packed, inputs, control_params):
    w = control_params.wsp
    p = packed(wsp__decel_filter_s=0.0)
    b = Bogie(p, inputs)
    v = b.roll(kmh_to_m_s(50.0), 2.5)
    bc_braked = b.bc
    target = b.y[Y_TARGET_PA]
    assert abs(bc_braked - target) < 10e3  # the plant is at the target before the slide
    # the axle slides away at 3 m/s² relative, then recovers at +6 m/s² once the pressure has dropped
    w0, phase, states = v, "slide", []
    for _ in range(600):
        if phase == "slide":
            w0 -= (A_TRAIN + 2.0) * DT
            if b.bc < bc_braked - 80e3:
                phase = "recover"
        elif phase == "recover":
            w0 = min(v, w0 + 6.0 * DT)
        states.append(b.cycle(v, w0))
        v -= A_TRAIN * DT
    log = np.array(b.log[-600:])
    seq = [states[0]] + [s for a, s in zip(states, states[1:]) if s != a]
    seq = seq[seq.index(WSP_DUMP) :]  # an incipient slide may first trigger a short HOLD
    assert seq[:3] == [WSP_DUMP, WSP_HOLD, WSP_REAPPLY] and seq[-1] == WSP_IDLE
    dump = log[:, 0] == WSP_DUMP
    assert np.all(log[dump, 2] == 2) and np.all(log[dump, 1] == 0)
    hold = log[:, 0] == WSP_HOLD
    assert np.all(log[hold, 1] == 0)
    # re-apply: inlet pulses of reapply_pulse every reapply_period
    re = np.flatnonzero(log[:, 0] == WSP_REAPPLY)
    inlet = log[re, 1]
    pulse_k = round(w.reapply_pulse_s / DT)
    period_k = round(w.reapply_period_s / DT)
    expected = (np.arange(len(re)) % period_k < pulse_k).astype(float)
    assert len(re) > period_k and np.array_equal(inlet, expected)
    # after re-apply the normal controller restores the target, without overshooting it
    eps = control_params.valves.error_band_kpa * 1e3
    assert abs(b.bc - target) < 2 * eps and log[:, 3].max() <= target + eps


def test_safety_timer_gives_authority_back(packed, inputs, control_params):
    timer = control_params.wsp.safety_timer_s
    p = packed()
    b = Bogie(p, inputs)
    v = b.roll(kmh_to_m_s(70.0), 2.0)
    start = len(b.log)
    t = 0.0
    while t < timer + 2.0:  # axle 0 locked (sensor reads 0): a slide that never recovers
        b.cycle(v, 0.0)
        v -= A_TRAIN * DT
        t += DT
    log = np.array(b.log[start:])
    states = log[:, 0]
    first_dump = np.argmax(states == WSP_DUMP)
    first_timeout = np.argmax(states == WSP_TIMEOUT)
    assert first_dump <= 1 and first_timeout > 0
    assert (first_timeout - first_dump) * DT == pytest.approx(timer, abs=2 * DT)
    assert np.all(states[first_timeout:] == WSP_TIMEOUT)
    assert np.all(log[first_timeout:, 5].astype(int) & FAULT_WSP_TIMEOUT)
    # authority released: the exhaust shuts and the normal controller refills to its target
    after = log[first_timeout + 1 :]
    assert after[0, 2] == 0.0 and after[0, 1] == 1.0
    eps = control_params.valves.error_band_kpa * 1e3
    assert abs(after[-1, 3] - after[-1, 4]) <= eps and after[:, 3].max() <= after[-1, 4] + eps
    # the axle turns again: WSP re-arms
    assert b.cycle(v, v) == WSP_IDLE


def test_inactive_below_minimum_speed_and_without_brake_demand(packed, inputs, control_params):
    v_min = kmh_to_m_s(control_params.wsp.min_speed_kmh)
    b = Bogie(packed(), inputs)
    b.roll(v_min * 0.9, 1.5)
    for _ in range(50):
        assert b.cycle(v_min * 0.9, 0.0) == WSP_IDLE  # locked axle, but slower than v_min
    b2 = Bogie(packed(), inputs)
    b2.u[U_MODE] = MODE_RELEASE
    for _ in range(50):
        assert b2.cycle(10.0, 0.0) == WSP_IDLE
    # a slide that lasts down through v_min ends WSP there
    b3 = Bogie(packed(), inputs)
    v = b3.roll(v_min + 1.5, 1.0)
    states = []
    while v > 0.2:
        states.append((v, b3.cycle(v, 0.0)))
        v -= A_TRAIN * DT
    assert any(st == WSP_DUMP for vv, st in states if vv > v_min)
    assert all(st == WSP_IDLE for vv, st in states if vv < v_min - A_TRAIN * DT)


def test_missing_speed_signal_is_flagged_and_not_taken_for_a_slide(packed, inputs):
    b = Bogie(packed(), inputs)
    v = b.roll(kmh_to_m_s(50.0), 1.5)
    for _ in range(50):
        assert b.cycle(v, float("nan")) == WSP_IDLE
        assert int(b.y[Y_FAULTS]) & FAULT_SPEED_SIGNAL
        v -= A_TRAIN * DT
    assert b.cycle(v, v) == WSP_IDLE and int(b.y[Y_FAULTS]) & FAULT_SPEED_SIGNAL == 0
