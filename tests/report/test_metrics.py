"""Each metric on synthetic signals with a closed-form answer."""

from __future__ import annotations

import numpy as np
import pytest

from hilbench.report import metrics as M
from hilbench.report.metrics import METRICS, evaluate
from hilbench.report.recording import EvalSettings, MetricUnavailable, Recording
from hilbench.report.session import Signals
from hilbench.report.signal_ops import crossing_time, moving_average, settled_segment, true_runs
from tests.report.synth import DT, Stop

T = np.round(np.arange(0.0, 20.0 + DT / 2, DT), 10)


def rec_of(stop: Stop, settings: EvalSettings | None = None, **extra_cols: np.ndarray) -> Recording:
    cols = stop.columns()
    cols.update(extra_cols)
    return Recording(Signals(cols), stop.summary(), None, settings)


def values(rec: Recording, *names: str) -> dict[str, float | None]:
    return {mv.name: mv.value for mv in evaluate(rec, list(names))}


# ---- primitives -------------------------------------------------------------------------------
def test_linear_ramp_has_known_t10_t90() -> None:
    # 0 until 1.0 s, ramp to 400 kPa by 3.0 s: t10 = 1.2 s, t90 = 2.8 s.
    p = np.clip((T - 1.0) / 2.0, 0.0, 1.0) * 400.0
    rt = M.response_times(T, p, 0.5, band=10.0, depart=20.0)
    assert rt is not None
    assert rt.final == pytest.approx(400.0)
    assert rt.t10_s == pytest.approx(1.2, abs=1e-9)
    assert rt.t90_s == pytest.approx(2.8, abs=1e-9)
    assert rt.delay_s == pytest.approx(0.7, abs=1e-9)
    assert rt.build_up_s == pytest.approx(1.6, abs=1e-9)
    assert M.equivalent_response_time_s(rt.delay_s, rt.build_up_s) == pytest.approx(0.7 + 0.8)


def test_crossing_time_interpolates_and_reports_absence() -> None:
    x = 2.0 * T
    assert crossing_time(T, x, 3.0, 0.0) == pytest.approx(1.5)
    assert crossing_time(T, x, 3.0, 0.0, rising=False) == 0.0  # already below at t_from
    assert np.isnan(crossing_time(T, x, 100.0, 0.0))


def test_moving_average_keeps_lines_straight_and_kills_ripple() -> None:
    line = 3.0 * T + 1.0
    sm = moving_average(T, line, 0.2)
    assert np.allclose(sm[20:-20], line[20:-20])
    ripple = np.sin(2 * np.pi * T / 0.1)  # period 0.1 s = 10 samples; an 11-sample window leaves 1/11
    assert np.max(np.abs(moving_average(T, ripple, 0.1)[20:-20])) < 0.1


def test_settled_segment_skips_resting_level_and_ramp() -> None:
    p = np.clip((T - 2.0) / 1.0, 0.0, 1.0) * 300.0
    seg = settled_segment(T, p, 1.0, band=10.0, depart=20.0)
    assert seg is not None and seg.level == pytest.approx(300.0)
    assert 2.8 <= T[seg.i_start] <= 3.0 and seg.i_end == len(T)
    assert settled_segment(T, np.sin(T * 7.0) * 100.0, 0.0, band=10.0) is None


def test_true_runs() -> None:
    f = np.array([0, 1, 1, 0, 0, 1, 0, 1, 1, 1], dtype=float)
    assert true_runs(f) == [(1, 3), (5, 6), (7, 10)]


