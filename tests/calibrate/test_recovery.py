"""Parameter recovery — a test of the calibration METHOD, not of the plant.

A record is made by simulating the PWM valve test with known values of four parameters (inlet
and tube orifice diameters, output-chamber volume, BC heat-transfer coefficient) plus 1 %
full-scale Gaussian noise; ``hilbench calibrate`` starts 30 % away from every true value.  The
method is right when every true value lies within its reported 95 % interval and the residual
RMS equals the injected noise (nothing systematic left, nothing over-fitted).
"""

from __future__ import annotations

import json

import hilbench.cli.main as cli
from hilbench.calibrate.synthetic import (
    STARTS_4,
    TRUE_4,
    VALVE_TEST,
    config_with,
    synthetic_record,
)

TRUE = TRUE_4


def test_known_parameters_are_recovered_within_their_95_percent_intervals(tmp_path, capsys):
    record = tmp_path / "record.csv"
    sigma = synthetic_record(record, TRUE, noise_fraction=0.01, seed=11)
    cfg = config_with(tmp_path / "starts.yaml", STARTS_4)
    out = tmp_path / "cal"
    argv = [
        "calibrate",
        str(VALVE_TEST),
        "--config",
        str(cfg),
        "--record",
        str(record),
        "--out",
        str(out),
        "--jobs",
        "2",
        *(a for k in TRUE for a in ("--fit", k)),
    ]
    assert cli.main(argv) == 0
    data = json.loads((out / "calibration.json").read_text())
    assert data["converged"] is True and data["not_identifiable"] == []
    for p in data["parameters"]:
        true = TRUE[p["key"]]
        assert abs(p["start"] / true - 1.0) > 0.29  # started 30 % off
        lo, hi = p["ci95"]
        assert lo <= true <= hi, (p["key"], true, p["ci95"])
        assert p["bound_hit"] is None
    for c in data["records"][0]["channels"]:
        assert abs(c["rms"] / sigma[c["column"]] - 1.0) < 0.05, (c["column"], c["rms"], sigma[c["column"]])
    # the fitted values are in calibrated.yaml, loadable as a config by every verb
    from hilbench.system import load_system

    ep = load_system(out / "calibrated.yaml").ep_brake
    assert abs(ep.tube.diameter_m - data["parameters"][1]["fitted"]) < 1e-15
    assert "simulations" in capsys.readouterr().out
