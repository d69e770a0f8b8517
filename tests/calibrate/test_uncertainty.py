"""``--uncertainty``: the fitted covariance sampled to a summary metric.  Checked against the
linearised propagation σ_m ≈ |∂m/∂x|·σ_x, with ∂m/∂x from two independent ``hilbench valve-test``
runs (central difference) — a check of the sampling, not of the model."""

from __future__ import annotations

import dataclasses
import json

from hilbench.calibrate.synthetic import VALVE_TEST
from hilbench.calibrate.uncertainty import propagate
from hilbench.sim import valve_test as vt

TUBE = "ep_brake.tube.diameter_m"
D, SE = 0.00285, 0.00285 * 0.01


def _t90(d: float) -> float:
    sc, ep, _ = vt.load_valve_test_scenario(VALVE_TEST)
    ep = dataclasses.replace(ep, tube=dataclasses.replace(ep.tube, diameter_m=d))
    return vt.run_valve_test(sc, ep).summary["time_to_90pct_supply_s"]


def test_sampled_band_matches_linearised_propagation(tmp_path):
    cal = tmp_path / "calibration.json"
    cal.write_text(
        json.dumps(
            {
                "parameters": [{"key": TUBE, "fitted": D, "identifiable": True, "lower": D / 4, "upper": 4 * D}],
                "covariance": [[SE**2]],
            }
        )
    )
    u = propagate(VALVE_TEST, None, cal, tmp_path / "out", samples=40, seed=3)
    band = u["metrics"]["time_to_90pct_supply_s"]
    slope = (_t90(D * 1.02) - _t90(D * 0.98)) / (0.04 * D)
    sigma_lin = abs(slope) * SE
    assert sigma_lin > 0.01  # s: the metric does move
    assert abs(band["std"] / sigma_lin - 1.0) < 0.3  # 40 samples: the std itself scatters ≈ 11 %
    assert abs(band["median"] - _t90(D)) < 0.5 * sigma_lin
    assert (tmp_path / "out" / "uncertainty.json").is_file()
