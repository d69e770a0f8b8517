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
from hilbench.system import gain_ratios, load_system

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


def test_calibration_check_pure_air_reproduces_the_field_stop(sessions):
    """CALIBRATION CHECK, not a validation: 43 km/h pure air at B7, AW0: 111 m, 0.64 m/s²
    (v0²/2s), trailer BC ≈ 300 kPa(g) — each within 5 %.  The sheet's i_r·η_r was fitted to the
    pressure and the plant's μ level to the distance (scripts/calibrate_field_stop.py)."""
    summary, sig = sessions["pure_air_43kmh"]
    assert summary["stopped"]
    assert summary["stopping_distance_m"] == pytest.approx(111.0, rel=0.05)
    assert summary["mean_deceleration_m_s2"] == pytest.approx(0.64, rel=0.05)
    win = _steady(sig, summary, 4.0, 1.0)
    plateau = np.median(np.r_[sig["bc_pressure_kpa_3"][win], sig["bc_pressure_kpa_4"][win]])
    assert plateau == pytest.approx(300.0, rel=0.05)


def _sheet_pressure_kpa_g(demand_m_s2: float, speed_kmh: float) -> float:
    """Hand inversion of §1.6 with the trailer's sheet (physics.md §3.6): the pressure the BCU
    commands for its own load-weighed AW0 demand (1+ρ)·m·a/2 at ``speed_kmh``."""
    system = load_system(ROOT / "configs" / "vehicle.yaml")
    t = system.control.bcu_sheet.car_types["T"]
    r = t.rigging
    f = (1 + system.control.load.rotating_mass_factor_trailer) * t.mass_aw0_kg * demand_m_s2 / 2
    mu = r.shoe_mu + r.shoe_mu_slope_per_kmh * (speed_kmh - r.shoe_mu_speed_kmh)
    gain = 2 * r.units_per_wheelset * mu * r.lever_ratio_efficiency * r.brake_radius_m / r.wheel_radius_m
    return (f / gain + r.return_spring_n) / r.piston_area_m2 / 1e3


def test_pure_air_never_uses_the_electric_brake(sessions):
    for name in ("pure_air_43kmh", "emergency_80kmh", "wsp_low_adhesion_60kmh"):
        _, sig = sessions[name]
        for k in (1, 2, 3):
            assert np.all(sig[f"ebrake_demand_kn_{k}"] == 0.0), name
            assert np.all(sig[f"ebrake_force_kn_{k}"] == 0.0), name


def test_blended_trailer_rises_when_the_electric_brake_fades(sessions):
    """Trailer-first partial cover at B7: ≈ 160 kPa(g) at speed (the blending's cover fraction
    was fitted to it: a calibration check), and after the fade the trailer's own full-service
    pressure from its sheet (hand inversion; the record says ≈ 320, README Calibration)."""
    summary, sig = sessions["ep_compound_45kmh"]
    v_kmh = sig["speed_m_s"] * 3.6
    win = _steady(sig, summary, 4.0, 0.0)
    at_speed = win & (v_kmh > 15.0) & (v_kmh < 35.0)
    faded = win & (v_kmh < 2.5) & (v_kmh > 0.3)
    trailer = (sig["bc_pressure_kpa_3"] + sig["bc_pressure_kpa_4"]) / 2
    assert np.median(trailer[at_speed]) == pytest.approx(160.0, rel=0.10)
    assert np.median(trailer[faded]) == pytest.approx(_sheet_pressure_kpa_g(1.0, np.median(v_kmh[faded])), rel=0.05)
    # the motor cars brake electrically at speed, and their electric force is gone after the fade
    assert np.median(sig["ebrake_force_kn_1"][at_speed]) > 20.0
    assert np.all(sig["ebrake_force_kn_1"][faded] < 1.0)
    assert np.all(sig["ebrake_force_kn_2"] == 0.0)  # the trailer has no electric brake


