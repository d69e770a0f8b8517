"""``hilbench sweep``: an inlet-orifice study behaves physically; one row per combination; overrides.

The orifice study runs the emergency stop (pure air, no jerk limit, so the cylinder fill is
limited by the pneumatics and not by a ramped demand) from 20 km/h instead of 80 (a scenario
key of the same sweep) to keep it short.  Expectations come from physics and the controller's
configured band, never from this code's output.
"""

from __future__ import annotations

import contextlib
import csv
import io
import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

import hilbench.cli.main as cli
from hilbench.config.loader import load_yaml
from hilbench.errors import ConfigError
from hilbench.sim.overrides import override_tree, parse_key_path, write_override
from hilbench.study.sweep import parse_set
from hilbench.system import load_system

ROOT = Path(__file__).resolve().parents[2]
SCEN = ROOT / "configs" / "scenarios"
D_SMALL, D_LARGE = 0.002, 0.004


def run_cli(*args: object) -> tuple[int, str, str]:
    saved = cli.VERBS
    cli.VERBS = ("sweep",)
    out, err = io.StringIO(), io.StringIO()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = cli.main([str(a) for a in args])
    finally:
        cli.VERBS = saved
    return rc, out.getvalue(), err.getvalue()


def read_rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def signals(folder: Path) -> np.ndarray:
    return np.genfromtxt(folder / "signals.csv", delimiter=",", names=True)


@pytest.fixture(scope="module")
def orifice_sweep(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, int, str, str]:
    out = tmp_path_factory.mktemp("sweep") / "orifice"
    rc, stdout, stderr = run_cli(
        "sweep",
        SCEN / "emergency_80kmh.yaml",
        "--set",
        f"ep_brake.inlet_valve.orifice.diameter_m={D_SMALL},{D_LARGE}",
        "--set",
        "scenario.initial_speed_kmh=20",
        "--out",
        out,
    )
    return out, rc, stdout, stderr


def run_folder(out: Path, d: float) -> Path:
    return out / f"diameter_m={d}"


def rise_time_10_90(t: np.ndarray, p: np.ndarray, t0: float, final: float) -> float:
    """10 %→90 % of the final pressure, first upward crossings after t0 (independent of the report metrics)."""
    after = t >= t0
    t10 = t[after][np.argmax(p[after] >= 0.1 * final)]
    t90 = t[after][np.argmax(p[after] >= 0.9 * final)]
    return float(t90 - t10)


def hold_window(sig: np.ndarray, folder: Path) -> np.ndarray:
    """From 4 s after initiation (the slow fill is over) to 0.5 s before standstill."""
    summary = json.loads((folder / "summary.json").read_text())
    t0 = summary["brake_initiation_time_s"]
    t = sig["time_s"]
    return (t >= t0 + 4.0) & (t <= t0 + summary["stopping_time_s"] - 0.5)


def test_the_larger_inlet_orifice_fills_the_cylinder_faster(orifice_sweep):
    """Larger inlet → shorter 10→90 % BC build-up; but at most by the area ratio (flow ∝ area at most)."""
    out, rc, _, _ = orifice_sweep
    # the exit code is the worst run's report verdict (1: a requirement failed), not 2 or 3
    assert rc == max(int(int(r["fail"]) > 0) for r in read_rows(out / "sweep.csv"))
    times = {}
    for d in (D_SMALL, D_LARGE):
        sig = signals(run_folder(out, d))
        win = hold_window(sig, run_folder(out, d))
        final = float(np.median(sig["bc_pressure_kpa_3"][win]))
        t0 = json.loads((run_folder(out, d) / "summary.json").read_text())["brake_initiation_time_s"]
        times[d] = rise_time_10_90(sig["time_s"], sig["bc_pressure_kpa_3"], t0, final)
    assert times[D_LARGE] < times[D_SMALL]
    assert times[D_SMALL] / times[D_LARGE] <= (D_LARGE / D_SMALL) ** 2
    rows = {float(r["ep_brake.inlet_valve.orifice.diameter_m"]): r for r in read_rows(out / "sweep.csv")}
    assert float(rows[D_LARGE]["bc_build_up_time_s_3"]) < float(rows[D_SMALL]["bc_build_up_time_s_3"])


def test_both_orifices_settle_at_the_same_pressure_within_the_controller_band(orifice_sweep):
    out = orifice_sweep[0]
    band_kpa = load_system(ROOT / "configs" / "vehicle.yaml").control.valves.error_band_kpa
    finals = {}
    for d in (D_SMALL, D_LARGE):
        sig = signals(run_folder(out, d))
        win = hold_window(sig, run_folder(out, d))
        for b in range(1, 7):
            p = float(np.median(sig[f"bc_pressure_kpa_{b}"][win]))
            target = float(np.median(sig[f"bc_target_kpa_{b}"][win]))
            assert abs(p - target) <= band_kpa, (d, b, p, target)
            finals[d, b] = p
    for b in range(1, 7):
        assert abs(finals[D_SMALL, b] - finals[D_LARGE, b]) <= band_kpa


def test_each_run_ran_with_its_own_values(orifice_sweep):
    out = orifice_sweep[0]
    for d in (D_SMALL, D_LARGE):
        folder = run_folder(out, d)
        resolved = yaml.safe_load((folder / "config.resolved.yaml").read_text())
        assert resolved["ep_brake"]["inlet_valve"]["orifice"]["diameter_m"] == d
        assert signals(folder)["speed_m_s"][0] == pytest.approx(20 / 3.6, rel=1e-9)  # state at t = 0
        summary = json.loads((folder / "summary.json").read_text())
        assert summary["load_case"] == "AW3"  # the rest of the scenario is the base's


