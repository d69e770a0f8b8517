"""Fixtures for the brake-control tests: the shipped control parameters and a typical brake chain."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from hilbench.config.loader import build, load_yaml
from hilbench.control import BogieRigging, BrakeChain, CarLoad, ControlParams, pack_control
from hilbench.control.layout import N_U, U_AIR_SPRING_PA, U_BLEND_VALID, U_INPUTS_VALID, U_V1_PRESSURE_PA
from hilbench.units import P_ATM_PA

CONFIGS = Path(__file__).resolve().parents[2] / "configs"

# Values of this test brake chain (independent of any config): 8" BC, i_r·η = 1.5·0.9,
# 2 tread units per wheelset, μ 0.30, Rbr = Rw = 0.42 m; car masses [S7]; air springs
# 340 / 630 kPa(g) at AW0 / AW3.
RIG = {
    "piston_area_m2": 0.0324,
    "return_spring_n": 1000.0,
    "lever_ratio": 1.5,
    "lever_efficiency": 0.9,
    "shoe_mu": 0.30,
    "brake_radius_m": 0.42,
    "wheel_radius_m": 0.42,
    "units_per_wheelset": 2,
}
P_AW0 = P_ATM_PA + 340e3
P_AW3 = P_ATM_PA + 630e3
MASS = {True: (33000.0, 53900.0), False: (31000.0, 50400.0)}  # motor, trailer: AW0, AW3


def with_changes(obj: Any, **changes: Any) -> Any:
    """dataclasses.replace on nested sections: with_changes(cp, valves__settle_s=0.1)."""
    direct = {k: v for k, v in changes.items() if "__" not in k}
    nested: dict[str, dict[str, Any]] = {}
    for k, v in changes.items():
        if "__" in k:
            head, tail = k.split("__", 1)
            nested.setdefault(head, {})[tail] = v
    for head, sub in nested.items():
        direct[head] = with_changes(getattr(obj, head), **sub)
    return dataclasses.replace(obj, **direct)


@pytest.fixture(scope="session")
def control_params(tmp_path_factory: pytest.TempPathFactory) -> ControlParams:
    """The shipped values: configs/control.yaml merged with configs/placeholders.yaml.

    The command dead time (a train-line property, calibrated to the field stop) is set to 0
    so the cycle-by-cycle tests see the BCU logic itself; test_command_delay covers it."""
    return with_changes(shipped_control_params(tmp_path_factory), demand__command_delay_s=0.0)


def shipped_control_params(tmp_path_factory: pytest.TempPathFactory) -> ControlParams:
    top = tmp_path_factory.mktemp("cfg") / "control_only.yaml"
    top.write_text(f"extends: [{CONFIGS / 'control.yaml'}, {CONFIGS / 'placeholders.yaml'}]\n")
    data, origins = load_yaml(top)
    return build(ControlParams, data["control"], "control", origins)


def make_chain(motor: tuple[bool, ...] = (True, False, True), **rig: float) -> BrakeChain:
    cars = tuple(
        CarLoad(
            is_motor=m, mass_aw0_kg=MASS[m][0], mass_aw3_kg=MASS[m][1], air_spring_aw0_pa=P_AW0, air_spring_aw3_pa=P_AW3
        )
        for m in motor
    )
    bogie = BogieRigging(**{**RIG, **rig})
    return BrakeChain(cars=cars, bogies=(bogie,) * (2 * len(motor)))


@pytest.fixture(scope="session")
def chain() -> BrakeChain:
    return make_chain()


@pytest.fixture
def packed(control_params: ControlParams, chain: BrakeChain) -> Callable[..., np.ndarray]:
    """packed(**changes) → p for the shipped params with nested changes (section__field=value)."""

    def make(**changes: Any) -> np.ndarray:
        return pack_control(with_changes(control_params, **changes), chain)

    return make


def base_inputs() -> np.ndarray:
    """A valid command slot with an AW0 load signal and a vented V1."""
    u = np.zeros(N_U)
    u[U_INPUTS_VALID] = 1.0
    u[U_AIR_SPRING_PA] = P_AW0
    u[U_V1_PRESSURE_PA] = P_ATM_PA
    u[U_BLEND_VALID] = 1.0
    return u


@pytest.fixture
def inputs() -> Callable[[], np.ndarray]:
    return base_inputs


@pytest.fixture
def change() -> Callable[..., Any]:
    return with_changes
