"""A parameter pair the records cannot separate is reported as such, never silently fitted.

The BC wall heat exchange enters the EP model only as the product h·A (hilbench/physics/
pneumatics.py packs heat_transfer_w_m2k × wall_area_m2): any record constrains only the
product.
"""

from __future__ import annotations

import json

import hilbench.cli.main as cli
from hilbench.calibrate.synthetic import VALVE_TEST, synthetic_record

H = "ep_brake.brake_cylinder.heat_transfer_w_m2k"
A = "ep_brake.brake_cylinder.wall_area_m2"
D = "ep_brake.inlet_valve.orifice.diameter_m"


def test_product_of_two_parameters_is_reported_not_identifiable(tmp_path, capsys):
    record = tmp_path / "record.csv"
    synthetic_record(record, {H: 16.0, A: 0.08, D: 0.0028}, noise_fraction=0.01, seed=5)
    out = tmp_path / "cal"
    argv = [
        "calibrate",
        str(VALVE_TEST),
        "--record",
        str(record),
        "--out",
        str(out),
        "--fit",
        f"{H}=8:32",
        "--fit",
        f"{A}=0.04:0.16",
        "--fit",
        f"{D}=0.002:0.004",
    ]
    assert cli.main(argv) == 1  # the study cannot determine what it was asked for
    data = json.loads((out / "calibration.json").read_text())
    (null,) = data["not_identifiable"]
    assert set(null["parameters"]) == {H, A}
    assert "product" in null["words"]
    by_key = {p["key"]: p for p in data["parameters"]}
    for k in (H, A):
        assert by_key[k]["identifiable"] is False
        assert by_key[k]["fitted"] is None and by_key[k]["ci95"] is None
    assert by_key[D]["identifiable"] is True
    lo, hi = by_key[D]["ci95"]
    assert lo <= 0.0028 <= hi
    text = (out / "calibrated.yaml").read_text()
    assert "heat_transfer_w_m2k" not in text.split("extends:")[1] and "wall_area_m2" not in text.split("extends:")[1]
    assert "diameter_m" in text
    printed = capsys.readouterr().out
    assert "NOT IDENTIFIABLE" in printed and "only as their product" in printed
