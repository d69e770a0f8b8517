"""Golden tests of ``hilbench sweep`` bad input: one error line, exit code 2, and no run started.

Every combination is checked before the first run, so a bad value in the last combination
still leaves no session files anywhere under DIR.
"""

from __future__ import annotations

import pytest

import hilbench.cli.main as cli
from hilbench.paths import SCENARIO_DIR

PURE_AIR = SCENARIO_DIR / "pure_air_43kmh.yaml"
MODEL_ONLY = SCENARIO_DIR / "axle_load_80kmh.yaml"
ORIFICE_KEYS = "diameter_m, discharge_coefficient, sonic_conductance_m3_s_pa, critical_pressure_ratio"


@pytest.fixture(autouse=True)
def only_my_verbs(monkeypatch):
    monkeypatch.setattr(cli, "VERBS", ("sweep",))


# name: (scenario, --set values, expected stderr line with {out})
GOLDEN = {
    "unknown_key": (
        PURE_AIR,
        ["ep_brake.inlet_valve.orifice.diamter_m=0.002"],
        "{out}/diamter_m=0.002/sweep.config.yaml: ep_brake.inlet_valve.orifice.diamter_m: "
        f"unknown key (expected one of: {ORIFICE_KEYS})",
    ),
    "bad_value_in_the_last_combination": (
        PURE_AIR,
        ["ep_brake.inlet_valve.orifice.diameter_m=0.003,-0.001", "scenario.initial_speed_kmh=20"],
        "{out}/diameter_m=-0.001/sweep.config.yaml: ep_brake.inlet_valve.orifice.diameter_m: "
        "expected a value > 0 m, got -0.001",
    ),
    "bad_scenario_value": (
        PURE_AIR,
        ["scenario.initial_speed_kmh=20,fast"],
        "{out}/initial_speed_kmh=fast/sweep.scenario.yaml: initial_speed_kmh: expected a number, got 'fast'",
    ),
    "zero_volume": (
        PURE_AIR,
        ["ep_brake.output_chamber.volume_m3=1e-4,0"],
        "{out}/volume_m3=0/sweep.config.yaml: ep_brake.output_chamber.volume_m3: expected a value > 0 m3, got 0.0",
    ),
    "mapping_replaced_by_a_number": (
        PURE_AIR,
        ["ep_brake.inlet_valve=1"],
        "{out}/inlet_valve=1/sweep.config.yaml: ep_brake.inlet_valve: expected a mapping, got 1",
    ),
    "no_such_list_item": (
        PURE_AIR,
        ["scenario.brake.steps[1].demand_m_s2=0.5"],
        f"{PURE_AIR}: brake.steps: expected an index < 1, got 1",
    ),
    "not_a_sim_section": (
        PURE_AIR,
        ["bus.bitrate=250000"],
        "--set bus.bitrate=250000: expected a key path under train, ep_brake, control (config) "
        "or scenario (scenario file), got 'bus'",
    ),
    "key_the_runner_does_not_read": (
        MODEL_ONLY,
        ["ep_brake.output_chamber.volume_m3=1e-4,2e-4"],
        "--set ep_brake.output_chamber.volume_m3: a brake.kind constant_deceleration "
        "scenario reads only train of its config, so this key changes nothing",
    ),
    "overlapping_keys": (
        PURE_AIR,
        ["ep_brake.inlet_valve.orifice.diameter_m=0.003", "ep_brake.inlet_valve=1"],
        "--set ep_brake.inlet_valve: overlaps --set ep_brake.inlet_valve.orifice.diameter_m (each key once)",
    ),
    "no_values": (
        PURE_AIR,
        ["ep_brake.inlet_valve.orifice.diameter_m"],
        "--set ep_brake.inlet_valve.orifice.diameter_m: expected KEY.PATH=V1,V2,...",
    ),
}


@pytest.mark.parametrize("case", list(GOLDEN))
def test_bad_sweep_gives_one_line_exit_2_and_no_run(case, tmp_path, capsys):
    scenario, sets, expected = GOLDEN[case]
    out = tmp_path / "sweep"
    rc = cli.main(["sweep", str(scenario), *[a for s in sets for a in ("--set", s)], "--out", str(out)])
    stdout, err = capsys.readouterr()
    assert rc == 2
    assert err == "hilbench: error: " + expected.format(out=out) + "\n"
    assert stdout == ""
    assert not list(tmp_path.rglob("signals.csv")) and not (out / "sweep.csv").exists()


def test_bad_jobs(tmp_path, capsys):
    rc = cli.main(
        ["sweep", str(PURE_AIR), "--set", "scenario.initial_speed_kmh=20", "--jobs", "0", "--out", str(tmp_path)]
    )
    assert rc == 2
    assert capsys.readouterr().err == "hilbench: error: --jobs: expected an integer >= 1, got 0\n"


def test_bad_requirements_file_stops_before_any_run(tmp_path, capsys):
    (tmp_path / "req.yaml").write_text("criteria:\n  - metric: no_such_metric\n    min: 1\n")
    rc = cli.main(
        [
            "sweep",
            str(PURE_AIR),
            "--set",
            "scenario.initial_speed_kmh=20",
            "--requirements",
            str(tmp_path / "req.yaml"),
            "--out",
            str(tmp_path / "s"),
        ]
    )
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "no_such_metric" in err
    assert not (tmp_path / "s").exists()


@pytest.mark.parametrize("case", ["unknown_key", "bad_value_in_the_last_combination", "zero_volume"])
def test_relative_out_resolves_the_config_override(case, tmp_path, monkeypatch, capsys):
    """Defect (issue 11.1): with a relative --out the scenario override named its config override
    relative to the working directory, the loader resolved it relative to the scenario file, and
    every swept config key (typos included) ended in 'config: file not found'."""
    scenario, sets, expected = GOLDEN[case]
    monkeypatch.chdir(tmp_path)
    rc = cli.main(["sweep", str(scenario), *[a for s in sets for a in ("--set", s)], "--out", "runs/sw"])
    err = capsys.readouterr().err
    assert rc == 2
    assert "file not found" not in err
    assert err == "hilbench: error: " + expected.format(out="runs/sw") + "\n"


def test_relative_out_override_files_point_at_each_other(tmp_path, monkeypatch):
    from hilbench.sim.scenario import load_scenario
    from hilbench.study.sweep import parse_set, plan_sweep

    monkeypatch.chdir(tmp_path)
    runs = plan_sweep(PURE_AIR, [parse_set("ep_brake.inlet_valve.orifice.diameter_m=0.002,0.003")], "runs/sw")
    for r in runs:
        sc = load_scenario(r.scenario_file)
        assert sc.config_path.resolve() == (tmp_path / r.folder / "sweep.config.yaml").resolve()
