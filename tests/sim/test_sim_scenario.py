"""Scenario schema: defaults, config resolution, tagged brake kinds and their validation."""

from __future__ import annotations

import pytest

from hilbench.errors import ConfigError
from hilbench.paths import DEFAULT_CONFIG, SCENARIO_DIR
from hilbench.sim.scenario import ConstantDeceleration, PressureProfile, load_scenario

BASE = "name: t\ninitial_speed_kmh: 50\n"


def load(tmp_path, text):
    f = tmp_path / "s.yaml"
    f.write_text(text)
    return load_scenario(f)


def test_embedded_scenario():
    sc = load_scenario(SCENARIO_DIR / "axle_load_80kmh.yaml")
    assert isinstance(sc.brake, ConstantDeceleration)
    assert (sc.initial_speed_kmh, sc.load_case, sc.brake.deceleration_m_s2) == (80.0, "AW0", 1.0)
    assert sc.config_path == DEFAULT_CONFIG and sc.step_s == 0.001 and sc.output_period_s == 0.01


def test_config_is_relative_to_the_scenario_file(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "c.yaml").write_text(f"extends: {DEFAULT_CONFIG}\n")
    sc = load(tmp_path, BASE + "config: sub/c.yaml\nbrake: {kind: constant_deceleration, deceleration_m_s2: 0.8}\n")
    assert sc.config_path == tmp_path / "sub" / "c.yaml"


def test_pressure_profile(tmp_path):
    text = BASE + (
        "brake:\n  kind: pressure_profile\n  time_s: [0, 1]\n"
        "  bc_pressure_kpa: [[0, 0, 0, 0, 0, 0], [300, 300, 300, 300, 300, 300]]\n"
    )
    sc = load(tmp_path, text)
    assert isinstance(sc.brake, PressureProfile) and sc.brake.ebrake_demand_kn is None
    assert sc.brake.bc_pressure_kpa[1] == (300.0,) * 6


@pytest.mark.parametrize(
    "text, message",
    [
        (BASE, "s.yaml: brake: missing key (expected a mapping with kind: one of constant_deceleration"),
        (BASE + "brake: 3\n", "s.yaml: brake: expected a mapping, got 3"),
        (
            BASE + "brake: {kind: pressure_profile, time_s: [0, 1], bc_pressure_kpa: [[0, 0, 0, 0, 0, 0]]}\n",
            "s.yaml: brake: bc_pressure_kpa: expected 2 rows (one per time_s), got 1",
        ),
        (
            BASE + "brake: {kind: pressure_profile, time_s: [1, 0], bc_pressure_kpa: [[0,0,0,0,0,0], [0,0,0,0,0,0]]}\n",
            "s.yaml: brake: time_s: expected strictly increasing times",
        ),
        (
            BASE + "brake: {kind: pressure_profile, time_s: [0], bc_pressure_kpa: [[0, 0, 0]]}\n",
            "s.yaml: brake.bc_pressure_kpa[0]: expected a list of 6 items, got 3",
        ),
        (
            BASE + "brake: {kind: pressure_profile, time_s: [0], bc_pressure_kpa: [[0, 0, 0, 0, 0, 2000]]}\n",
            "s.yaml: brake.bc_pressure_kpa[0][5]: expected a value <= 1000 kPa(g), got 2000.0",
        ),
        (
            BASE + "output_period_s: 0.0015\nbrake: {kind: constant_deceleration, deceleration_m_s2: 1}\n",
            "s.yaml: output_period_s: expected a whole multiple of step_s 0.001, got 0.0015",
        ),
        (
            BASE + "brake_initiation_time_s: 200\nbrake: {kind: constant_deceleration, deceleration_m_s2: 1}\n",
            "s.yaml: brake_initiation_time_s: expected < time_limit_s 120, got 200",
        ),
        (
            BASE + "adhesion: 0\nbrake: {kind: constant_deceleration, deceleration_m_s2: 1}\n",
            "s.yaml: adhesion: expected 'dry', 'wet' or a friction coefficient in (0, 1], got 0",
        ),
        (
            BASE + "adhesion: damp\nbrake: {kind: constant_deceleration, deceleration_m_s2: 1}\n",
            "s.yaml: adhesion: expected one of 'dry', 'wet' or a number, got 'damp'",
        ),
        (
            BASE + "load_case: AW5\nbrake: {kind: constant_deceleration, deceleration_m_s2: 1}\n",
            "s.yaml: load_case: expected one of 'AW0', 'AW1', 'AW2', 'AW3', got 'AW5'",
        ),
        (
            BASE + "brake: {kind: constant_deceleration, deceleration_m_s2: 1, distribution: random}\n",
            "s.yaml: brake.distribution: expected one of 'uniform', 'per_car', got 'random'",
        ),
    ],
)
def test_bad_scenarios(tmp_path, text, message):
    with pytest.raises(ConfigError) as e:
        load(tmp_path, text)
    assert str(e.value).startswith(f"{tmp_path}/{message}")