def test_blended_stop_is_shorter_than_pure_air_at_the_same_step(sessions, tmp_path):
    """Same B7 in pure air: the BCUs command the same forces, but the air brake under-delivers
    (plant gain < sheet gain) while the force-controlled electric brake delivers its share, so
    the blended stop is the shorter one (issue 10; quantified in test_bcu_sheet.py)."""
    system = load_system(ROOT / "configs" / "vehicle.yaml")
    assert all(r < 0.95 for r, *_ in gain_ratios(system))  # the calibrated plant under-delivers
    sc = load_scenario(SCEN / "ep_compound_45kmh.yaml")
    pure = dataclasses.replace(sc, brake=dataclasses.replace(sc.brake, blending="pure_air"))
    s_pure = run_loaded(pure, tmp_path / "pure")
    s_blend = sessions["ep_compound_45kmh"][0]
    assert s_blend["stopping_distance_m"] < 0.97 * s_pure["stopping_distance_m"]


def test_emergency_is_not_jerk_limited_and_reaches_its_pressure_quickly(sessions):
    summary, sig = sessions["emergency_80kmh"]
    t = sig["time_s"] - summary["brake_initiation_time_s"]
    target = sig["bc_target_kpa_3"]
    # the target jumps to its final value within two controller cycles (no 0.75 m/s³ ramp)
    final = np.max(target)
    assert final > 300.0
    assert np.min(t[target >= 0.99 * final]) <= 0.02 + 1e-9
    assert summary["stopped"]


def test_emergency_expectation_from_the_calibrated_chain(sessions):
    """AW3 emergency from 80 km/h, re-derived by hand from the calibrated chain: every target at
    the 450 kPa(g) cap, rail force Σ G_plant(v)·[(p − p_a)·A_p − F_rs] + Davis R(v) on
    Σ(m + 4·J_eff/Rw²), stopping distance v0·t_e + ∫ v/a(v) dv.  The 1.2 m/s² class is not
    reached: a finding about the chain, reported as FAIL (README Calibration)."""
    summary, sig = sessions["emergency_80kmh"]
    system = load_system(ROOT / "configs" / "vehicle.yaml")
    train = system.train
    cap_pa = system.control.pressure.bc_max_kpa_g * 1e3
    assert np.max(sig["bc_target_kpa_3"]) == pytest.approx(cap_pa / 1e3, rel=1e-6)  # clamped

    def brake_n(v_kmh: float) -> float:
        f = 0.0
        for k in range(3):
            br, rw = train.car(k).brake, train.car(k).bogie.wheel_radius_m
            mu = br.friction_level * np.interp(v_kmh, br.friction_speed_kmh, br.friction_coefficient)
            rbr = br.friction_radius_m or rw
            net = cap_pa * br.bc_piston_area_m2 - br.return_spring_force_n
            f += 2 * 2 * br.units_per_wheelset * mu * br.lever_ratio * br.lever_efficiency * net * rbr / rw
        return f

    m_eff = 0.0
    for k in range(3):
        car, bg = train.car(k), train.car(k).bogie
        j = bg.wheelset_spin_inertia_kg_m2 + (
            car.drive.gear_ratio**2 * car.drive.rotor_inertia_kg_m2 if car.motored else 0.0
        )
        m_eff += car.body.aw3.mass_kg + 2 * bg.frame_mass_kg + 4 * bg.wheelset_mass_kg + 4 * j / bg.wheel_radius_m**2
    r = train.resistance
    v0 = summary["initial_speed_m_s"] if "initial_speed_m_s" in summary else 80 / 3.6
    vs = np.linspace(1e-3, v0, 2000)
    inv_a = [m_eff / (brake_n(v * 3.6) + r.davis_a_n + r.davis_b_n_s_m * v + r.davis_c_n_s2_m2 * v * v) for v in vs]
    s_hand = v0 * summary["equivalent_response_time_s"] + np.trapezoid(vs * np.array(inv_a), vs)
    assert summary["stopping_distance_m"] == pytest.approx(s_hand, rel=0.03)
    assert summary["mean_deceleration_m_s2"] < 0.95 * 1.2  # the emergency class is not met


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