# ---- stop: distance, deceleration, response --------------------------------------------------------
def test_constant_deceleration_gives_v0_squared_over_2a() -> None:
    # Constant deceleration from t0 (no dead time; a one-sample ramp): s = v0²/(2a), plus
    # what the 10 ms ramp adds, v0·tr/2 − a·tr²/24.
    stop = Stop(v0=15.0, ta=0.0, tr=DT, a_f=1.25)
    v = values(rec_of(stop), "stopping_distance_m", "mean_deceleration_m_s2", "stopping_time_s", "initial_speed_m_s")
    s_exact = 15.0**2 / (2 * 1.25) + 15.0 * DT / 2 - 1.25 * DT**2 / 24
    # distance is interpolated linearly within the last 10 ms: error ≤ a·dt²/8 = 1.6e-5 m
    assert v["stopping_distance_m"] == pytest.approx(s_exact, abs=2e-5)
    assert v["mean_deceleration_m_s2"] == pytest.approx(15.0**2 / (2 * s_exact), rel=1e-6)
    assert v["mean_deceleration_m_s2"] == pytest.approx(1.25, rel=1e-3)
    # standstill = where the speed reaches 0: exact for a linear speed fall
    assert v["stopping_time_s"] == pytest.approx(15.0 / 1.25 + DT / 2, abs=1e-6)
    assert v["initial_speed_m_s"] == pytest.approx(15.0)


def test_dead_time_and_ramp_give_known_distance_and_response_time() -> None:
    stop = Stop(v0=22.0, ta=0.4, tr=1.5, a_f=0.9)
    v = values(
        rec_of(stop),
        "stopping_distance_m",
        "equivalent_response_time_s",
        "equivalent_deceleration_m_s2",
        "brake_initiation_time_s",
    )
    # closed form: s = v0·ta + v0·tr − a·tr²/6 + (v0 − a·tr/2)²/(2a)
    s = 22.0 * 0.4 + 22.0 * 1.5 - 0.9 * 1.5**2 / 6 + (22.0 - 0.45 * 1.5) ** 2 / 1.8
    assert v["stopping_distance_m"] == pytest.approx(s, abs=1e-3)
    assert v["brake_initiation_time_s"] == pytest.approx(stop.t0)
    # t_a = ta + 0.1 tr, t_b = 0.8 tr  =>  t_e = ta + tr/2
    assert v["equivalent_response_time_s"] == pytest.approx(0.4 + 0.75, abs=2e-3)
    # s = v0·t_e + v0²/(2 a_e) with the ramp's −a·tr²/24 folded into a_e
    a_e = 22.0**2 / (2 * (s - 22.0 * 1.15))
    assert v["equivalent_deceleration_m_s2"] == pytest.approx(a_e, rel=2e-3)


def test_corrected_distance_matches_a_stop_run_from_the_nominal_speed() -> None:
    ta, tr, a = 0.3, 1.2, 1.0
    v_nom = 22.2
    measured = Stop(v0=20.0, ta=ta, tr=tr, a_f=a)
    nominal = Stop(v0=v_nom, ta=ta, tr=tr, a_f=a)
    got = values(rec_of(measured, EvalSettings(nominal_initial_speed_m_s=v_nom)), "corrected_stopping_distance_m")
    # The mean-value correction is exact but for the ramp term a·tr²/24·((v_nom/v0)² − 1).
    bound = a * tr**2 / 24 * ((v_nom / 20.0) ** 2 - 1) + 2e-3
    assert got["corrected_stopping_distance_m"] == pytest.approx(nominal.stopping_distance, abs=bound)
    # and the formula itself, by hand
    assert M.corrected_stopping_distance_m(100.0, 10.0, 20.0, 1.0) == pytest.approx(20.0 + 90.0 * 4.0)
    with pytest.raises(MetricUnavailable):
        M.corrected_stopping_distance_m(5.0, 10.0, 20.0, 1.0)


def test_corrected_distance_needs_a_nominal_speed() -> None:
    mv = evaluate(rec_of(Stop()), ["corrected_stopping_distance_m"])[0]
    assert mv.value is None and "nominal initial speed" in mv.reason


