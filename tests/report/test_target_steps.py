"""BC setpoint error and overshoot against a changing target, on piecewise-linear profiles
whose answers follow from their construction (blended hand-over, WSP, ramps, small steps)."""

from __future__ import annotations

import numpy as np
import pytest

from hilbench.report import target_steps as ts
from hilbench.report.metrics import evaluate
from hilbench.report.recording import Recording
from hilbench.report.session import Signals
from hilbench.report.signal_ops import steady_runs
from tests.report.synth import DT


def grid(t_end: float) -> np.ndarray:
    return np.round(np.arange(0.0, t_end + DT / 2, DT), 10)


def pw(t: np.ndarray, *knots: tuple[float, float]) -> np.ndarray:
    """Piecewise-linear through (time, value) knots; a repeated time is a jump."""
    xs = np.array([k[0] for k in knots], dtype=float)
    ys = np.array([k[1] for k in knots], dtype=float)
    out = np.interp(t, xs, ys)
    for i in range(1, len(xs)):  # np.interp takes the later value at a repeated knot: make it right-continuous
        if xs[i] == xs[i - 1]:
            out[t >= xs[i] - 1e-9] = np.interp(t[t >= xs[i] - 1e-9], xs[i:], ys[i:])
    return out


def record(
    t: np.ndarray, bc: dict[int, np.ndarray], target: dict[int, np.ndarray], wsp: dict[int, np.ndarray] | None = None
) -> Recording:
    speed = np.maximum(0.0, 15.0 - np.maximum(t - 1.0, 0.0) * 0.5)
    cols = {
        "time_s": t,
        "speed_m_s": speed,
        "distance_m": np.cumsum(speed) * DT,
        "brake_demand_m_s2": np.where(t >= 1.0, 0.8, 0.0),
    }
    for b in bc:
        cols[f"bc_pressure_kpa_{b}"] = bc[b]
        cols[f"bc_target_kpa_{b}"] = target[b]
        cols[f"wsp_active_{b}"] = (wsp or {}).get(b, np.zeros_like(t))
    return Recording(Signals(cols), {"mode": "service, blended", "brake_initiation_time_s": 1.0})


def metric(rec: Recording, name: str) -> dict[int, tuple[float | None, str]]:
    return {mv.index: (mv.value, mv.reason) for mv in evaluate(rec, [name]) if mv.index is not None}


# ---- primitive ---------------------------------------------------------------------------------------
def test_steady_runs_cover_constants_chop_ramps_and_split_at_invalid_samples() -> None:
    x = np.r_[np.zeros(50), np.arange(1.0, 51.0), np.full(50, 50.0)]  # flat, ramp of 1/sample, flat
    runs = steady_runs(x, 5.0)
    assert runs[0] == (0, 55)  # the flat part plus the ramp's first 5 samples (spread ≤ 5)
    assert all(j - i == 6 for i, j in runs[1:-1])  # ramp: 6 samples span 5 units
    assert runs[-1][1] == 150 and sum(j - i for i, j in runs) == 150
    valid = np.ones(150, dtype=bool)
    valid[20:30] = False
    split = steady_runs(x, 5.0, valid)
    assert split[0] == (0, 20) and split[1][0] == 30
    assert all(not (i < 30 and j > 20) for i, j in split[1:])


