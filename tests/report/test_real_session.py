"""Report on a real session folder written by ``hilbench sim`` (the shipped axle-load scenario)."""

from __future__ import annotations

import base64
import csv
import io
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest
import yaml

from hilbench.paths import SCENARIO_DIR
from hilbench.report.build import write_report
from tests.report.test_render import CHROMIUM, _chromium
from tests.report.test_report import PNG_SIGNATURE, parse

SCENARIO = SCENARIO_DIR / "axle_load_80kmh.yaml"


@pytest.fixture(scope="module")
def sim_session(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from hilbench.sim.session import run_scenario  # what `hilbench sim SCENARIO --out DIR` runs

    out = tmp_path_factory.mktemp("sim") / "session"
    run_scenario(SCENARIO, out)
    return out


def _signals(session: Path) -> dict[str, np.ndarray]:
    with open(session / "signals.csv", newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    data = np.array(rows[1:], dtype=np.float64)
    return {name: data[:, i] for i, name in enumerate(rows[0])}


def _first_crossing(t: np.ndarray, x: np.ndarray, level: float, t_from: float) -> float:
    """First time at or after ``t_from`` that ``x`` reaches ``level`` (rising), linearly interpolated."""
    i = int(np.flatnonzero((t >= t_from) & (x >= level))[0])
    return float(t[i - 1] + (level - x[i - 1]) / (x[i] - x[i - 1]) * (t[i] - t[i - 1]))


def _rise_times(t: np.ndarray, x: np.ndarray, t0: float, t_stop: float) -> tuple[float, float]:
    """(t10 − t0, t90 − t10) towards the level held in the middle of the stop (EN 14531-1 levels)."""
    x0 = float(np.interp(t0, t, x))
    mid = (t > t0 + 0.4 * (t_stop - t0)) & (t < t0 + 0.6 * (t_stop - t0))
    level = float(np.median(x[mid]))
    t10 = _first_crossing(t, x, x0 + 0.1 * (level - x0), t0)
    t90 = _first_crossing(t, x, x0 + 0.9 * (level - x0), t0)
    return t10 - t0, t90 - t10


def test_report_of_a_sim_session_matches_an_independent_calculation(sim_session: Path) -> None:
    """The report's figures against figures computed here from signals.csv alone (numpy
    arithmetic, not hilbench's metric functions), and the stop against v0²/(2a)."""
    res = write_report(sim_session)
    cells = parse(res.html_path.read_text(encoding="utf-8"))
    assert cells.external == [] and len(cells.imgs) >= 4
    for src in cells.imgs:
        png = base64.b64decode(src.split(",", 1)[1])
        assert png.startswith(PNG_SIGNATURE)
        assert mpimg.imread(io.BytesIO(png), format="png").shape[0] > 100
    scenario = yaml.safe_load(SCENARIO.read_text(encoding="utf-8"))
    sig = _signals(sim_session)
    t, v = sig["time_s"], sig["speed_m_s"]
    dt = float(scenario["output_period_s"])
    t0 = float(scenario["brake_initiation_time_s"])
    t_stop = float(t[np.flatnonzero(v <= 1e-6)[0]])
    v0 = float(np.interp(t0, t, v))
    s = float(np.interp(t_stop, t, sig["distance_m"]) - np.interp(t0, t, sig["distance_m"]))
    # the chain is inverted to hold the target deceleration; running resistance adds a little
    a = float(scenario["brake"]["deceleration_m_s2"])
    # coasting to t0, running resistance (≈ 0.05 m/s² at 80 km/h) takes a little speed
    assert v0 == pytest.approx(float(scenario["initial_speed_kmh"]) / 3.6, rel=5e-3)
    assert s == pytest.approx(v0 * v0 / (2 * a), rel=0.05) and s < v0 * v0 / (2 * a) + v0 * dt
    expected = {"stopping_distance_m": s, "mean_deceleration_m_s2": v0 * v0 / (2 * s)}
    ta, tb = _rise_times(t, sig["brake_force_kn"], t0, t_stop)
    expected["equivalent_response_time_s"] = ta + tb / 2
    for b in range(1, 7):
        expected[f"bc_delay_time_s_{b}"], expected[f"bc_build_up_time_s_{b}"] = _rise_times(
            t, sig[f"bc_pressure_kpa_{b}"], t0, t_stop
        )
    assert set(expected) <= set(cells.values), sorted(set(expected) - set(cells.values))
    for k, want in expected.items():
        # times: one 10 ms output sample; the session resolves standstill to the 1 ms step
        tol = 1.01 * dt if k.endswith("_s") or "_time_s_" in k else 5e-3 * abs(want)
        assert cells.values[k] == pytest.approx(want, abs=tol), k
    assert res.mismatches == frozenset()
    assert not any(v.status == "fail" for v in res.verdicts)


@pytest.mark.skipif(not CHROMIUM.exists(), reason="Debian chromium not installed (scripts/test installs it)")
def test_report_of_a_sim_session_renders(sim_session: Path, tmp_path: Path) -> None:
    res = write_report(sim_session)
    shot = tmp_path / "shot.png"
    r = _chromium(tmp_path, f"--screenshot={shot}", "--window-size=1280,2000", res.html_path.resolve().as_uri())
    assert r.returncode == 0 and shot.is_file(), r.stderr[-2000:]
    gray = mpimg.imread(shot)[..., :3].mean(axis=2)
    assert float(gray.var()) > 1e-3


def test_a_killed_session_is_reported_incomplete(sim_session: Path, tmp_path: Path) -> None:
    """A session killed after the provisional summary (SIGKILL, power loss) leaves complete signals
    of the part recorded: before the fix the report judged them as a finished stop (only the
    criteria that needed the standstill failed, and a killed session whose record reached the
    standstill would have passed with exit 0)."""
    import json
    import shutil
    import xml.etree.ElementTree as ET

    from hilbench.cli.main import main

    done = tmp_path / "done"
    shutil.copytree(sim_session, done)
    complete = write_report(done)
    killed = tmp_path / "killed"
    shutil.copytree(sim_session, killed)
    summary = json.loads((killed / "summary.json").read_text(encoding="utf-8"))
    (killed / "summary.json").write_text(
        json.dumps({**summary, "provisional": True, "complete": False, "pid": 4242}), encoding="utf-8"
    )
    res = write_report(killed)
    assert res.exit_code == 1 and complete.exit_code == 0
    assert res.count("fail") == complete.count("fail") + 1
    assert res.line().startswith("INCOMPLETE: provisional summary") and "pid 4242" in res.line()
    cases = ET.parse(res.junit_path).getroot().iter("testcase")
    failed = {tc.get("name") for tc in cases if tc.find("failure") is not None}
    assert "session_complete" in failed
    assert "INCOMPLETE (provisional summary" in res.html_path.read_text(encoding="utf-8")
    assert main(["report", str(killed)]) == 1


def test_an_operator_stop_is_not_incomplete(sim_session: Path, tmp_path: Path) -> None:
    """The operator's stop is a deliberate end (its own banner), not a lost recording."""
    import json
    import shutil

    d = tmp_path / "stopped"
    shutil.copytree(sim_session, d)
    summary = json.loads((d / "summary.json").read_text(encoding="utf-8"))
    (d / "summary.json").write_text(json.dumps({**summary, "interrupted": "operator"}), encoding="utf-8")
    res = write_report(d)
    assert all(v.criterion != "session_complete" for v in res.verdicts)
