"""One simulation of a calibration's scenario with given parameter values, in memory.

Two kinds of scenario, as the verbs run them:

* a valve-test scenario (``hilbench valve-test``): one EP unit, PWM on the inlet; run for a
  fixed duration (the records' span) instead of "until 95 % of supply", so that every
  simulation has the same time base; signals at the 1 ms step;
* a ``hilbench sim`` scenario (closed loop or model only): the scenario's runner, to
  standstill or its time limit; signals at the output period.

Config values are changed as ``hilbench sweep`` changes them: valve tests on a copy of the
merged config mapping, built by the strict loader; sim scenarios through ``extends:``
override files (:mod:`hilbench.sim.overrides`) in a work folder, loaded as any config.
"""

from __future__ import annotations

import copy
import dataclasses
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hilbench.calibrate.fitparams import FitParam, FitSpec, resolve_fit
from hilbench.config.loader import build, load_yaml
from hilbench.config.resolved import resolve_config
from hilbench.errors import ConfigError, HilbenchError
from hilbench.sim import valve_test as vt
from hilbench.sim.overrides import Key, override_tree, write_override

__all__ = ["Model", "Sim", "SimModel", "ValveTestModel", "open_model"]


@dataclass(frozen=True, slots=True)
class Sim:
    """A simulation's signals (``t`` and one array per name) and its summary figures."""

    t: np.ndarray
    signals: dict[str, np.ndarray]
    summary: dict[str, Any]


def _set(data: Any, key: Key, value: float) -> None:
    node = data
    for part in key[:-1]:
        node = node[part]
    node[key[-1]] = value


class Model:
    """Common part: the scenario, its config, the fitted parameters."""

    kind = ""
    scenario_path: Path
    config_path: Path
    params: list[FitParam]

    def signal_names(self) -> tuple[str, ...]:
        raise NotImplementedError

    def span_s(self) -> tuple[float, float]:
        raise NotImplementedError

    def simulate(self, values: np.ndarray) -> Sim:
        raise NotImplementedError

    def set_duration(self, duration_s: float) -> None:
        """Simulate at least ``duration_s`` (valve tests run exactly that long)."""

    def validate(self) -> None:
        """Build the scenario with every parameter at its start and at each bound (no simulation).

        :raises ConfigError: a bound the loader refuses (one line naming the file and key).
        """
        x0 = np.array([p.start for p in self.params])
        self._build(x0)
        for i, p in enumerate(self.params):
            for v in (p.lo, p.hi):
                x = x0.copy()
                x[i] = v
                try:
                    self._build(x)
                except ConfigError as e:
                    raise ConfigError(f"--fit {p.path}: bound {v:g} is refused by the loader: {e}") from None

    def _build(self, values: np.ndarray) -> Any:
        raise NotImplementedError


class ValveTestModel(Model):
    kind = "valve_test"

    def __init__(self, scenario_path: Path, config_path: Path | None, specs: list[FitSpec]) -> None:
        self.scenario_path = Path(scenario_path)
        sc, _, resolved = vt.load_valve_test_scenario(self.scenario_path, config_path)
        self.scenario = sc
        self.resolved = resolved
        self.config_path = Path(resolved.path).resolve()
        self.sc_data, self.sc_origins = load_yaml(self.scenario_path)
        self.params = [self._resolve(s) for s in specs]
        self.duration_s = sc.max_duration_s

    def _resolve(self, s: FitSpec) -> FitParam:
        if s.in_scenario:
            return resolve_fit(s, self.sc_data, self.sc_origins.file_of, str(self.scenario_path))
        return resolve_fit(s, self.resolved.data, self.resolved.origins.file_of, str(self.config_path))

    def signal_names(self) -> tuple[str, ...]:
        return vt.COLUMNS

    def span_s(self) -> tuple[float, float]:
        return 0.0, self.scenario.max_duration_s

    def set_duration(self, duration_s: float) -> None:
        step = self.scenario.step_s
        self.duration_s = min(self.scenario.max_duration_s, round(duration_s / step) * step + step)

    def _build(self, values: np.ndarray) -> tuple[vt.ValveTestScenario, Any]:
        cfg = copy.deepcopy(self.resolved.data)
        sc_data = copy.deepcopy(self.sc_data) if any(p.in_scenario for p in self.params) else None
        for p, v in zip(self.params, values):
            _set(sc_data if p.in_scenario else cfg, p.key, float(v))
        sc = self.scenario if sc_data is None else build(vt.ValveTestScenario, sc_data, "", self.sc_origins)
        return sc, vt.ep_params_of(self.resolved, cfg)

    def simulate(self, values: np.ndarray) -> Sim:
        sc, ep = self._build(values)
        r = vt.run_valve_test(sc, ep, duration_s=self.duration_s)
        d = r.data
        return Sim(d[:, 0], {n: d[:, i] for i, n in enumerate(r.columns)}, _scalars(r.summary))


