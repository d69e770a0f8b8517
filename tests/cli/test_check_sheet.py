"""``hilbench check`` prints the BCU sheet against the plant: force gain plant/sheet per bogie."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hilbench.paths import CONFIG_DIR
from hilbench.system import load_system


def _ratios(out: str) -> list[float]:
    line = next(ln for ln in out.splitlines() if ln.startswith("BCU sheet vs plant"))
    return [float(v) for v in re.findall(r"B\d=([0-9.]+)", line)]


def _check(config: Path) -> str:
    r = subprocess.run(
        [sys.executable, "-m", "hilbench", "check", str(config)],
        capture_output=True,
        text=True,
        check=False,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_check_prints_the_plant_to_sheet_gain_per_bogie():
    system = load_system(CONFIG_DIR / "default.yaml")
    br = system.train.car(1).brake
    sheet = system.control.bcu_sheet.car_types["T"].rigging
    # hand: same μ table shape and nominal speed (40 km/h), same return spring
    mu_plant = br.friction_level * float(np.interp(40.0, br.friction_speed_kmh, br.friction_coefficient))
    hand = mu_plant * br.lever_ratio * br.lever_efficiency / (sheet.shoe_mu * sheet.lever_ratio_efficiency)
    ratios = _ratios(_check(CONFIG_DIR / "default.yaml"))
    assert len(ratios) == 6
    assert ratios == pytest.approx([hand] * 6, abs=0.0006)


def test_a_sheet_that_states_the_plant_reads_one(tmp_path: Path):
    cfg = tmp_path / "exact.yaml"
    sheet = "{rigging: {lever_ratio_efficiency: 1.35}}"
    cfg.write_text(
        f"extends: {CONFIG_DIR / 'default.yaml'}\n"
        "train:\n  car_types:\n    T: {brake: {friction_level: 1.0}}\n    Mc: {brake: {friction_level: 1.0}}\n"
        f"control:\n  bcu_sheet:\n    car_types:\n      T: {sheet}\n      Mc: {sheet}\n"
    )
    assert _ratios(_check(cfg)) == pytest.approx([1.0] * 6, abs=0.0006)
