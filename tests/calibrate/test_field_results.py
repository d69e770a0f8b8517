"""A YAML record of scalar field results (pressure levels over time windows, a summary figure)
fitted like a time series: the levels are means of the simulated signal over their windows, made
here by an independent simulation with a known tube diameter (a test of the method)."""

from __future__ import annotations

import json

import numpy as np

import hilbench.cli.main as cli
from hilbench.calibrate.fitparams import parse_fit
from hilbench.calibrate.model import ValveTestModel
from hilbench.calibrate.synthetic import VALVE_TEST, config_with

TUBE = "ep_brake.tube.diameter_m"


def test_pressure_levels_with_their_windows_fit_the_tube_diameter(tmp_path):
    m = ValveTestModel(VALVE_TEST, None, [parse_fit(TUBE)])
    m.set_duration(12.0)
    sim = m.simulate(np.array([0.00285]))
    windows = [(0.15, 0.45), (1.7, 2.0), (5.0, 6.5), (9.0, 11.0)]
    levels = []
    for name in ("output_chamber_pressure_kpa_1", "bc_pressure_kpa_1"):
        for w0, w1 in windows:
            inside = (sim.t >= w0) & (sim.t <= w1)
            levels.append(
                f"  - {{signal: {name}, value: {np.mean(sim.signals[name][inside]):.3f}, "
                f"window_s: [{w0}, {w1}], sigma: 1.0}}"
            )
    record = tmp_path / "field.yaml"
    record.write_text("# synthetic field results\nlevels:\n" + "\n".join(levels) + "\n")
    cfg = config_with(tmp_path / "start.yaml", "ep_brake:\n  tube: {diameter_m: 0.0033}\n")
    out = tmp_path / "cal"
    assert (
        cli.main(
            [
                "calibrate",
                str(VALVE_TEST),
                "--config",
                str(cfg),
                "--record",
                str(record),
                "--fit",
                TUBE,
                "--out",
                str(out),
            ]
        )
        == 0
    )
    data = json.loads((out / "calibration.json").read_text())
    (p,) = data["parameters"]
    lo, hi = p["ci95"]
    assert lo <= 0.00285 <= hi and abs(p["fitted"] / 0.00285 - 1) < 1e-3
    scalars = data["records"][0]["scalars"]
    assert len(scalars) == 8 and all(abs(s["residual"]) < 0.05 for s in scalars)  # kPa
    assert all(abs(s["residual"]) > 1.0 for s in data["records_start"][0]["scalars"][4:])  # the start was off
