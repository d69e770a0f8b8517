"""A study run's scenario and system, built in memory from the base files plus its values.

The base scenario and config are read once per process; a run deep-copies only the
sections its parameters touch, sets the values at their key paths and builds them with
the same strict loader as ``hilbench sim`` (so a value outside a parameter's bounds is the
usual one-line error).  The mapping equals what ``extends:``-override files give
(:mod:`hilbench.sim.overrides`), which is how a kept run's folder is regenerated.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from pathlib import Path
from typing import Any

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

    def _section(self, sec: str) -> Any:
        if sec not in self._section_cache:
            self._section_cache[sec] = build(SECTIONS[sec], self.cfg_data[sec], sec, self.cfg_origins)
        return self._section_cache[sec]

    def build(self, values: Sequence[Any]) -> tuple[Scenario, SystemParams]:
        """:raises ConfigError: a value the loader refuses (the message names the file and key)."""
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