def test_jerk_of_a_deceleration_ramp_is_its_slope() -> None:
    stop = Stop(a_f=1.2, tr=1.6)
    v = values(rec_of(stop), "max_jerk_m_s3", "peak_deceleration_m_s2")
    assert v["max_jerk_m_s3"] == pytest.approx(1.2 / 1.6, rel=1e-6)
    assert v["peak_deceleration_m_s2"] == pytest.approx(1.2, rel=1e-6)


def test_jerk_excludes_the_stopping_jolt() -> None:
    # decel drops 1.0 → 0 at standstill: a 0.5 s window over it would read 2 m/s³.
    d = np.where(T < 10.0, 1.0, 0.0)
    v = np.maximum(0.0, 10.0 - T)  # standstill at 10 s
    assert M.peak_jerk_m_s3(T, d, 0.0, 9.5) == pytest.approx(0.0)
    assert M.peak_jerk_m_s3(T, d, 0.0, 15.0) == pytest.approx(2.0)
    # the evaluation ends where the speed falls below JERK_END_SPEED_M_S: v = 10 − t there
    t_end = crossing_time(T, v, M.JERK_END_SPEED_M_S, 0.0, rising=False)
    assert t_end == pytest.approx(10.0 - M.JERK_END_SPEED_M_S, abs=T[1] - T[0])
    assert M.peak_jerk_m_s3(T, d, 0.0, t_end) == pytest.approx(0.0)


# ---- brake cylinder per bogie ----------------------------------------------------------------------
def test_bc_delay_and_build_up_per_bogie() -> None:
    stop = Stop()
    got = values(rec_of(stop), "bc_delay_time_s", "bc_build_up_time_s", "bc_final_pressure_kpa")
    for b in range(6):
        assert got[f"bc_delay_time_s_{b + 1}"] == pytest.approx(stop.delays[b] + 0.1 * stop.ramps[b], abs=1e-9)
        assert got[f"bc_build_up_time_s_{b + 1}"] == pytest.approx(0.8 * stop.ramps[b], abs=1e-9)
        assert got[f"bc_final_pressure_kpa_{b + 1}"] == pytest.approx(stop.p_final[b], abs=0.1)


def test_bc_setpoint_error_ripple_and_release() -> None:
    stop = Stop(ripple_kpa=6.0, release_after_stop_s=2.0, fall_s=1.5)
    got = values(rec_of(stop), "bc_setpoint_error_kpa", "bc_ripple_kpa", "bc_release_time_s", "bc_overshoot_pct")
    # mean of the sampled ripple (period 8 samples) over a 100-sample window: whole periods
    # cancel, the ≤ 4 samples left sum to at most 1 + √2 amplitudes
    ripple_mean = 6.0 * (1.0 + 2.0**0.5) / 100
    for b in range(6):
        assert got[f"bc_setpoint_error_kpa_{b + 1}"] == pytest.approx(-stop.target_offset[b], abs=ripple_mean + 1e-9)
        assert got[f"bc_ripple_kpa_{b + 1}"] == pytest.approx(12.0, abs=1e-6)  # sampled at its peaks
        # the fall starts from the ripple's value at the command: 90 % → 10 % of a line = 0.8·fall
        assert got[f"bc_release_time_s_{b + 1}"] == pytest.approx(0.8 * 1.5, abs=2e-3)
        # the target steps 0 → p_f + offset at t0; the BC's ripple peaks at p_f + 6 within 2 s
        target = stop.p_final[b] + stop.target_offset[b]
        expected = 100.0 * max(0.0, 6.0 - stop.target_offset[b]) / target
        assert got[f"bc_overshoot_pct_{b + 1}"] == pytest.approx(expected, abs=1e-6)


