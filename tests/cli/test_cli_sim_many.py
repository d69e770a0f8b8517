"""``hilbench sim A.yaml B.yaml --out DIR``: one folder per scenario, progress, worst exit code.

The scenarios are short model-only stops (20 km/h) extending the shipped axle-load scenario;
a one-criterion requirements file decides which of them fails, so the expected exit code
follows from the scenarios' own decelerations.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

import pytest

import hilbench.cli.main as cli
from hilbench.paths import SCENARIO_DIR

BASE = SCENARIO_DIR / "axle_load_80kmh.yaml"
SESSION_FILES = {"signals.csv", "summary.json", "config.resolved.yaml", "report.html", "verdicts.xml"}


@pytest.fixture(autouse=True)
def only_my_verbs(monkeypatch):
    monkeypatch.setattr(cli, "VERBS", ("sim",))


def scenario(tmp_path, name, decel_m_s2, speed_kmh=20):
    path = tmp_path / f"{name}.yaml"
    path.write_text(
        f"extends: {BASE}\nname: {name}\ninitial_speed_kmh: {speed_kmh}\n"
        f"brake: {{kind: constant_deceleration, deceleration_m_s2: {decel_m_s2}}}\n"
    )
    return path


def requirements(tmp_path, min_m_s2):
    path = tmp_path / "req.yaml"
    path.write_text(
        f"criteria:\n  - id: decel\n    metric: mean_deceleration_m_s2\n    min: {min_m_s2}\n    marginal: 0.01\n"
    )
    return path


def failures(folder):
    suite = ET.parse(folder / "verdicts.xml").getroot()
    return len(suite.findall(".//failure"))


@pytest.mark.parametrize(("min_m_s2", "expected_rc"), [(0.5, 1), (0.2, 0)])
def test_several_scenarios_one_folder_each_worst_exit_code(tmp_path, capsys, min_m_s2, expected_rc):
    """0.3 and 1.0 m/s² stops against min 0.5 (the soft one fails → 1) and min 0.2 (both pass → 0)."""
    soft, firm = scenario(tmp_path, "soft", 0.3), scenario(tmp_path, "firm", 1.0)
    out = tmp_path / "out"
    rc = cli.main(
        ["sim", str(soft), str(firm), "--out", str(out), "--requirements", str(requirements(tmp_path, min_m_s2))]
    )
    stdout, stderr = capsys.readouterr()
    assert rc == expected_rc
    assert {p.name for p in out.iterdir()} == {"soft", "firm"}
    for name in ("soft", "firm"):
        assert SESSION_FILES <= {p.name for p in (out / name).iterdir()}
    assert failures(out / "soft") == (1 if 0.3 < min_m_s2 else 0) and failures(out / "firm") == 0
    summaries = [line for line in stdout.splitlines() if " -> " in line]
    assert [s.split(":")[0] for s in summaries] == ["soft", "firm"]
    assert summaries[0].endswith(f"-> {out / 'soft'}") and summaries[1].endswith(f"-> {out / 'firm'}")
    # plain progress lines on the captured (non-terminal) stderr: no control characters
    lines = stderr.splitlines()
    assert lines and "\r" not in stderr and "\x1b" not in stderr
    assert re.fullmatch(r"sim  \[#{30}\]  2/2  100\.0%  [\d.]+ run/s  ETA 0:00:00", lines[-1])
    assert all(line.startswith("sim  [") for line in lines)


def test_a_bad_second_scenario_stops_before_the_first_runs(tmp_path, capsys):
    good = scenario(tmp_path, "good", 1.0)
    bad = scenario(tmp_path, "bad", 5.0)
    rc = cli.main(["sim", str(good), str(bad), "--out", str(tmp_path / "out")])
    assert rc == 2
    assert capsys.readouterr().err == (
        f"hilbench: error: {bad}: brake.deceleration_m_s2: expected a value <= 3 m/s², got 5.0\n"
    )
    assert not (tmp_path / "out").exists()


def test_two_scenarios_with_the_same_name_are_refused(tmp_path, capsys):
    a = scenario(tmp_path, "same", 1.0)
    b = tmp_path / "other.yaml"
    b.write_text(a.read_text())
    rc = cli.main(["sim", str(a), str(b), "--out", str(tmp_path / "out")])
    assert rc == 2
    assert capsys.readouterr().err == (
        f"hilbench: error: {b}: name: expected a name no other scenario of this run has (each goes to "
        f"DIR/<name>), got 'same' as {a} does\n"
    )
    assert not (tmp_path / "out").exists()
