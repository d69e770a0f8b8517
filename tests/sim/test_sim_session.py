"""hilbench sim session folders: summary.json consistent with signals.csv, partial runs still written."""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import json

import numpy as np
import pytest

from hilbench.paths import SCENARIO_DIR
from hilbench.sim import session
from hilbench.sim.model_only import ModelOnlyRun
from hilbench.sim.scenario import PressureProfile, load_scenario

REQUIRED = [
    "time_s",
    "speed_m_s",
    "distance_m",
    "accel_m_s2",
    *[f"bc_pressure_kpa_{b}" for b in range(1, 7)],
    *[f"ebrake_force_kn_{k}" for k in range(1, 4)],
    *[f"axle_load_kn_{a}" for a in range(1, 13)],
    *[f"wheel_slip_{a}" for a in range(1, 13)],
]
SUMMARY_KEYS = [
    "initial_speed_m_s",
    "stopping_distance_m",
    "stopping_time_s",
    "mean_deceleration_m_s2",
    "equivalent_response_time_s",
    "max_jerk_m_s3",
    "brake_initiation_time_s",
    "load_case",
    "mode",
    "config_hash",
    "hilbench_version",
    "scenario",
]


def read_session(out):
    summary = json.loads((out / "summary.json").read_text())
    with open(out / "signals.csv", newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    data = np.array(rows[1:], dtype=float)
    return summary, {n: data[:, i] for i, n in enumerate(header)}, header


def integral_of_speed(sig, t0, t1):
    t, v = sig["time_s"], sig["speed_m_s"]
    grid = np.concatenate(([t0], t[(t > t0) & (t < t1)], [t1]))
    return np.trapezoid(np.interp(grid, t, v), grid)


def check_consistency(summary, sig):
    v0, s = summary["initial_speed_m_s"], summary["stopping_distance_m"]
    t0 = summary["brake_initiation_time_s"]
    assert summary["mean_deceleration_m_s2"] == pytest.approx(v0 * v0 / (2 * s), rel=1e-12)
    assert np.interp(t0, sig["time_s"], sig["speed_m_s"]) == pytest.approx(v0, rel=1e-3)
    t_stop = t0 + summary["stopping_time_s"]
    assert sig["time_s"][-1] == pytest.approx(t_stop, abs=1e-6)
    assert sig["speed_m_s"][-1] == pytest.approx(0.0, abs=0.01)
    assert integral_of_speed(sig, t0, t_stop) == pytest.approx(s, rel=0.005)


def test_constant_deceleration_session(tmp_path):
    summary = session.run_scenario(SCENARIO_DIR / "axle_load_80kmh.yaml", tmp_path)
    on_disk, sig, header = read_session(tmp_path)
    assert on_disk == json.loads(json.dumps(summary))
    for key in SUMMARY_KEYS:
        assert key in on_disk
    assert on_disk["stopped"] and on_disk["complete"] and on_disk["mode"] == "model_only"
    for name in REQUIRED:
        assert name in header
    check_consistency(on_disk, sig)
    assert on_disk["mean_deceleration_m_s2"] == pytest.approx(1.0, rel=0.01)  # a step to 1 m/s², no delay
    dt = np.diff(sig["time_s"])
    assert np.allclose(dt[:-1], 0.01, atol=1e-9)  # one row per 10 ms (+ the standstill row)
    text = (tmp_path / "config.resolved.yaml").read_text()
    body = text.split("\n", 1)[1]
    assert hashlib.sha256(body.encode()).hexdigest() == on_disk["config_hash"]


def test_pressure_profile_session_with_electric_brake(tmp_path):
    sc = load_scenario(SCENARIO_DIR / "axle_load_80kmh.yaml")
    prof = PressureProfile(
        time_s=(0.0, 1.0, 20.0),
        bc_pressure_kpa=((0.0,) * 6, (160.0,) * 6, (320.0,) * 6),
        ebrake_demand_kn=((0.0,) * 3, (40.0, 0.0, 40.0), (40.0, 0.0, 40.0)),
    )
    sc = dataclasses.replace(sc, name="profile", brake=prof, load_case="AW2")
    summary = session.run_loaded(sc, tmp_path)
    on_disk, sig, _ = read_session(tmp_path)
    assert on_disk["stopped"] and on_disk["brake_kind"] == "pressure_profile"
    check_consistency(on_disk, sig)
    # the profile is applied from initiation: 80 kPa at 0.5 s after it on every bogie
    i = int(np.argmin(np.abs(sig["time_s"] - (on_disk["brake_initiation_time_s"] + 0.5))))
    assert sig["bc_pressure_kpa_1"][i] == pytest.approx(80.0, abs=1.0)
    assert np.max(sig["ebrake_force_kn_1"]) > 30.0 and np.max(sig["ebrake_force_kn_2"]) == 0.0
    assert on_disk["equivalent_response_time_s"] > 0.3  # ramped air + lagged electric force
    assert summary["bc_build_up_time_s_1"] is not None


def test_interrupted_run_still_writes_a_complete_folder(tmp_path, monkeypatch):
    real_run = ModelOnlyRun.run

    def run_then_interrupt(self, stop=lambda: False):
        checks = iter([False])  # one chunk, then stop and raise as Ctrl-C would
        real_run(self, stop=lambda: next(checks, True))
        raise KeyboardInterrupt

    monkeypatch.setattr(ModelOnlyRun, "run", run_then_interrupt)
    with pytest.raises(KeyboardInterrupt):
        session.run_scenario(SCENARIO_DIR / "axle_load_80kmh.yaml", tmp_path)
    summary, sig, header = read_session(tmp_path)
    assert summary["complete"] is False and summary["error"].startswith("KeyboardInterrupt")
    assert summary["stopped"] is False and summary["stopping_distance_m"] is None
    assert len(sig["time_s"]) > 100 and header[0] == "time_s"
    assert (tmp_path / "config.resolved.yaml").stat().st_size > 0
