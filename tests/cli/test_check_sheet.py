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


def _hand_emergency_targets_kpa_g(config: Path, load_case: str) -> list[float]:
    """By hand from the sheet: F = (1+ρ)·m·a_e/2 per bogie, p = (F/G + F_rs)/A_p with the sheet's
    force gain G = n·μ_s·i_r·η_r·Rbr/Rw, within the BC ceiling, kPa(g)."""
    from hilbench.system import brake_chain

    system = load_system(config)
    ctl, chain = system.control, brake_chain(system)
    out = []
    for b, rig in enumerate(chain.bogies):
        car = chain.cars[b // 2]
        rho = ctl.load.rotating_mass_factor_motor if car.is_motor else ctl.load.rotating_mass_factor_trailer
        m = car.mass_aw0_kg if load_case == "AW0" else car.mass_aw3_kg
        gain = (
            rig.units_per_wheelset * rig.wheelsets * rig.shoe_mu * rig.lever_ratio * rig.lever_efficiency
            * rig.brake_radius_m / rig.wheel_radius_m
        )  # fmt: skip
        p = ((1.0 + rho) * m * ctl.demand.emergency_decel_m_s2 / 2.0 / gain + rig.return_spring_n) / rig.piston_area_m2
        out.append(min(p * 1e-3, ctl.pressure.bc_max_kpa_g))
    return out


def _fail_safe(out: str) -> tuple[str, list[str]]:
    lines = out.splitlines()
    i = next(i for i, ln in enumerate(lines) if ln.startswith("fail-safe (BCU silent"))
    return lines[i], [ln for ln in lines[i + 1 :] if ln.startswith("  WARNING: a silent BCU")]


def test_check_compares_the_fail_safe_pressure_with_the_bcus_emergency_target():
    """configs/placeholders.yaml: the relay valve gives 300 kPa(g) at AW0, the BCUs' emergency
    targets there (by hand from the sheet) are higher: a bogie whose BCU goes silent brakes less
    than in emergency, and check says so."""
    line, warnings = _fail_safe(_check(CONFIG_DIR / "default.yaml"))
    for case, fs_kpa in (("AW0", 300), ("AW3", 450)):
        part = line.split(f"{case} {fs_kpa} vs ")[1].split(";")[0]
        shown = [float(v) for v in re.findall(r"B\d=([0-9.]+)", part)]
        assert shown == pytest.approx(_hand_emergency_targets_kpa_g(CONFIG_DIR / "default.yaml", case), abs=0.5)
    assert min(_hand_emergency_targets_kpa_g(CONFIG_DIR / "default.yaml", "AW0")) > 300.0
    assert len(warnings) == 1 and "B1, B2, B3, B4, B5, B6" in warnings[0]


def test_a_fail_safe_at_the_pressure_ceiling_brakes_no_less_than_emergency(tmp_path: Path):
    cfg = tmp_path / "fs.yaml"
    cfg.write_text(
        f"extends: {CONFIG_DIR / 'default.yaml'}\n"
        "ep_brake:\n  fail_safe: {pressure_aw0_kpa_g: 450.0, pressure_aw3_kpa_g: 450.0}\n"
    )
    line, warnings = _fail_safe(_check(cfg))
    assert line.count("AW0 450 vs") == 1 and warnings == []
