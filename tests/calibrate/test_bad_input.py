"""Golden bad input of ``hilbench calibrate``: one line naming the file/key and what was expected,
exit code 2, refused before any simulation (nothing written).  And a fit that runs out of its
evaluation budget: written out with ``converged: false`` and the reason, exit code 1."""

from __future__ import annotations

import json

import pytest

import hilbench.cli.main as cli
from hilbench.calibrate.synthetic import VALVE_TEST
from hilbench.paths import CONFIG_DIR

PLACEHOLDERS = CONFIG_DIR / "placeholders.yaml"
DEFAULT = CONFIG_DIR / "default.yaml"
TUBE = "ep_brake.tube.diameter_m"

GOOD = "time_s,bc_pressure_kpa_1\n0.0,0.0\n1.0,100.0\n2.0,95.0\n"
# name: (record text, --fit, extra args, expected line with {rec})
GOLDEN = {
    "key_path_does_not_exist": (
        GOOD,
        "ep_brake.tube.diameter_mm",
        [],
        f"{DEFAULT}: ep_brake.tube.diameter_mm: no such key in the scenario's config "
        "(--fit ep_brake.tube.diameter_mm: expected an existing numeric parameter)",
    ),
    "key_path_outside_the_sections": (
        GOOD,
        "bus.cycle_s",
        [],
        "--fit bus.cycle_s: expected a key path under train, ep_brake, control (config) or scenario "
        "(scenario file), got 'bus'",
    ),
    "bounds_exclude_the_start_value": (
        GOOD,
        f"{TUBE}=0.003:0.004",
        [],
        f"--fit {TUBE}=0.003:0.004: bounds 0.003:0.004 exclude the start value 0.00285 of {TUBE} in "
        f"{PLACEHOLDERS} (expected LO <= 0.00285 <= HI)",
    ),
    "bound_refused_by_the_loader": (
        GOOD,
        f"{TUBE}=-0.001:0.004",
        [],
        f"--fit {TUBE}: bound -0.001 is refused by the loader: {{work}}",
    ),
    "columns_match_no_simulated_signal": (
        "time_s,V2_bar\n0.0,0.0\n1.0,1.0\n",
        TUBE,
        [],
        "{rec}: no column matches a simulated signal (expected columns such as bc_pressure_kpa_1, "
        "output_chamber_pressure_kpa_1, got time_s, V2_bar; use --map OURS=THEIRS)",
    ),
    "map_names_a_missing_column": (
        "time_s,V2_bar\n0.0,0.0\n1.0,1.0\n",
        TUBE,
        ["--map", "bc_pressure_kpa_1=V2_kpa"],
        "{rec}: --map bc_pressure_kpa_1=V2_kpa: no column 'V2_kpa' (expected one of: time_s, V2_bar)",
    ),
    "time_base_does_not_overlap": (
        "time_s,bc_pressure_kpa_1\n100.0,0.0\n110.0,100.0\n",
        TUBE,
        [],
        "{rec}: time_s: expected times overlapping the simulation's 0..60 s, got 100..110 s",
    ),
    "no_time_column": (
        "t,bc_pressure_kpa_1\n0.0,0.0\n",
        TUBE,
        [],
        "{rec}: no time_s column (expected time_s in seconds, or --map time_s=THEIRS[*FACTOR])",
    ),
}


@pytest.mark.parametrize("name", sorted(GOLDEN))
def test_golden_bad_input(name, tmp_path, capsys, monkeypatch):
    text, fit, extra, line = GOLDEN[name]
    simulated = []
    from hilbench.calibrate import model

    monkeypatch.setattr(model.ValveTestModel, "simulate", lambda self, x: simulated.append(x))
    rec = tmp_path / "record.csv"
    rec.write_text(text)
    out = tmp_path / "out"
    code = cli.main(["calibrate", str(VALVE_TEST), "--record", str(rec), "--fit", fit, "--out", str(out), *extra])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("hilbench: error: ")
    got = err[len("hilbench: error: ") : -1]
    want = line.format(rec=rec, work="")
    if "{work}" in line:
        assert got.startswith(want) and "diameter_m" in got[len(want) :]
    else:
        assert got == want
    assert not simulated and not out.exists()


def test_fit_out_of_budget_is_written_with_converged_false(tmp_path, capsys):
    rec = tmp_path / "record.csv"
    rec.write_text(GOOD)
    out = tmp_path / "out"
    code = cli.main(
        [
            "calibrate",
            str(VALVE_TEST),
            "--record",
            str(rec),
            "--fit",
            TUBE,
            "--fit",
            "ep_brake.inlet_valve.orifice.diameter_m",
            "--out",
            str(out),
            "--max-simulations",
            "3",
        ]
    )
    assert code == 1
    data = json.loads((out / "calibration.json").read_text())
    assert data["converged"] is False
    assert data["reason"] == "evaluation budget of 3 simulations exhausted"
    assert data["simulations"] <= 3
    assert (out / "calibrated.yaml").read_text().startswith("# hilbench calibrate: fitted values only (NOT converged")
    assert (out / "calibration.html").is_file()
    assert "NOT converged: evaluation budget of 3 simulations exhausted" in capsys.readouterr().out