# ---- blended stop: motor bogie release → pre-fill → full air near standstill --------------------------
def motor_bogie(t_end: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = grid(t_end)
    # target: a 0.3 s transient to 140 kPa before the electric brake takes over, released for 9 s,
    # pre-fill 30 kPa for 1.2 s, ramp to 350 kPa over 1.5 s as the electric brake fades, held.
    target = pw(
        t,
        (0, 0),
        (1.5, 0),
        (2.0, 140),
        (2.3, 140),
        (2.7, 0),
        (12.0, 0),
        (12.0, 30),
        (13.2, 30),
        (14.7, 350),
        (100, 350),
    )
    # BC: follows, but leads the final ramp and ends 35 kPa above the target, settles 4 kPa below.
    bc = pw(
        t,
        (0, 0),
        (1.6, 0),
        (2.1, 150),
        (2.9, 0),
        (12.0, 0),
        (12.1, 30),
        (13.2, 30),
        (14.7, 385),
        (15.2, 346),
        (100, 346),
    )
    return t, bc, target


def test_blended_motor_bogie_overshoot_is_relative_to_the_hand_over_step() -> None:
    t, bc, target = motor_bogie(18.0)
    steps, rejected = ts.target_steps(t, target)
    # only pre-fill 30 → 350 is a step ≥ 100 kPa between held levels (0 → 0 and 0 → 30 are not)
    assert [(s.l0, s.l1) for s in steps] == [(pytest.approx(30.0), pytest.approx(350.0))] and rejected == {}
    got = metric(record(t, {1: bc}, {1: target}), "bc_overshoot_pct")
    assert got[1][0] == pytest.approx(100.0 * 35.0 / 320.0, abs=1e-6)
    # setpoint: the 350 kPa level is held 3.3 s; its last second sits 4 kPa low.  The pre-fill
    # (1.2 s) is too short and the released level (< 20 kPa) is no setpoint.
    sp = metric(record(t, {1: bc}, {1: target}), "bc_setpoint_error_kpa")
    assert sp[1][0] == pytest.approx(-4.0, abs=1e-9)


def test_blended_motor_bogie_without_a_settled_window_is_skipped_with_the_reason() -> None:
    t, bc, target = motor_bogie(15.5)  # the record ends (standstill) 0.8 s after the target arrived
    rec = record(t, {1: bc}, {1: target})
    value, reason = metric(rec, "bc_setpoint_error_kpa")[1]
    assert value is None
    assert "bogie 1" in reason and "≥ 2 s" in reason and "longest: 1.2" in reason  # the 1.2 s pre-fill
    # the overshoot is still judged: the target held its new level while the BC went past it
    assert metric(rec, "bc_overshoot_pct")[1][0] == pytest.approx(100.0 * 35.0 / 320.0, abs=1e-6)


# ---- blended stop: trailer bogie, non-monotone hand-over then a step at the fade-out --------------------
def test_trailer_hand_over_is_no_step_and_setpoint_takes_the_worst_window() -> None:
    t = grid(18.0)
    target = pw(t, (0, 0), (1.5, 0), (2.5, 320), (2.7, 320), (4.0, 160), (12.0, 160), (12.0, 320), (100, 320))
    bc = pw(t, (0, 0), (1.6, 0), (2.7, 300), (4.2, 180), (5.0, 153), (12.0, 153), (12.7, 330), (13.2, 317), (100, 317))
    steps, rejected = ts.target_steps(t, target)
    # 0 → 160 passes through 320: rejected; 160 → 320 is the step
    assert [(round(s.l0), round(s.l1)) for s in steps] == [(160, 320)]
    assert rejected == {"target not monotone": 1}
    rec = record(t, {3: bc}, {3: target})
    # were the hand-over a step, its overshoot would read (300 − 160)/160 = 87.5 %
    assert metric(rec, "bc_overshoot_pct")[3][0] == pytest.approx(100.0 * 10.0 / 160.0, abs=1e-6)
    # windows: 160 held 8 s → 153 − 160 = −7; 320 held 5.5 s → 317 − 320 = −3; worst −7
    assert metric(rec, "bc_setpoint_error_kpa")[3][0] == pytest.approx(-7.0, abs=1e-9)
    sp = ts.setpoint_error(t, bc, target)
    assert sp is not None and sp.level_kpa == pytest.approx(160.0) and sp.t_to_s == pytest.approx(12.0, abs=DT)


# ---- ramps, small and falling steps --------------------------------------------------------------------
def test_bc_leading_a_ramp_but_short_of_the_target_is_no_overshoot() -> None:
    t = grid(8.0)
    target = pw(t, (0, 0), (2.0, 0), (3.5, 300), (100, 300))
    bc = pw(t, (0, 0), (2.0, 0), (3.0, 298), (100, 298))  # 100 kPa ahead of the ramp at 3.0 s
    assert metric(record(t, {2: bc}, {2: target}), "bc_overshoot_pct")[2][0] == 0.0


def test_falling_step_undershoot_counts_and_steps_below_100_kpa_are_ignored() -> None:
    t = grid(15.0)
    target = pw(t, (0, 300), (5.0, 300), (5.0, 150), (10.0, 150), (10.0, 210), (100, 210))
    bc = pw(t, (0, 300), (5.0, 300), (5.5, 140), (6.0, 150), (10.0, 150), (10.5, 230), (11.0, 210), (100, 210))
    # 300 → 150: 10 kPa below the new target = 6.67 % of the step; 150 → 210 (60 kPa, 20 kPa over)
    # is below the smallest step judged
    assert metric(record(t, {1: bc}, {1: target}), "bc_overshoot_pct")[1][0] == pytest.approx(
        100.0 * 10.0 / 150.0, abs=1e-6
    )
    value, reason = metric(record(t, {1: bc}, {1: target}), "bc_setpoint_error_kpa")[1]
    assert value == pytest.approx(0.0, abs=1e-9)


def test_no_step_at_all_is_skipped_with_the_reason() -> None:
    t = grid(10.0)
    target = np.full_like(t, 200.0)
    value, reason = metric(record(t, {4: target.copy()}, {4: target}), "bc_overshoot_pct")[4]
    assert value is None and "bogie 4" in reason and "no target step ≥ 100 kPa" in reason


# ---- WSP -------------------------------------------------------------------------------------------------
def test_setpoint_overshoot_and_response_ignore_a_bogie_while_its_wsp_is_active() -> None:
    t = grid(25.0)
    target = pw(t, (0, 0), (1.0, 0), (1.0, 400), (100, 400))
    # bogie 1: applies (20 kPa overshoot, settles 3 kPa low), WSP from 5 s to the end, BC dumped to 80
    wsp1 = (t >= 5.0).astype(float)
    bc1 = pw(t, (0, 0), (1.2, 0), (2.2, 420), (2.7, 397), (5.0, 397), (5.2, 80), (100, 80))
    # bogie 2: WSP from 1.8 s (during the build-up) to the end
    wsp2 = (t >= 1.8).astype(float)
    bc2 = pw(t, (0, 0), (1.2, 0), (1.8, 250), (2.0, 80), (100, 80))
    # bogie 3: WSP only during the first ramp; afterwards the BC holds the target exactly
    wsp3 = ((t >= 1.1) & (t < 1.4)).astype(float)
    bc3 = pw(t, (0, 0), (1.2, 0), (2.2, 450), (2.7, 400), (100, 400))
    rec = record(t, {1: bc1, 2: bc2, 3: bc3}, {1: target, 2: target, 3: target}, {1: wsp1, 2: wsp2, 3: wsp3})
    sp = metric(rec, "bc_setpoint_error_kpa")
    assert sp[1][0] == pytest.approx(-3.0, abs=1e-9)  # last WSP-free second [4, 5) s, not −320 kPa at the dump
    assert sp[2][0] is None and "WSP inactive" in sp[2][1]
    assert sp[3][0] == pytest.approx(0.0, abs=1e-9)
    ov = metric(rec, "bc_overshoot_pct")
    assert ov[1][0] == pytest.approx(100.0 * 20.0 / 400.0, abs=1e-6)
    assert ov[2][0] is None and "BC not within 10 kPa of the new target" in ov[2][1]  # WSP cut the transient
    assert ov[3][0] is None and "rejected: WSP active" in ov[3][1]  # the step's transition had WSP
    # response times: bogie 2's first plateau would be the WSP hold at 80 kPa
    delay = metric(rec, "bc_delay_time_s")
    assert delay[2][0] is None and "WSP active from 1.80 s" in delay[2][1]
    # bogie 1 settled (≥ 0.5 s plateau at 397 kPa) before its WSP: 10 % of 397 on a 420 kPa/s ramp
    # that starts 0.2 s after t0
    assert delay[1][0] == pytest.approx(0.2 + 39.7 / 420.0, abs=1e-6)
