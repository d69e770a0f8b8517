from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import pytest

from hilbench.config.loader import build, load_config_file, param
from hilbench.errors import ConfigError


@dataclass(frozen=True, slots=True, kw_only=True)
class Inner:
    mass_kg: float = param(unit="kg", gt=0)
    kind: Literal["T", "M"] = "T"


@dataclass(frozen=True, slots=True, kw_only=True)
class Outer:
    name: str
    cars: tuple[Inner, ...]
    period_s: float = param(0.001, unit="s", gt=0)

    def __post_init__(self) -> None:
        if len(self.cars) == 0:
            raise ValueError("cars: expected at least one car")


def test_builds_nested(tmp_path):
    f = tmp_path / "a.yaml"
    f.write_text("name: x\ncars:\n  - {mass_kg: 3.0}\n  - {mass_kg: 4, kind: M}\n")
    o = load_config_file(Outer, f)
    assert o.cars[1].kind == "M" and o.cars[1].mass_kg == 4.0 and o.period_s == 0.001


@pytest.mark.parametrize(
    "text, expected",
    [
        ("name: x\ncars: [{mass_kg: -1}]\n", "a.yaml: cars[0].mass_kg: expected a value > 0 kg, got -1.0"),
        ("name: x\ncars: [{mass_kg: 1, colour: red}]\n", "a.yaml: cars[0].colour: unknown key"),
        ("name: x\n", "a.yaml: cars: missing key"),
        ("name: x\ncars: [{mass_kg: abc}]\n", "a.yaml: cars[0].mass_kg: expected a number, got 'abc'"),
        ("name: x\ncars: []\n", "a.yaml: cars: expected at least one car"),
        ("name: x\ncars: [{mass_kg: 1, kind: Q}]\n", "a.yaml: cars[0].kind: expected one of 'T', 'M', got 'Q'"),
        ("name: [x\n", "a.yaml: line 2, column 1: invalid YAML"),
    ],
)
def test_errors_name_file_and_key(tmp_path, text, expected):
    f = tmp_path / "a.yaml"
    f.write_text(text)
    with pytest.raises(ConfigError) as e:
        load_config_file(Outer, f)
    # one line: the full path of the file, then the key (or YAML position) and the problem
    assert str(e.value).startswith(f"{tmp_path}/{expected}"), str(e.value)
    assert "\n" not in str(e.value)


def test_extends_reports_origin_file(tmp_path):
    (tmp_path / "base.yaml").write_text("name: base\ncars: [{mass_kg: -2}]\n")
    (tmp_path / "top.yaml").write_text("extends: base.yaml\nperiod_s: 0.002\n")
    with pytest.raises(ConfigError, match=r"base\.yaml: cars\[0\]\.mass_kg"):
        load_config_file(Outer, tmp_path / "top.yaml")
    (tmp_path / "top.yaml").write_text("extends: base.yaml\ncars: [{mass_kg: 5}]\n")
    assert load_config_file(Outer, tmp_path / "top.yaml").cars[0].mass_kg == 5.0


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="file not found"):
        load_config_file(Outer, tmp_path / "nope.yaml")


def test_build_plain_dict():
    assert build(Inner, {"mass_kg": 2}).mass_kg == 2.0


def test_exponent_without_dot_is_a_number(tmp_path):
    f = tmp_path / "a.yaml"
    f.write_text("name: x\ncars: [{mass_kg: 1e3}]\nperiod_s: 2e-3\n")
    o = load_config_file(Outer, f)
    assert o.cars[0].mass_kg == 1000.0 and o.period_s == 0.002
