"""The IntEnum families of hilbench.control.layout against their plain int constants (what the
numba kernels read), the bench DBC's value tables (an independent peer: cantools reads them) and
the scenario mode names."""

from __future__ import annotations

import re
import typing
from enum import IntEnum
from pathlib import Path

import cantools
import pytest

from hilbench.control import layout
from hilbench.sim.driver_demand import MODE_CODES, DemandStep

DBC = Path(layout.__file__).resolve().parents[1] / "data" / "dbc" / "hilbench.dbc"


@pytest.mark.parametrize(("enum", "prefix"), layout.INT_ENUMS, ids=lambda v: getattr(v, "__name__", v))
def test_module_int_constants_are_exactly_the_enum_members(enum: type[IntEnum], prefix: str) -> None:
    constants = {k: v for k, v in vars(layout).items() if k.startswith(prefix)}
    assert constants == {prefix + m.name: m.value for m in enum}
    # numba takes plain module-level ints as compile-time constants: no enum objects there
    assert all(type(v) is int for v in constants.values())


def test_every_int_enum_family_is_listed() -> None:
    families = {v for v in vars(layout).values() if isinstance(v, type) and issubclass(v, IntEnum) and v is not IntEnum}
    assert families == {e for e, _ in layout.INT_ENUMS}


def _snake(dbc_name: str) -> str:
    return re.sub(r"(?<!^)(?=[A-Z])", "_", dbc_name).upper()  # "ValveTest" -> "VALVE_TEST"


@pytest.mark.parametrize(
    ("enum", "frame_ids", "signal"),
    [
        (layout.Mode, (0x100, 0xF0), "Mode"),  # PC_TrainCmd, DRV_BrakeCtrl
        (layout.PwmValve, range(0x130, 0x136), "Valve"),  # PC_ValveTest_B1..B6
        (layout.WspState, range(0x200, 0x206), "Wsp"),  # BCU1..6 status
    ],
    ids=["Mode", "PwmValve", "WspState"],
)
def test_enum_names_and_values_match_the_dbc_value_tables(
    enum: type[IntEnum], frame_ids: typing.Iterable[int], signal: str
) -> None:
    db = cantools.database.load_file(DBC)
    for frame_id in frame_ids:
        choices = db.get_message_by_frame_id(frame_id).get_signal_by_name(signal).choices
        assert choices is not None
        assert {int(v): _snake(str(name)) for v, name in choices.items()} == {m.value: m.name for m in enum}


def test_scenario_mode_names_map_to_the_mode_members_of_the_same_name() -> None:
    allowed = typing.get_args(typing.get_type_hints(DemandStep)["mode"])
    assert set(MODE_CODES) == set(allowed)
    for name, code in MODE_CODES.items():
        assert layout.Mode(code).name.lower() == name