def test_bc_overshoot_percent() -> None:
    stop = Stop()
    cols = stop.columns()
    # bogie 1: ramp 0→330 kPa over 1 s, back to 300 over 0.3 s, then flat: overshoot 30/300 = 10 %
    start = stop.t0 + 0.2
    t = cols["time_s"]
    p = np.interp(t, [0, start, start + 1.0, start + 1.3, 1e3], [0, 0, 330.0, 300.0, 300.0])
    target = np.where(t >= stop.t0, 300.0, 0.0)
    rec = Recording(Signals({**cols, "bc_pressure_kpa_1": p, "bc_target_kpa_1": target}), stop.summary())
    got = values(rec, "bc_overshoot_pct")
    assert got["bc_overshoot_pct_1"] == pytest.approx(10.0, abs=1e-6)


def test_bogie_without_application_is_reported_per_bogie() -> None:
    stop = Stop()
    cols = stop.columns()
    cols["bc_pressure_kpa_4"] = np.full_like(cols["time_s"], 5.0)  # motor bogie left to the e-brake
    res = evaluate(Recording(Signals(cols), stop.summary()), ["bc_delay_time_s"])
    by = {mv.name: mv for mv in res}
    assert by["bc_delay_time_s_4"].value is None and "bogie 4" in by["bc_delay_time_s_4"].reason
    assert by["bc_delay_time_s_3"].value is not None


def test_release_needs_a_release_command() -> None:
    mv = evaluate(rec_of(Stop()), ["bc_release_time_s"])[0]
    assert mv.value is None and "not released" in mv.reason


# ---- blending -------------------------------------------------------------------------------------
def _blended(decel: np.ndarray, e_kn: np.ndarray, v: np.ndarray) -> Recording:
    n = len(T)
    cols = {
        "time_s": T,
        "speed_m_s": v,
        "distance_m": np.cumsum(v) * DT,
        "accel_m_s2": -decel,
        "brake_demand_m_s2": np.where(T >= 1.0, 1.0, 0.0),
        "ebrake_force_kn_1": e_kn / 2,
        "ebrake_force_kn_2": np.zeros(n),
        "ebrake_force_kn_3": e_kn / 2,
    }
    return Recording(Signals(cols), {"mode": "service"})


def test_blending_shortfall_through_fade_out() -> None:
    # e-brake 120 kN fades linearly to 0 between 10 and 12 s; the deceleration sags by a
    # triangle of depth 0.25 m/s² centred at 11 s (late air pre-fill): shortfall 25 %.
    e = np.interp(T, [0, 10, 12, 30], [120.0, 120.0, 0.0, 0.0])
    d = np.where(T >= 1.0, 1.0, 0.0) - np.interp(T, [0, 10, 11, 12, 30], [0, 0, 0.25, 0, 0])
    v = np.maximum(0.0, 16.0 - np.maximum(T - 1.0, 0.0))  # standstill at 17 s
    t_fs, t_fe = M.fade_window_s(T, e * 1e3, 1.0, 17.0)
    # fade-out runs from the last 90 % point (10.2 s) to the first 10 % point (11.8 s)
    assert t_fs == pytest.approx(10.2, abs=1e-9) and t_fe == pytest.approx(11.8, abs=1e-9)
    assert M.max_shortfall_pct(T, d, np.ones_like(T), 9.5, 13.0) == pytest.approx(25.0, abs=1e-9)
    # through the registry the deceleration is smoothed over 0.2 s, which blunts the triangle tip
    got = values(_blended(d, e, v), "blending_max_shortfall_pct")["blending_max_shortfall_pct"]
    assert got == pytest.approx(25.0 - 0.25 * 100 * 0.05, abs=0.3)


