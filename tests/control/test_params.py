"""ControlParams/BrakeChain: the shipped config loads, [G] values sit in placeholders.yaml, bad values refused."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from hilbench.config.loader import field_docs, load_section, load_yaml
from hilbench.control import BogieRigging, BrakeChain, CarLoad, ControlParams
from hilbench.errors import ConfigError

CONFIGS = Path(__file__).resolve().parents[2] / "configs"


def _leaf_paths(data: dict, prefix: str = "") -> set[str]:
    out: set[str] = set()
    for k, v in data.items():
        path = f"{prefix}{k}"
        out |= _leaf_paths(v, path + ".") if isinstance(v, dict) else {path}
    return out


def test_default_config_has_a_complete_control_section():
    cp = load_section(ControlParams, CONFIGS / "default.yaml", "control")
    assert cp.demand.service_steps == 7 and cp.cycle_s == pytest.approx(0.01)


def test_guessed_values_live_in_placeholders_and_sourced_ones_in_control_yaml():
    sourced, _ = load_yaml(CONFIGS / "control.yaml")
    guessed, _ = load_yaml(CONFIGS / "placeholders.yaml")
    in_sourced = _leaf_paths(sourced["control"])
    in_guessed = {p for p in _leaf_paths(guessed["control"]) if not p.startswith("bcu_sheet.")}
    # the BCU parameter sheet is one document, kept whole in placeholders.yaml (sourced design
    # values and guesses side by side, each line tagged: test_sheet_lines_carry_unit_and_tag)
    docs = [d for d in field_docs(ControlParams) if not d[0].startswith("bcu_sheet.")]
    for path, _unit, source, _doc in docs:
        if source == "[G]":
            assert path in in_guessed and path not in in_sourced, path
        else:
            assert path in in_sourced and path not in in_guessed, path
    assert in_sourced | in_guessed == {p for p, *_ in docs}
    assert "bcu_sheet" in guessed["control"] and "bcu_sheet" not in sourced["control"]


def test_sheet_lines_carry_unit_and_tag():
    text = (CONFIGS / "placeholders.yaml").read_text().split("\n  bcu_sheet:\n", 1)[1]
    for line in text.splitlines():
        if (
            ":" in line
            and not line.strip().startswith("#")
            and not line.rstrip().endswith(":")
            and "motored:" not in line
        ):
            comment = line.split("#", 1)[1]
            assert any(t in comment for t in ("[G]", "[M]", "[S", "[C]")), line


def test_placeholder_lines_carry_unit_and_tag():
    text = (CONFIGS / "placeholders.yaml").read_text().split("\ncontrol:\n", 1)[1]
    text = text.split("\n  bcu_sheet:\n", 1)[0]  # the sheet: test_sheet_lines_carry_unit_and_tag
    for line in text.splitlines():
        if ":" in line and not line.strip().startswith("#") and not line.rstrip().endswith(":"):
            assert "[G]" in line.split("#", 1)[1], line


@pytest.mark.parametrize(
    "override, message",
    [
        ("valves: {lap_band_kpa: 9.0}", "control.valves: lap_band_kpa: expected < error_band_kpa"),
        ("blending: {fade_end_kmh: 12.0}", "control.blending: fade_end_kmh: expected < fade_start_kmh"),
        ("wsp: {safety_timer_s: -1}", "control.wsp.safety_timer_s: expected a value > 0 s"),
        ("valves: {min_pulse_s: 0.001}", "control: valves.min_pulse_s: expected >= cycle_s"),
        ("fallback: {stale_action: release}", "control.fallback.stale_action: expected one of"),
        ("demand: {emergency_decel_m_s2: 0.5}", "control.demand: emergency_decel_m_s2: expected >="),
        ("load: {mass_kg: 3}", "control.load.mass_kg: unknown key"),
        (
            "cycle_s: 0.005\n  blending: {ebrake_dead_time_s: 0.8}",  # 160 cycles: more than the request ring
            "control: blending.ebrake_dead_time_s: expected <= 0.49 s",
        ),
    ],
)
def test_bad_values_refused_with_key_path(tmp_path, override, message):
    top = tmp_path / "bad.yaml"
    top.write_text(f"extends: [{CONFIGS / 'control.yaml'}, {CONFIGS / 'placeholders.yaml'}]\ncontrol:\n  {override}\n")
    with pytest.raises(ConfigError) as e:
        load_section(ControlParams, top, "control")
    assert message in str(e.value)
    assert "\n" not in str(e.value)


def test_brake_chain_validates_at_construction():
    good = dict(
        piston_area_m2=0.0324,
        return_spring_n=1000.0,
        lever_ratio=1.5,
        lever_efficiency=0.9,
        shoe_mu=0.3,
        brake_radius_m=0.42,
        wheel_radius_m=0.42,
        units_per_wheelset=2,
    )
    with pytest.raises(ValueError, match="piston_area_m2: expected a value > 0"):
        BogieRigging(**{**good, "piston_area_m2": -1.0})
    with pytest.raises(ValueError, match="lever_efficiency: expected a value <= 1"):
        BogieRigging(**{**good, "lever_efficiency": 1.2})
    car = CarLoad(is_motor=False, mass_aw0_kg=31e3, mass_aw3_kg=50.4e3, air_spring_aw0_pa=4e5, air_spring_aw3_pa=7e5)
    with pytest.raises(ValueError, match="mass_aw3_kg: expected > mass_aw0_kg"):
        dataclasses.replace(car, mass_aw3_kg=30e3)
    with pytest.raises(ValueError, match="bogies: expected 2"):
        BrakeChain(cars=(car,), bogies=(BogieRigging(**good),))
    # the force gain is n·μ·η·i·Rbr/Rw: 4 units × 0.3 × 0.9 × 1.5 × (0.25/0.42) for a disc bogie
    disc = BogieRigging(**{**good, "brake_radius_m": 0.25})
    assert disc.force_gain == pytest.approx(4 * 0.3 * 0.9 * 1.5 * 0.25 / 0.42)
