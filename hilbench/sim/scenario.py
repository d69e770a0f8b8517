"""``hilbench sim`` scenario files: frozen schema and a strict loader with a tagged brake union.

A scenario is one run: initial speed, load case, track (gradient, adhesion), time base, and
``brake:`` — a mapping whose ``kind:`` selects a registered brake kind::

    brake: {kind: constant_deceleration, deceleration_m_s2: 1.0}

Brake kinds are listed in :data:`BRAKE_KINDS` as ``"module:Class"`` (imported lazily, so a
new kind is one line here plus its own module).  Each class has ``RUNNER = "module:Class"``
naming the run class that executes it (see :mod:`hilbench.sim.session`).  ``config`` is
relative to the scenario file that gives it (a base scenario in another folder, reached by
``extends:``, resolves against its own folder); omitted, it is the embedded ``configs/default.yaml``.
"""

from __future__ import annotations

import dataclasses
import importlib
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, Literal

from hilbench.config.loader import build, load_yaml, param
from hilbench.errors import ConfigError
from hilbench.paths import DEFAULT_CONFIG
from hilbench.physics.train_params import LoadCase, Track

__all__ = [
    "BRAKE_KINDS",
    "ConstantDeceleration",
    "PressureProfile",
    "Scenario",
    "brake_kind_class",
    "load_scenario",
    "resolve_object",
    "scenario_from_data",
]

BRAKE_KINDS: dict[str, str] = {
    "constant_deceleration": "hilbench.sim.scenario:ConstantDeceleration",
    "pressure_profile": "hilbench.sim.scenario:PressureProfile",
    "driver_demand": "hilbench.sim.driver_demand:DriverDemand",
}
"""Registered ``brake.kind`` values → ``"module:Class"`` of their frozen spec dataclass."""

MODEL_ONLY_RUNNER = "hilbench.sim.model_only:ModelOnlyRun"

Row6 = tuple[float, float, float, float, float, float]
Row3 = tuple[float, float, float]


def resolve_object(ref: str) -> Any:
    """Import ``"package.module:Name"`` and return the attribute."""
    module, _, name = ref.partition(":")
    return getattr(importlib.import_module(module), name)


def brake_kind_class(kind: str) -> type:
    return resolve_object(BRAKE_KINDS[kind])  # type: ignore[no-any-return]  # a "module:Class" registry entry


@dataclass(frozen=True, slots=True, kw_only=True)
class ConstantDeceleration:
    """Model-only: the brake chain is inverted every step so the train decelerates at the target.

    The friction-brake torque the target needs (M_eff·a − running resistance − gravity) is
    spread equally over the 12 axles (``uniform``: equal torque, so the couplers carry the
    mass differences) or per car by its own M_eff (``per_car``); each bogie gets the BC
    pressure that gives that torque at its current shoe μ_s(v).  No electric brake.
    """

    KIND: ClassVar[str] = "constant_deceleration"
    RUNNER: ClassVar[str] = MODEL_ONLY_RUNNER
    deceleration_m_s2: float = param(unit="m/s²", gt=0, le=3)
    rise_time_s: float = param(0.0, unit="s", ge=0, le=10, doc="linear ramp of the target after initiation")
    distribution: Literal["uniform", "per_car"] = "uniform"


@dataclass(frozen=True, slots=True, kw_only=True)
class PressureProfile:
    """Model-only: per-bogie BC pressure and per-car electric demand, piecewise linear in time.

    ``time_s`` counts from ``brake_initiation_time_s`` (before it: no brake); after the last
    point the last row holds.  ``bc_pressure_kpa``: one row of 6 gauge pressures (bogie 1..6)
    per time point; ``ebrake_demand_kn``: one row of 3 demands (car 1..3, at the rail) per
    time point, or omitted (no electric brake).
    """

    KIND: ClassVar[str] = "pressure_profile"
    RUNNER: ClassVar[str] = MODEL_ONLY_RUNNER
    time_s: tuple[float, ...] = param(unit="s", ge=0, le=3600)
    bc_pressure_kpa: tuple[Row6, ...] = param(unit="kPa(g)", ge=0, le=1000)
    ebrake_demand_kn: tuple[Row3, ...] | None = param(None, unit="kN", ge=0, le=500)

    def __post_init__(self) -> None:
        n = len(self.time_s)
        if n == 0:
            raise ValueError("time_s: expected at least one time point")
        if any(b <= a for a, b in zip(self.time_s, self.time_s[1:])):
            raise ValueError("time_s: expected strictly increasing times")
        if len(self.bc_pressure_kpa) != n:
            raise ValueError(f"bc_pressure_kpa: expected {n} rows (one per time_s), got {len(self.bc_pressure_kpa)}")
        if self.ebrake_demand_kn is not None and len(self.ebrake_demand_kn) != n:
            raise ValueError(f"ebrake_demand_kn: expected {n} rows (one per time_s), got {len(self.ebrake_demand_kn)}")


