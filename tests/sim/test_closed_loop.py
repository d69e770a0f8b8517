"""Closed-loop virtual prototype (train + six EP brakes + six BCUs): calibration and behaviour.

Reference values are the reference train's field data (physics.md §5, [S1]) and the issue's
criteria, never this code's own output.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from hilbench.errors import ConfigError
from hilbench.sim.scenario import load_scenario
from hilbench.sim.session import run_loaded
from hilbench.system import load_system

ROOT = Path(__file__).resolve().parents[2]
SCEN = ROOT / "configs" / "scenarios"


def _signals(folder: Path) -> np.ndarray:
    return np.genfromtxt(folder / "signals.csv", delimiter=",", names=True)


@pytest.fixture(scope="module")
def sessions(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[dict, np.ndarray]]:
    out: dict[str, tuple[dict, np.ndarray]] = {}
    base = tmp_path_factory.mktemp("closed_loop")
    for name in ("pure_air_43kmh", "ep_compound_45kmh", "emergency_80kmh", "wsp_low_adhesion_60kmh"):
        sc = load_scenario(SCEN / f"{name}.yaml")
        summary = run_loaded(sc, base / name)
        out[name] = (summary, _signals(base / name))
    dry = dataclasses.replace(load_scenario(SCEN / "wsp_low_adhesion_60kmh.yaml"), adhesion="dry")
    out["wsp_dry"] = (run_loaded(dry, base / "wsp_dry"), _signals(base / "wsp_dry"))
    return out


def _steady(sig: np.ndarray, summary: dict, start_after_s: float, end_before_s: float) -> np.ndarray:
    t = sig["time_s"]
    t0 = summary["brake_initiation_time_s"]
    t_stop = t0 + summary["stopping_time_s"]
    return (t >= t0 + start_after_s) & (t <= t_stop - end_before_s)


def test_pure_air_reproduces_the_field_stop(sessions):
    """43 km/h pure air, AW0: 111 m, 0.64 m/s² (v0²/2s), trailer BC ≈ 300 kPa — each within 5 %."""
    summary, sig = sessions["pure_air_43kmh"]
    assert summary["stopped"]
    assert summary["stopping_distance_m"] == pytest.approx(111.0, rel=0.05)
    assert summary["mean_deceleration_m_s2"] == pytest.approx(0.64, rel=0.05)
    win = _steady(sig, summary, 4.0, 1.0)
    plateau = np.median(np.r_[sig["bc_pressure_kpa_3"][win], sig["bc_pressure_kpa_4"][win]])
    assert plateau == pytest.approx(300.0, rel=0.05)


def test_pure_air_never_uses_the_electric_brake(sessions):
    for name in ("pure_air_43kmh", "emergency_80kmh", "wsp_low_adhesion_60kmh"):
        _, sig = sessions[name]
        for k in (1, 2, 3):
            assert np.all(sig[f"ebrake_demand_kn_{k}"] == 0.0), name
            assert np.all(sig[f"ebrake_force_kn_{k}"] == 0.0), name


def test_blended_trailer_rises_when_the_electric_brake_fades(sessions):
    """Trailer-first partial cover: ≈160 kPa at speed, ≈320 kPa after the fade ([S1], §3.3)."""
    summary, sig = sessions["ep_compound_45kmh"]
    v_kmh = sig["speed_m_s"] * 3.6
    win = _steady(sig, summary, 4.0, 0.0)
    at_speed = win & (v_kmh > 15.0) & (v_kmh < 35.0)
    faded = win & (v_kmh < 2.5) & (v_kmh > 0.3)
    trailer = (sig["bc_pressure_kpa_3"] + sig["bc_pressure_kpa_4"]) / 2
    assert np.median(trailer[at_speed]) == pytest.approx(160.0, rel=0.25)
    assert np.median(trailer[faded]) == pytest.approx(320.0, rel=0.10)
    # the motor cars brake electrically at speed, and their electric force is gone after the fade
    assert np.median(sig["ebrake_force_kn_1"][at_speed]) > 20.0
    assert np.all(sig["ebrake_force_kn_1"][faded] < 1.0)
    assert np.all(sig["ebrake_force_kn_2"] == 0.0)  # the trailer has no electric brake


def test_blended_and_pure_air_stops_agree_at_the_same_level(sessions, tmp_path):
    """Same demand in pure air: the same deceleration target, so the stops agree within 5 %
    (the physical force through the fade is checked in test_blended_stop.py)."""
    sc = load_scenario(SCEN / "ep_compound_45kmh.yaml")
    pure = dataclasses.replace(sc, brake=dataclasses.replace(sc.brake, blending="pure_air"))
    s_pure = run_loaded(pure, tmp_path / "pure")
    s_blend = sessions["ep_compound_45kmh"][0]
    assert s_blend["stopping_distance_m"] == pytest.approx(s_pure["stopping_distance_m"], rel=0.05)


def test_emergency_is_not_jerk_limited_and_reaches_its_pressure_quickly(sessions):
    summary, sig = sessions["emergency_80kmh"]
    t = sig["time_s"] - summary["brake_initiation_time_s"]
    target = sig["bc_target_kpa_3"]
    # the target jumps to its final value within two controller cycles (no 0.75 m/s³ ramp)
    final = np.max(target)
    assert final > 300.0
    assert np.min(t[target >= 0.99 * final]) <= 0.02 + 1e-9
    assert summary["stopped"]


def _lock_durations(sig: np.ndarray, axle: int) -> list[float]:
    """Durations (s) an axle is locked (wheel speed < 10 % of train speed) while the train moves > 1 m/s."""
    t, v, w = sig["time_s"], sig["speed_m_s"], sig[f"axle_speed_m_s_{axle}"]
    locked = (v > 1.0) & (w < 0.1 * v)
    out, start = [], None
    for i, flag in enumerate(locked):
        if flag and start is None:
            start = t[i]
        elif not flag and start is not None:
            out.append(t[i] - start)
            start = None
    if start is not None:
        out.append(t[-1] - start)
    return out


def test_wsp_no_wheelset_stays_locked_longer_than_the_safety_timer(sessions):
    timer_s = load_system(ROOT / "configs" / "vehicle.yaml").control.wsp.safety_timer_s
    summary, sig = sessions["wsp_low_adhesion_60kmh"]
    assert summary["stopped"]
    assert any(np.any(sig[f"wsp_active_{b}"] > 0) for b in range(1, 7)), "WSP never acted on μ = 0.05"
    for axle in range(1, 13):
        assert max(_lock_durations(sig, axle), default=0.0) < timer_s, axle


def test_wsp_stop_is_longer_than_on_dry_rail(sessions):
    low, _ = sessions["wsp_low_adhesion_60kmh"]
    dry, dry_sig = sessions["wsp_dry"]
    assert low["stopping_distance_m"] > 1.3 * dry["stopping_distance_m"]
    assert not any(np.any(dry_sig[f"wsp_active_{b}"] > 0) for b in range(1, 7))


def test_summary_has_per_bogie_response_times(sessions):
    summary, _ = sessions["pure_air_43kmh"]
    for b in range(1, 7):
        assert summary[f"bc_delay_time_s_{b}"] > 0.0
        assert 0.0 < summary[f"bc_build_up_time_s_{b}"] < 5.0


def test_blending_refused_on_a_formation_without_a_motor_car(tmp_path):
    cfg = tmp_path / "trailers.yaml"
    cfg.write_text(f"extends: {ROOT / 'configs' / 'vehicle.yaml'}\ntrain:\n  formation: [T, T, T]\n")
    sc = dataclasses.replace(load_scenario(SCEN / "ep_compound_45kmh.yaml"), config=str(cfg))
    with pytest.raises(ConfigError, match=r"brake\.blending: 'ep_compound' needs a motor car.*T-T-T"):
        run_loaded(sc, tmp_path / "out")
    assert not (tmp_path / "out").exists()
