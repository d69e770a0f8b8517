"""ep_brake parameters: meaningless values refused at load time with the key path (golden)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from hilbench.config.loader import load_section, load_yaml
from hilbench.errors import ConfigError
from hilbench.paths import DEFAULT_CONFIG
from hilbench.physics.pneumatic_params import EpBrakeParams


def load_with(tmp_path: Path, override: dict[str, Any]) -> EpBrakeParams:
    """The default ep_brake section with ``override`` merged in, as one stand-alone file
    (YAML accepts JSON), so every message names that file."""
    data, _ = load_yaml(DEFAULT_CONFIG)
    section = data["ep_brake"]
    for key, value in override.items():
        *parents, leaf = key.split(".")
        node = section
        for k in parents:
            node = node[k]
        node[leaf] = value
    f = tmp_path / "bad.yaml"
    f.write_text(json.dumps({"ep_brake": section}, indent=1))
    return load_section(EpBrakeParams, f, "ep_brake")


def test_default_config_loads() -> None:
    prm = load_section(EpBrakeParams, DEFAULT_CONFIG, "ep_brake")
    assert prm.brake_cylinder.mode == "bench" and prm.brake_cylinder.count == 2


@pytest.mark.parametrize(
    "override, message",
    [
        (
            {"supply.initial_pressure_pa": 90000.0},
            "ep_brake.supply.initial_pressure_pa: expected a value > 101325 Pa, got 90000.0",
        ),
        (
            {"supply.main_pipe_pressure_pa": 100000.0},
            "ep_brake.supply.main_pipe_pressure_pa: expected a value > 101325 Pa, got 100000.0",
        ),
        ({"output_chamber.volume_m3": 0}, "ep_brake.output_chamber.volume_m3: expected a value > 0 m3, got 0.0"),
        ({"supply.volume_m3": 0.0}, "ep_brake.supply.volume_m3: expected a value > 0 m3, got 0.0"),
        ({"tube.diameter_m": -0.002}, "ep_brake.tube.diameter_m: expected a value > 0 m, got -0.002"),
        (
            {"inlet_valve.orifice.sonic_conductance_m3_s_pa": 1.5e-8},
            "ep_brake.inlet_valve.orifice: give either sonic_conductance_m3_s_pa or diameter_m + "
            "discharge_coefficient, not both",
        ),
        (
            {"exhaust_valve.dead_time_s": -0.01},
            "ep_brake.exhaust_valve.dead_time_s: expected a value >= 0 s, got -0.01",
        ),
        (
            {"brake_cylinder.mode": "vehicle", "brake_cylinder.piston": None},
            "ep_brake.brake_cylinder: piston: missing (needed in vehicle mode)",
        ),
        ({"supply.charging_choke": None}, "ep_brake.supply: charging_choke: missing (needed in recharged mode)"),
        (
            {"tube.critical_pressure_ratio": 0.9995},
            "ep_brake: tube.critical_pressure_ratio: expected a value below laminar_pressure_ratio 0.999, got 0.9995",
        ),
        (
            {"brake_cylinder.mode": "rigid"},
            "ep_brake.brake_cylinder.mode: expected one of 'bench', 'vehicle', got 'rigid'",
        ),
        (
            {"output_chamber.volume_l": 0.1},
            "ep_brake.output_chamber.volume_l: unknown key (expected one of: volume_m3, wall_area_m2, "
            "heat_transfer_w_m2k)",
        ),
    ],
)
def test_meaningless_values_are_refused_with_the_key_path(
    tmp_path: Path, override: dict[str, Any], message: str
) -> None:
    with pytest.raises(ConfigError) as e:
        load_with(tmp_path, override)
    assert str(e.value) == f"{tmp_path / 'bad.yaml'}: {message}"
