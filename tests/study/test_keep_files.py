"""A kept run's override files load the run's values, whatever the form of the output folder."""

from __future__ import annotations

from pathlib import Path

import yaml

from hilbench.sim.scenario import load_scenario
from hilbench.study.keep import write_run_files
from hilbench.study.spec import load_study
from hilbench.study.variants import VariantBuilder
from hilbench.system import load_system

SCEN = Path(__file__).resolve().parents[2] / "configs" / "scenarios"


def test_kept_run_files_under_a_relative_folder_load_the_runs_values(tmp_path, monkeypatch):
    """Defect (found with the sweep on the engine): ``hilbench study --out REL --keep ...`` wrote
    ``config: REL/runs/run-N/study.config.yaml`` into the scenario override, which the loader
    resolves relative to the scenario file (REL/runs/run-N/REL/...: file not found)."""
    study = tmp_path / "s.yaml"
    data = {
        "scenario": str(SCEN / "emergency_80kmh.yaml"),
        "design": {"kind": "grid"},
        "parameters": {"ep_brake.inlet_valve.orifice.diameter_m": [0.0031], "scenario.initial_speed_kmh": [21]},
        "metrics": ["stopping_distance_m"],
    }
    study.write_text(yaml.safe_dump(data), encoding="utf-8")
    builder = VariantBuilder(load_study(study))
    monkeypatch.chdir(tmp_path)
    sc_file = write_run_files(builder, (0.0031, 21), Path("rel") / "runs" / "run-000000", header="t")
    scenario = load_scenario(sc_file)
    assert scenario.config_path.resolve() == (tmp_path / "rel/runs/run-000000/study.config.yaml").resolve()
    assert scenario.initial_speed_kmh == 21
    assert load_system(scenario.config_path).ep_brake.inlet_valve.orifice.diameter_m == 0.0031
