"""A study run's scenario and system, built in memory from the base files plus its values.

The base scenario and config are read once per process.  A run's config values are set on
the already built base sections (``dataclasses.replace`` along the key path, each value
converted and bounds-checked by the loader's own field conversion, cross-field checks by the
dataclasses' ``__post_init__`` as the loader runs them); anything that path cannot take (list
items, a key missing in the base file, scenario keys, a value the checks refuse) goes through
the strict path: deep-copy the touched sections, set the values at their key paths and build
them with the same strict loader as ``hilbench sim`` (so a value outside a parameter's bounds
is the usual one-line error).  The first run a builder makes is built both ways and compared;
if they differ the builder keeps to the strict path.  The mapping equals what
``extends:``-override files give (:mod:`hilbench.sim.overrides`), which is how a kept run's
folder is regenerated.
"""

from __future__ import annotations

import copy
import dataclasses
import types
import typing
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from hilbench.config import loader
from hilbench.config.loader import build, load_yaml
from hilbench.control.params import ControlParams
from hilbench.errors import ConfigError
from hilbench.physics.pneumatic_params import EpBrakeParams
from hilbench.physics.train_params import TrainParams
from hilbench.sim.overrides import Key, format_key_path
from hilbench.sim.scenario import Scenario, resolve_object, scenario_from_data
from hilbench.study.spec import StudySpec
from hilbench.system import SystemParams

__all__ = ["VariantBuilder", "make_runner", "set_path"]

SECTIONS: dict[str, type] = {"train": TrainParams, "ep_brake": EpBrakeParams, "control": ControlParams}


def set_path(tree: Any, key: Key, value: Any, where: str) -> None:
    """Set ``tree[key...] = value`` in place (mappings created on the way; list items must exist)."""
    node = tree
    for i, k in enumerate(key[:-1]):
        nxt = key[i + 1]
        if isinstance(k, int):
            if not isinstance(node, list) or k >= len(node):
                raise ConfigError(f"{where}: {format_key_path(key[: i + 1])}: expected an existing list item")
            node = node[k]
            continue
        if not isinstance(node, dict):
            raise ConfigError(f"{where}: {format_key_path(key[:i])}: expected a mapping")
        if k not in node or node[k] is None:
            if isinstance(nxt, int):
                raise ConfigError(f"{where}: {format_key_path(key[: i + 1])}: expected a list in the base file")
            node[k] = {}
        node = node[k]
    last = key[-1]
    if isinstance(last, int):
        if not isinstance(node, list) or last >= len(node):
            raise ConfigError(f"{where}: {format_key_path(key)}: expected an existing list item")
        node[last] = value
    elif isinstance(node, dict):
        node[last] = value
    else:
        raise ConfigError(f"{where}: {format_key_path(key[:-1])}: expected a mapping")


class _NotFast(Exception):
    """The key path or value needs the strict loader."""


_FIELDS: dict[type, tuple[dict[str, Any], dict[str, Any]]] = {}


def _fields(cls: type) -> tuple[dict[str, Any], dict[str, Any]]:
    """(init fields by name, type hints) of a dataclass, cached (get_type_hints is slow)."""
    if cls not in _FIELDS:
        _FIELDS[cls] = ({f.name: f for f in dataclasses.fields(cls) if f.init}, typing.get_type_hints(cls))
    return _FIELDS[cls]


def replace_at(obj: Any, key: Key, value: Any, where: str, origins: Any) -> Any:
    """``obj`` (a built dataclass) with the field at ``key`` set to ``value``, converted and
    bounds-checked as the loader does (:raises _NotFast: anything else)."""
    name = key[0]
    if isinstance(name, int) or not dataclasses.is_dataclass(obj) or isinstance(obj, type):
        raise _NotFast(where)
    fields, hints = _fields(type(obj))
    if name not in fields:
        raise _NotFast(where)
    sub = f"{where}.{name}"
    if len(key) == 1:
        tp = hints[name]
        parts = typing.get_args(tp) if typing.get_origin(tp) in (typing.Union, types.UnionType) else (tp,)
        if any(dataclasses.is_dataclass(a) or typing.get_origin(a) in (list, tuple, dict) for a in parts):
            raise _NotFast(sub)  # only plain leaves here
        new = loader._convert(hints[name], value, sub, origins, fields[name].metadata)
    else:
        new = replace_at(getattr(obj, name), key[1:], value, sub, origins)
    try:
        return dataclasses.replace(obj, **{name: new})
    except (ValueError, TypeError) as e:
        raise _NotFast(sub) from e


