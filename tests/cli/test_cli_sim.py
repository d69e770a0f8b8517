"""Golden tests of ``hilbench sim`` / ``hilbench bench``: one error line, exit code ≠ 0, no traceback.

``main`` runs in process with VERBS narrowed to the two verbs under test (so a verb another
module is still building cannot break these tests).
"""

from __future__ import annotations

import re

import pytest
import yaml

import hilbench.cli.main as cli
from hilbench.errors import ConfigError
from hilbench.paths import DEFAULT_CONFIG, SCENARIO_DIR

SCENARIO = (SCENARIO_DIR / "axle_load_80kmh.yaml").read_text()


@pytest.fixture(autouse=True)
def only_my_verbs(monkeypatch):
    monkeypatch.setattr(cli, "VERBS", ("sim", "benchmark"))


def bad_config(body):
    return f"extends: {DEFAULT_CONFIG}\ntrain:\n  car_types:\n{body}"


# name: (files to write {name: text}, scenario file, expected stderr line with {tmp})
GOLDEN = {
    "malformed_yaml": (
        {"s.yaml": "name: x\ninitial_speed_kmh: [80\n"},
        "s.yaml",
        "{tmp}/s.yaml: line 3, column 1: invalid YAML: "
        + (
            "did not find expected ',' or ']'"
            if yaml.__with_libyaml__  # CSafeLoader (libyaml)
            else "expected ',' or ']', but got '<stream end>'"
        ),
    ),
    "out_of_range": (
        {"s.yaml": SCENARIO.replace("initial_speed_kmh: 80.0", "initial_speed_kmh: -5.0")},
        "s.yaml",
        "{tmp}/s.yaml: initial_speed_kmh: expected a value >= 0 km/h, got -5.0",
    ),
    "unknown_key": (
        {"s.yaml": SCENARIO.replace("  deceleration_m_s2: 1.0", "  deceleration_m_s2: 1.0\n  jerk: 0.7")},
        "s.yaml",
        "{tmp}/s.yaml: brake.jerk: unknown key (expected one of: deceleration_m_s2, rise_time_s, distribution)",
    ),
    "missing_file": ({}, "nope.yaml", "{tmp}/nope.yaml: file not found"),
    "missing_config": (
        {"s.yaml": "config: cfg.yaml\n" + SCENARIO},
        "s.yaml",
        "{tmp}/s.yaml: config: file not found: {tmp}/cfg.yaml",
    ),
    "negative_mass": (
        {
            "cfg.yaml": bad_config("    T:\n      body:\n        aw0: {mass_kg: -22000.0}\n"),
            "s.yaml": "config: cfg.yaml\n" + SCENARIO,
        },
        "s.yaml",
        "{tmp}/cfg.yaml: train.car_types.T.body.aw0.mass_kg: expected a value > 0 kg, got -22000.0",
    ),
    "zero_wheelbase": (
        {
            "cfg.yaml": bad_config("    Mc:\n      bogie: {half_wheelbase_m: 0.0}\n"),
            "s.yaml": "config: cfg.yaml\n" + SCENARIO,
        },
        "s.yaml",
        "{tmp}/cfg.yaml: train.car_types.Mc.bogie.half_wheelbase_m: expected a value > 0 m, got 0.0",
    ),
    "bad_type_in_config": (
        {
            "cfg.yaml": bad_config("    T:\n      bogie: {wheel_radius_m: big}\n"),
            "s.yaml": "config: cfg.yaml\n" + SCENARIO,
        },
        "s.yaml",
        "{tmp}/cfg.yaml: train.car_types.T.bogie.wheel_radius_m: expected a number, got 'big'",
    ),
}


@pytest.mark.parametrize("case", list(GOLDEN))
def test_bad_input_gives_one_line_and_exit_code(case, tmp_path, capsys):
    files, scenario, expected = GOLDEN[case]
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    rc = cli.main(["sim", str(tmp_path / scenario), "--out", str(tmp_path / "out")])
    out, err = capsys.readouterr()
    assert rc == 2
    assert err == "hilbench: error: " + expected.format(tmp=tmp_path) + "\n"
    assert out == "" and "Traceback" not in err
    assert not (tmp_path / "out").exists()  # nothing written for a bad configuration


def test_unknown_brake_kind(tmp_path, capsys):
    (tmp_path / "s.yaml").write_text(SCENARIO.replace("kind: constant_deceleration", "kind: magic"))
    rc = cli.main(["sim", str(tmp_path / "s.yaml"), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1
    assert err.startswith(f"hilbench: error: {tmp_path}/s.yaml: brake.kind: expected one of 'constant_deceleration'")
    assert err.endswith(", got 'magic'\n")


def test_debug_shows_the_traceback(tmp_path):
    with pytest.raises(ConfigError, match="file not found"):
        cli.main(["sim", str(tmp_path / "nope.yaml"), "--out", str(tmp_path / "o"), "--debug"])


def test_sim_prints_a_summary_line(tmp_path, capsys):
    rc = cli.main(["sim", str(SCENARIO_DIR / "axle_load_80kmh.yaml"), "--out", str(tmp_path / "run"), "--no-report"])
    out = capsys.readouterr().out
    assert rc == 0
    assert re.fullmatch(
        r"axle_load_80kmh: model_only AW0, v0 22\.\d\d m/s, stop \d+\.\d m in \d+\.\d\d s, "
        r"a_m \d\.\d{3} m/s², t_e \d\.\d\d s, jerk \d+\.\d\d m/s³ -> .*run\n",
        out,
    )
    assert sorted(p.name for p in (tmp_path / "run").iterdir()) == [
        "config.resolved.yaml",
        "signals.csv",
        "summary.json",
    ]


def test_bench_prints_figures(capsys):
    rc = cli.main(["benchmark", "--only", "train.step", "--sim-seconds", "0.2"])
    lines = capsys.readouterr().out.splitlines()
    assert rc == 0 and len(lines) == 2
    assert lines[0].startswith("hilbench ") and " benchmark, " in lines[0]
    assert re.fullmatch(
        r"train\.step +warm-up \d+\.\d\d s \| 0\.2 s simulated \(best of 3\): "
        r"real-time factor \d+×, \d+\.\d\d µs per 1 ms step",
        lines[1],
    )


def test_bench_refuses_a_bad_duration(capsys):
    rc = cli.main(["benchmark", "--sim-seconds", "0"])
    assert rc == 1
    assert capsys.readouterr().err == "hilbench: error: --sim-seconds: expected a value > 0, got 0\n"