def _scalars(summary: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in summary.items() if isinstance(v, (int, float)) and not isinstance(v, bool)}


class SimModel(Model):
    """A ``hilbench sim`` scenario; each simulation loads its own override files from ``work``."""

    kind = "sim"

    def __init__(self, scenario_path: Path, config_path: Path | None, specs: list[FitSpec], work: Path) -> None:
        from hilbench.sim.scenario import load_scenario

        self.scenario_path = Path(scenario_path).absolute()
        base = load_scenario(self.scenario_path)
        if config_path is not None:
            base = dataclasses.replace(base, config=str(Path(config_path).absolute()))
        self.base = base
        self.config_path = base.config_path.absolute()
        self.resolved = resolve_config(self.config_path)
        self.sc_data, self.sc_origins = load_yaml(self.scenario_path)
        self.work = work
        self._n = 0
        self.params = [
            resolve_fit(s, self.sc_data, self.sc_origins.file_of, str(self.scenario_path))
            if s.in_scenario
            else resolve_fit(s, self.resolved.data, self.resolved.origins.file_of, str(self.config_path))
            for s in specs
        ]
        self._names: tuple[str, ...] | None = None

    def span_s(self) -> tuple[float, float]:
        return 0.0, self.base.time_limit_s

    def _build(self, values: np.ndarray) -> Any:
        from hilbench.sim.scenario import load_scenario, resolve_object
        from hilbench.study.sweep import SECTIONS_BY_RUNNER

        self._n += 1
        tag = f"{os.getpid()}-{self._n}"
        cfg_set = [(p.key, float(v)) for p, v in zip(self.params, values) if not p.in_scenario]
        sc_set = [(p.key, float(v)) for p, v in zip(self.params, values) if p.in_scenario]
        cfg_file = self.config_path
        if cfg_set:
            cfg_file = write_override(
                self.work / f"{tag}.config.yaml",
                self.config_path,
                override_tree(self.resolved.data, cfg_set, str(self.config_path)),
            )
        sc_file = write_override(
            self.work / f"{tag}.scenario.yaml",
            self.scenario_path,
            {"config": str(cfg_file), **override_tree(self.sc_data, sc_set, str(self.scenario_path))},
        )
        try:
            scenario = load_scenario(sc_file)
            ref = type(scenario.brake).RUNNER
            sections = SECTIONS_BY_RUNNER.get(ref, ())
            for p in self.params:
                if not p.in_scenario and sections and p.key[0] not in sections:
                    raise ConfigError(
                        f"--fit {p.path}: a brake.kind {type(scenario.brake).KIND} scenario reads only "
                        f"{', '.join(sections)} of its config, so this key changes nothing"
                    )
            runner = resolve_object(ref)(scenario)
        finally:
            for f in (sc_file, cfg_file if cfg_set else None):
                if f is not None:
                    Path(f).unlink(missing_ok=True)
        if self._names is None:
            self._names = tuple(runner.recording().names)
        return runner

    def signal_names(self) -> tuple[str, ...]:
        if self._names is None:
            self._build(np.array([p.start for p in self.params]))
        if not (self._names is not None):
            raise HilbenchError("internal error: expected self._names is not None")
        return self._names

    def simulate(self, values: np.ndarray) -> Sim:
        from hilbench.sim.summary import summarize

        runner = self._build(values)
        runner.run(lambda: False)
        rec = runner.recording()
        d = rec.data[: rec.n_rows]
        summary = summarize(rec)
        return Sim(d[:, rec.names.index("time_s")], {n: d[:, i] for i, n in enumerate(rec.names)}, _scalars(summary))


def open_model(scenario_path: Path, config_path: Path | None, specs: list[FitSpec], work: Path) -> Model:
    """The model of a valve-test or a ``sim`` scenario.

    :raises ConfigError: bad scenario, config or ``--fit`` (before any simulation).
    """
    if vt.is_valve_test_file(scenario_path):
        return ValveTestModel(scenario_path, config_path, specs)
    work.mkdir(parents=True, exist_ok=True)
    return SimModel(scenario_path, config_path, specs, work)