def test_sweep_writes_reports_csv_comparison_and_progress(orifice_sweep):
    out, _, stdout, stderr = orifice_sweep
    rows = read_rows(out / "sweep.csv")
    assert [r["run"] for r in rows] == [f"diameter_m={D_SMALL}", f"diameter_m={D_LARGE}"]
    for r in rows:
        folder = out / r["run"]
        assert (folder / "report.html").is_file() and (folder / "verdicts.xml").is_file()
        summary = json.loads((folder / "summary.json").read_text())
        assert float(r["stopping_distance_m"]) == pytest.approx(summary["stopping_distance_m"])
        assert r["scenario.initial_speed_kmh"] == "20"
        assert sum(int(r[s]) for s in ("pass", "marginal", "fail", "skipped")) > 0
    page = (out / "compare.html").read_text()
    assert all(r["run"] in page for r in rows)
    assert stdout.count(" -> ") == 3  # one summary line per run and the sweep line
    assert stderr.splitlines()[-1].startswith("sweep  [" + "#" * 30 + "]  2/2  100.0%  ")


def test_product_gives_one_row_per_combination(tmp_path):
    """2 speeds × 2 decelerations (model only, two worker processes): 4 rows, each a physical stop."""
    speeds, decels = (15, 20), (0.8, 1.0)
    rc, _, _ = run_cli(
        "sweep",
        SCEN / "axle_load_80kmh.yaml",
        "--jobs",
        2,
        "--set",
        "scenario.initial_speed_kmh=" + ",".join(map(str, speeds)),
        "--set",
        "scenario.brake.deceleration_m_s2=" + ",".join(map(str, decels)),
        "--out",
        tmp_path,
    )
    rows = read_rows(tmp_path / "sweep.csv")
    assert rc == max(int(int(r["fail"]) > 0) for r in rows)  # the worst run's report verdict
    got = [(int(r["scenario.initial_speed_kmh"]), float(r["scenario.brake.deceleration_m_s2"])) for r in rows]
    assert got == list(itertools.product(speeds, decels))  # combination order, whatever finished first
    for (v_kmh, a), r in zip(got, rows):
        v0 = v_kmh / 3.6
        assert float(r["mean_deceleration_m_s2"]) == pytest.approx(a, rel=0.02)
        assert float(r["stopping_distance_m"]) == pytest.approx(v0 * v0 / (2 * a), rel=0.02)
        assert r["run"] == f"initial_speed_kmh={v_kmh},deceleration_m_s2={a}"


# ---------------------------------------------------------------- overrides and --set parsing
def test_override_through_a_list_changes_one_item(tmp_path):
    base = tmp_path / "base.yaml"
    base.write_text("a: {b: 1, c: 2}\nsteps:\n  - {t: 0.0, x: 1}\n  - {t: 5.0, x: 2}\n")
    data, _ = load_yaml(base)
    tree = override_tree(
        data,
        [(parse_key_path("steps[1].x"), 7), (parse_key_path("a.c"), 3), (parse_key_path("steps[0].t"), 0.5)],
        str(base),
    )
    merged, _ = load_yaml(write_override(tmp_path / "o" / "over.yaml", base, tree))
    assert merged == {"a": {"b": 1, "c": 3}, "steps": [{"t": 0.5, "x": 1}, {"t": 5.0, "x": 7}]}
    assert data["steps"][1]["x"] == 2  # the base data is untouched


def test_override_refuses_a_missing_list_item(tmp_path):
    base = tmp_path / "base.yaml"
    base.write_text("steps: [{t: 0.0}]\n")
    data, _ = load_yaml(base)
    with pytest.raises(ConfigError, match=rf"^{base}: steps: expected an index < 1, got 2$"):
        override_tree(data, [(parse_key_path("steps[2].t"), 1.0)], str(base))


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("ep_brake.output_chamber.volume_m3", "expected KEY.PATH=V1,V2,..."),
        ("ep_brake.output_chamber.volume_m3=", "expected one or more comma-separated values, got ''"),
        (
            "ep_brake.output_chamber.volume_m3=1e-4,,2e-4",
            "expected one or more comma-separated values, got '1e-4,,2e-4'",
        ),
        ("ep_brake.output_chamber.volume_m3=0.0001,1e-4", "expected distinct values, got '0.0001' and '1e-4'"),
        (
            "bus.bitrate=250000",
            "expected a key path under train, ep_brake, control (config) or scenario (scenario file), got 'bus'",
        ),
        ("scenario.config=x.yaml", "scenario.config is set per run by the sweep, expected another key"),
        ("ep_brake.2x=1", "expected a dotted key path such as ep_brake.output_chamber.volume_m3, got 'ep_brake.2x'"),
    ],
)
def test_bad_set_options(text, message):
    with pytest.raises(ConfigError) as e:
        parse_set(text)
    assert str(e.value) == f"--set {text}: {message}"


def test_set_values_are_yaml_scalars():
    axis = parse_set("scenario.adhesion=dry,0.05, 1e-1")
    assert axis.values == ("dry", 0.05, 0.1)
    assert axis.labels == ("dry", "0.05", "1e-1")
    assert math.isclose(parse_set("control.valves.error_band_kpa=5").values[0], 5)