@dataclass(frozen=True, slots=True, kw_only=True)
class Scenario:
    """One ``hilbench sim`` run (see module docstring)."""

    name: str
    config: str | None = param(None, doc="train/system config, relative to the scenario file")
    initial_speed_kmh: float = param(unit="km/h", ge=0, le=160)
    load_case: LoadCase = "AW0"
    gradient_permille: float = param(0.0, unit="‰", ge=-80, le=80, doc="> 0: uphill in the direction of travel")
    adhesion: Literal["dry", "wet"] | float = "dry"
    time_limit_s: float = param(120.0, unit="s", gt=0, le=3600)
    output_period_s: float = param(0.01, unit="s", gt=0, le=10)
    step_s: float = param(0.001, unit="s", gt=0, le=0.01)
    brake_initiation_time_s: float = param(1.0, unit="s", ge=0, le=3600)
    brake: Any = None
    """A registered brake-kind instance (:data:`BRAKE_KINDS`)."""

    def __post_init__(self) -> None:
        self.track  # noqa: B018  (validates the adhesion value)
        n = self.output_period_s / self.step_s
        if n < 1.0 - 1e-9 or abs(n - round(n)) > 1e-6:
            raise ValueError(
                f"output_period_s: expected a whole multiple of step_s {self.step_s:g}, got {self.output_period_s:g}"
            )
        if self.brake_initiation_time_s >= self.time_limit_s:
            raise ValueError(
                f"brake_initiation_time_s: expected < time_limit_s {self.time_limit_s:g}, "
                f"got {self.brake_initiation_time_s:g}"
            )
        if self.brake is None or getattr(type(self.brake), "KIND", None) not in BRAKE_KINDS:
            raise ValueError(f"brake: expected a mapping with kind: one of {', '.join(BRAKE_KINDS)}")

    @property
    def track(self) -> Track:
        return Track(gradient_permille=self.gradient_permille, adhesion=self.adhesion)

    @property
    def config_path(self) -> Path:
        return Path(self.config) if self.config is not None else DEFAULT_CONFIG


def load_scenario(path: str | Path) -> Scenario:
    """Load a scenario file strictly; ``config`` comes back as an absolute path.

    :raises ConfigError: one line ``FILE: key.path: expected ..., got ...``.
    """
    path = Path(path)
    data, origins = load_yaml(path)
    return scenario_from_data(data, origins, path)


def scenario_from_data(data: dict[str, Any], origins: Any, path: Path) -> Scenario:
    """:func:`load_scenario` on an already read (and possibly changed) mapping of file ``path``."""
    raw = data.get("brake")
    if raw is None:
        raise origins.error("brake", f"missing key (expected a mapping with kind: one of {', '.join(BRAKE_KINDS)})")
    if not isinstance(raw, dict):
        raise origins.error("brake", f"expected a mapping, got {raw!r}")
    kind = raw.get("kind")
    if kind not in BRAKE_KINDS:
        raise origins.error("brake.kind", f"expected one of {', '.join(repr(k) for k in BRAKE_KINDS)}, got {kind!r}")
    spec: object = build(brake_kind_class(kind), {k: v for k, v in raw.items() if k != "kind"}, "brake", origins)
    scenario = build(Scenario, {**data, "brake": spec}, "", origins)
    if scenario.config is not None:
        cfg = Path(scenario.config)
        # relative to the file that gave ``config:`` (a base scenario in another folder, via extends)
        cfg = cfg if cfg.is_absolute() else (Path(origins.file_of("config")).parent / cfg)
        # normalised, not resolved: a relative path stays relative, so errors name the file as given
        scenario = dataclasses.replace(scenario, config=os.path.normpath(cfg))
    if not scenario.config_path.is_file():
        raise ConfigError(f"{origins.file_of('config')}: config: file not found: {scenario.config_path}")
    return scenario