class VariantBuilder:
    """Base files read once; :meth:`build` gives each run's (scenario, system)."""

    def __init__(self, spec: StudySpec) -> None:
        self.spec = spec
        self.scenario_path = Path(spec.scenario)
        self.sc_data, self.sc_origins = load_yaml(self.scenario_path)
        self.base_scenario = scenario_from_data(copy.deepcopy(self.sc_data), self.sc_origins, self.scenario_path)
        self.config_path = self.base_scenario.config_path
        self.cfg_data, self.cfg_origins = load_yaml(self.config_path)
        self.base_sections: dict[str, Any] = {}
        for sec, cls in SECTIONS.items():
            if sec not in self.cfg_data:
                raise self.cfg_origins.error(sec, f"missing section (expected a mapping for {cls.__name__})")
        self._section_cache: dict[str, Any] = {}
        self.fast: bool | None = None  # None: not compared with the strict path yet

    def _section(self, sec: str) -> Any:
        if sec not in self._section_cache:
            self._section_cache[sec] = build(SECTIONS[sec], self.cfg_data[sec], sec, self.cfg_origins)
        return self._section_cache[sec]

    def build(self, values: Sequence[Any]) -> tuple[Scenario, SystemParams]:
        """:raises ConfigError: a value the loader refuses (the message names the file and key)."""
        if self.fast is False or any(p.in_scenario for p in self.spec.params):
            return self.build_strict(values)
        try:
            system = self._build_fast(values)
        except (_NotFast, ConfigError):
            return self.build_strict(values)
        if self.fast is None:
            strict = self.build_strict(values)
            try:
                self.fast = bool(strict[1] == system)
            except Exception:  # noqa: BLE001 - not comparable: keep to the strict path
                self.fast = False
            return strict
        return self.base_scenario, system

    def _build_fast(self, values: Sequence[Any]) -> SystemParams:
        sections = {sec: self._section(sec) for sec in SECTIONS}
        for p, v in zip(self.spec.params, values):
            sec = str(p.key[0])
            if len(p.key) < 2 or sec not in sections:
                raise _NotFast(p.text)
            sections[sec] = replace_at(sections[sec], p.key[1:], v, sec, self.cfg_origins)
        return SystemParams(source=str(self.config_path), **sections)

    def build_strict(self, values: Sequence[Any]) -> tuple[Scenario, SystemParams]:
        """:meth:`build` through the strict loader for every touched section."""
        params = self.spec.params
        sc_set = [(p.key, v) for p, v in zip(params, values) if p.in_scenario]
        cfg_set = [(p.key, v) for p, v in zip(params, values) if not p.in_scenario]
        if sc_set:
            data = copy.deepcopy(self.sc_data)
            for key, v in sc_set:
                set_path(data, key, v, str(self.scenario_path))
            scenario = scenario_from_data(data, self.sc_origins, self.scenario_path)
            if scenario.config_path != self.config_path:
                raise ConfigError(f"{self.spec.path}: parameters: scenario.config cannot vary")
        else:
            scenario = self.base_scenario
        touched = {str(k[0]) for k, _ in cfg_set}
        sections = {}
        for sec in SECTIONS:
            if sec not in touched:
                sections[sec] = self._section(sec)
                continue
            data = copy.deepcopy(self.cfg_data[sec])
            for key, v in cfg_set:
                if key[0] == sec:
                    set_path(data, key[1:], v, str(self.config_path)) if len(key) > 1 else None
            sections[sec] = build(SECTIONS[sec], data, sec, self.cfg_origins)
        return scenario, SystemParams(source=str(self.config_path), **sections)


def make_runner(scenario: Scenario, system: SystemParams) -> Any:
    """The ``hilbench sim`` runner of the scenario's brake kind, on an already built system."""
    from hilbench.sim.closed_loop import ClosedLoopRun
    from hilbench.sim.model_only import ModelOnlyRun

    cls = resolve_object(type(scenario.brake).RUNNER)
    if cls is ClosedLoopRun:
        return ClosedLoopRun(scenario, system)
    if cls is ModelOnlyRun:
        return ModelOnlyRun(scenario, system.train)
    return cls(scenario)