def test_step_in_electric_force_has_known_substitution_time() -> None:
    # e-brake lost at 5 s; deceleration falls 1.0 → 0.4 and the air brake restores it linearly
    # to 1.0 by 6 s: back at 90 % of demand at 5 + (0.9 − 0.4)/0.6 s.
    e = np.where(T < 5.0, 120.0, 0.0)
    d = np.where(T >= 1.0, 1.0, 0.0) - np.interp(T, [0, 4.999999, 5.0, 6.0, 30], [0, 0, 0.6, 0, 0])
    expected = 0.5 / 0.6
    t_step = M.electric_step_time_s(T, e * 1e3, 1.0, 15.0)
    assert t_step == pytest.approx(5.0, abs=DT)
    assert M.substitution_time_s(T, d, np.ones_like(T), 5.0) == pytest.approx(expected, abs=1e-6)
    v = np.maximum(0.0, 16.0 - np.maximum(T - 1.0, 0.0))
    got = values(_blended(d, e, v), "friction_substitution_time_s")["friction_substitution_time_s"]
    assert got == pytest.approx(expected, abs=DT)  # the step instant is resolved to one sample


def test_no_dip_means_zero_substitution_time_and_fade_is_not_a_step() -> None:
    d = np.ones_like(T)
    assert M.substitution_time_s(T, d, np.ones_like(T), 5.0) == 0.0
    fade = np.interp(T, [0, 10, 12, 30], [120e3, 120e3, 0.0, 0.0])  # 25 % per 0.5 s < 40 %
    assert np.isnan(M.electric_step_time_s(T, fade, 1.0, 17.0))


# ---- WSP ------------------------------------------------------------------------------------------
def test_wsp_events_dumps_and_distance_penalty() -> None:
    stop = Stop()
    cols = stop.columns()
    t = cols["time_s"]
    wsp = ((t > 5.0) & (t <= 6.0)) | ((t > 8.0) & (t <= 8.5))
    exhaust = ((t > 5.0) & (t <= 5.3)) | ((t > 5.6) & (t <= 5.8)) | ((t > 8.0) & (t <= 8.1))
    cols["wsp_active_2"] = wsp.astype(float)
    cols["exhaust_valve_2"] = exhaust.astype(float)
    cols["wheel_slip_3"] = np.where(wsp, 0.12, 0.0)
    ref = stop.stopping_distance / 1.1  # this stop is 10 % longer than the reference
    rec = Recording(Signals(cols), stop.summary(), None, EvalSettings(reference_stopping_distance_m=ref))
    got = values(
        rec,
        "wsp_event_count",
        "wsp_active_time_s",
        "wsp_dump_count",
        "wsp_max_dump_time_s",
        "max_wheel_slip",
        "wsp_distance_penalty_pct",
        "wsp_distance_penalty_m",
    )
    assert got["wsp_event_count"] == 2
    assert got["wsp_active_time_s"] == pytest.approx(1.5, abs=1e-9)
    assert got["wsp_dump_count"] == 3
    assert got["wsp_max_dump_time_s"] == pytest.approx(0.3, abs=1e-9)
    assert got["max_wheel_slip"] == pytest.approx(0.12)
    assert got["wsp_distance_penalty_pct"] == pytest.approx(10.0, abs=1e-3)
    assert got["wsp_distance_penalty_m"] == pytest.approx(stop.stopping_distance - ref, abs=1e-3)


# ---- registry ------------------------------------------------------------------------------------
def test_every_metric_has_unit_and_doc_and_never_raises_on_empty_recording() -> None:
    for name, (fn, unit, doc) in METRICS.items():
        assert callable(fn) and unit and len(doc) > 10, name
    res = evaluate(Recording(None, {}))
    assert len(res) == len(METRICS)
    assert all(mv.value is None and mv.reason for mv in res)


def test_missing_column_is_named_in_the_reason() -> None:
    cols = Stop().columns()
    del cols["distance_m"]
    mv = evaluate(Recording(Signals(cols), {}), ["stopping_distance_m"])[0]
    assert mv.value is None and "distance_m" in mv.reason


def test_speed_derived_deceleration_when_accel_not_recorded() -> None:
    stop = Stop(tr=1.6)
    cols = stop.columns()
    del cols["accel_m_s2"]
    got = values(Recording(Signals(cols), stop.summary()), "equivalent_response_time_s")
    assert got["equivalent_response_time_s"] == pytest.approx(stop.t_e, abs=0.02)
