"""Study files: a base scenario, parameters to vary, a design, the metrics to collect.

::

    scenario: ../configs/scenarios/ep_compound_45kmh.yaml   # relative to the study file
    design: {kind: lhs, samples: 1000, seed: 1}   # grid, list, lhs, sobol, saltelli, morris
    parameters:
      ep_brake.inlet_valve.orifice.diameter_m: {low: 0.002, high: 0.004}
      ep_brake.output_chamber.volume_m3: {low: 1.0e-4, high: 3.0e-4, dist: log_uniform}
      scenario.initial_speed_kmh: {dist: normal, mean: 45, sd: 2}
    metrics: [stopping_distance_m, equivalent_response_time_s, bc_build_up_time_s_3]
    objectives: {bc_build_up_time_s_3: minimize, stopping_distance_m: minimize}
    constraints: {bc_overshoot_pct_3: {max: 10}, max_jerk_m_s3: {max: 0.75}}
    chunk_size: 64          # variants stepped together by one task
    requirements: FILE      # optional: verdict counts per run (campaigns)

Key paths as for ``hilbench sweep --set``: ``train.…``, ``ep_brake.…``, ``control.…`` of the
scenario's config, ``scenario.…`` of the scenario file.  Ranges: ``dist: uniform`` (default,
``low``/``high``), ``log_uniform`` (``low``/``high`` > 0) or ``normal`` (``mean``/``sd``,
optionally truncated to ``low``/``high``).  ``grid`` takes ``values: [...]`` or ``{low, high,
levels}`` per parameter (cartesian product); ``list`` takes ``runs: [{key: value, ...}, ...]``.
Everything is checked here and by building the extreme variants before the first run.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hilbench.config.loader import load_yaml
from hilbench.errors import ConfigError
from hilbench.sim.key_targets import first_overlap, parse_target
from hilbench.sim.overrides import Key

__all__ = [
    "DESIGN_KINDS",
    "DISTS",
    "SUMMARY_METRICS",
    "DesignSpec",
    "ParamSpec",
    "StudySpec",
    "check_metric",
    "load_study",
    "study_from_data",
]

DESIGN_KINDS = ("grid", "list", "lhs", "sobol", "saltelli", "morris")
DISTS = ("uniform", "log_uniform", "normal")
SUMMARY_METRICS = ("stopped", "stopping_time_s", "initial_speed_m_s")
"""summary.json figures besides the report's metrics (``hilbench.report.metrics.METRICS``)."""
_TOP = (
    "scenario",
    "design",
    "parameters",
    "runs",
    "metrics",
    "objectives",
    "constraints",
    "chunk_size",
    "requirements",
    "name",
)
_INDEXED = re.compile(r"^(.*)_(\d+)$")


@dataclass(frozen=True, slots=True)
class ParamSpec:
    text: str
    key: Key
    in_scenario: bool
    dist: str = "uniform"
    low: float | None = None
    high: float | None = None
    mean: float | None = None
    sd: float | None = None
    values: tuple[Any, ...] = ()

    def _bounds(self) -> tuple[float, float]:
        if self.low is None or self.high is None:
            raise ConfigError(f"{self.key}: {self.dist} range without low/high")
        return self.low, self.high

    def from_unit(self, u: float) -> float:
        """The value at unit-cube coordinate ``u`` ∈ [0, 1] (inverse CDF of the distribution)."""
        if self.dist == "uniform":
            low, high = self._bounds()
            return low + u * (high - low)
        if self.dist == "log_uniform":
            low, high = self._bounds()
            return math.exp(math.log(low) + u * (math.log(high) - math.log(low)))
        from scipy.stats import norm

        if self.mean is None or self.sd is None:
            raise ConfigError(f"{self.key}: {self.dist} range without mean/sd")
        lo = 0.0 if self.low is None else float(norm.cdf(self.low, self.mean, self.sd))
        hi = 1.0 if self.high is None else float(norm.cdf(self.high, self.mean, self.sd))
        q = min(max(lo + u * (hi - lo), 1e-12), 1.0 - 1e-12)
        return float(norm.ppf(q, self.mean, self.sd))

    def extremes(self) -> tuple[Any, ...]:
        """Values the validation builds before the first run (range ends, or every listed value)."""
        if self.values:
            return self.values
        return (self.from_unit(0.0), self.from_unit(1.0))


@dataclass(frozen=True, slots=True)
class DesignSpec:
    kind: str
    samples: int = 0
    seed: int = 0
    levels: int = 4
    """Morris grid levels."""
    second_order: bool = False
    """Saltelli: also the second-order indices (N·(2D+2) runs instead of N·(D+2))."""


@dataclass(frozen=True, slots=True)
class StudySpec:
    path: str
    name: str
    scenario: str
    design: DesignSpec
    params: tuple[ParamSpec, ...]
    metrics: tuple[str, ...]
    runs: tuple[dict[str, Any], ...] = ()
    objectives: tuple[tuple[str, str], ...] = ()
    constraints: tuple[tuple[str, float | None, float | None], ...] = ()
    chunk_size: int = 64
    requirements: str | None = None
    labels: tuple[str, ...] = ()
    """Per-run labels (list designs built by a campaign): a ``label`` column in the table."""
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def param_names(self) -> tuple[str, ...]:
        return tuple(p.text for p in self.params)


def _err(path: str | Path, where: str, msg: str) -> ConfigError:
    return ConfigError(f"{path}: {where}: {msg}")


def _num(path: str, where: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
        raise _err(path, where, f"expected a finite number, got {v!r}")
    return float(v)


def metric_names() -> list[str]:
    from hilbench.report.metrics import METRICS

    return sorted([*METRICS, *SUMMARY_METRICS])


def check_metric(path: str, where: str, name: Any) -> str:
    """A metric name of the report (``bc_build_up_time_s_3`` = index 3 of a per-bogie metric)."""
    known = metric_names()
    if isinstance(name, str):
        if name in known:
            return name
        m = _INDEXED.match(name)
        if m and m.group(1) in known:
            return name
    raise _err(
        path,
        where,
        f"unknown metric {name!r} (expected one of: {', '.join(known)}; per-bogie/per-car "
        "metrics with _N, e.g. bc_build_up_time_s_3)",
    )


def _param(path: str, text: Any, raw: Any, kind: str) -> ParamSpec:
    where = f"parameters.{text}"
    if not isinstance(text, str):
        raise _err(path, "parameters", f"expected key paths as keys, got {text!r}")
    try:
        key, in_scenario = parse_target(text, "the study")
    except ValueError as e:
        raise _err(path, where, str(e)) from None
    if isinstance(raw, list):
        raw = {"values": raw}
    if not isinstance(raw, dict):
        raise _err(path, where, f"expected a mapping such as {{low: 0.002, high: 0.004}}, got {raw!r}")
    allowed = {"low", "high", "dist", "mean", "sd", "values", "levels"}
    bad = sorted(set(raw) - allowed)
    if bad:
        raise _err(path, f"{where}.{bad[0]}", f"unknown key (expected one of: {', '.join(sorted(allowed))})")
    if "values" in raw:
        vals = raw["values"]
        if kind != "grid":
            raise _err(
                path,
                f"{where}.values",
                f"a {kind} design samples ranges: expected low/high (values: is for a grid design)",
            )
        if not isinstance(vals, list) or not vals:
            raise _err(path, f"{where}.values", f"expected a non-empty list, got {vals!r}")
        if len({repr(v) for v in vals}) != len(vals):
            raise _err(path, f"{where}.values", f"expected distinct values, got {vals!r}")
        return ParamSpec(text, key, in_scenario, values=tuple(vals))
    dist = raw.get("dist", "uniform")
    if dist not in DISTS:
        raise _err(path, f"{where}.dist", f"expected one of {', '.join(DISTS)}, got {dist!r}")
    low = _num(path, f"{where}.low", raw["low"]) if "low" in raw else None
    high = _num(path, f"{where}.high", raw["high"]) if "high" in raw else None
    if dist == "normal":
        if "mean" not in raw or "sd" not in raw:
            raise _err(path, where, "a normal distribution needs mean and sd")
        mean, sd = _num(path, f"{where}.mean", raw["mean"]), _num(path, f"{where}.sd", raw["sd"])
        if sd <= 0:
            raise _err(path, f"{where}.sd", f"expected sd > 0, got {sd:g}")
        if low is not None and high is not None and not low < high:
            raise _err(path, where, f"empty range: expected low < high, got low {low:g}, high {high:g}")
        return ParamSpec(text, key, in_scenario, dist, low, high, mean, sd)
    if low is None or high is None:
        raise _err(path, where, f"a {dist} range needs low and high")
    if not low < high:
        raise _err(path, where, f"empty range: expected low < high, got low {low:g}, high {high:g}")
    if dist == "log_uniform" and low <= 0:
        raise _err(path, f"{where}.low", f"a log_uniform range needs low > 0, got {low:g}")
    if kind == "grid":
        n = raw.get("levels")
        if not isinstance(n, int) or isinstance(n, bool) or n < 2:
            raise _err(path, where, f"a grid needs values: [...] or low/high with levels: N >= 2, got levels {n!r}")
        ps = ParamSpec(text, key, in_scenario, dist, low, high)
        return ParamSpec(text, key, in_scenario, values=tuple(ps.from_unit(i / (n - 1)) for i in range(n)))
    return ParamSpec(text, key, in_scenario, dist, low, high)


def _design(path: str, raw: Any) -> DesignSpec:
    if not isinstance(raw, dict):
        raise _err(path, "design", f"expected a mapping such as {{kind: lhs, samples: 100, seed: 1}}, got {raw!r}")
    bad = sorted(set(raw) - {"kind", "samples", "seed", "levels", "second_order"})
    if bad:
        raise _err(path, f"design.{bad[0]}", "unknown key (expected kind, samples, seed, levels, second_order)")
    kind = raw.get("kind")
    if kind not in DESIGN_KINDS:
        raise _err(path, "design.kind", f"expected one of {', '.join(DESIGN_KINDS)}, got {kind!r}")
    samples = raw.get("samples", 0)
    if kind not in ("grid", "list") and (not isinstance(samples, int) or isinstance(samples, bool) or samples < 1):
        raise _err(path, "design.samples", f"expected an integer >= 1, got {samples!r}")
    seed = raw.get("seed", 0)
    if not isinstance(seed, int) or isinstance(seed, bool):
        raise _err(path, "design.seed", f"expected an integer, got {seed!r}")
    levels = raw.get("levels", 4)
    if not isinstance(levels, int) or levels < 2:
        raise _err(path, "design.levels", f"expected an integer >= 2, got {levels!r}")
    return DesignSpec(kind, int(samples or 0), seed, levels, bool(raw.get("second_order", False)))


def study_from_data(data: dict[str, Any], path: str | Path, *, base_dir: Path | None = None) -> StudySpec:
    """Validate a study mapping (``path`` names the file in messages).

    :raises ConfigError: one line naming the file and key, and what was expected.
    """
    path = str(path)
    base_dir = base_dir or Path(path).parent
    bad = [k for k in data if k not in _TOP]
    if bad:
        raise _err(path, str(bad[0]), f"unknown key (expected one of: {', '.join(_TOP)})")
    if "scenario" not in data or not isinstance(data["scenario"], str):
        raise _err(path, "scenario", "expected the base scenario file (relative to the study file)")
    scen = Path(data["scenario"])
    scen = (scen if scen.is_absolute() else base_dir / scen).resolve()
    if not scen.is_file():
        raise _err(path, "scenario", f"file not found: {scen}")
    design = _design(path, data.get("design"))
    raw_params = data.get("parameters") or {}
    if not isinstance(raw_params, dict):
        raise _err(path, "parameters", f"expected a mapping of key path -> range, got {raw_params!r}")
    runs: tuple[dict[str, Any], ...] = ()
    if design.kind == "list":
        if raw_params:
            raise _err(path, "parameters", "a list design takes its values from runs: (remove parameters:)")
        raw_runs = data.get("runs")
        if not isinstance(raw_runs, list) or not raw_runs or not all(isinstance(r, dict) and r for r in raw_runs):
            raise _err(path, "runs", "expected a non-empty list of mappings {key.path: value, ...}")
        texts: list[str] = []
        for r in raw_runs:
            texts += [k for k in r if k not in texts]
        for i, r in enumerate(raw_runs):
            missing = [k for k in texts if k not in r]
            if missing:
                raise _err(path, f"runs[{i}]", f"every run sets the same keys: missing {missing[0]}")
        params = tuple(_list_param(path, t) for t in texts)
        runs = tuple(dict(r) for r in raw_runs)
    else:
        if "runs" in data:
            raise _err(path, "runs", f"only a list design takes runs: (design.kind is {design.kind})")
        if not raw_params:
            raise _err(path, "parameters", "expected at least one parameter to vary")
        params = tuple(_param(path, t, r, design.kind) for t, r in raw_params.items())
    clash = first_overlap([(p.key, p.in_scenario) for p in params])
    if clash is not None:
        a, b = params[clash[0]], params[clash[1]]
        raise _err(path, f"parameters.{a.text}", f"overlaps {b.text} (each key once)")
    if design.kind in ("saltelli", "morris") and len(params) < 2:
        raise _err(path, "parameters", f"a {design.kind} design needs at least two parameters")
    metrics = data.get("metrics")
    if not isinstance(metrics, list) or not metrics:
        raise _err(path, "metrics", "expected a non-empty list of metric names")
    mets = tuple(check_metric(path, f"metrics[{i}]", m) for i, m in enumerate(metrics))
    objectives: list[tuple[str, str]] = []
    raw_obj = data.get("objectives") or {}
    if not isinstance(raw_obj, dict):
        raise _err(path, "objectives", f"expected a mapping metric: minimize|maximize, got {raw_obj!r}")
    for m, sense in raw_obj.items():
        check_metric(path, f"objectives.{m}", m)
        if sense not in ("minimize", "maximize"):
            raise _err(path, f"objectives.{m}", f"expected minimize or maximize, got {sense!r}")
        objectives.append((m, sense))
    constraints: list[tuple[str, float | None, float | None]] = []
    raw_con = data.get("constraints") or {}
    if not isinstance(raw_con, dict):
        raise _err(path, "constraints", f"expected a mapping metric: {{max: ...}}, got {raw_con!r}")
    for m, lim in raw_con.items():
        check_metric(path, f"constraints.{m}", m)
        if not isinstance(lim, dict) or not lim or set(lim) - {"min", "max"}:
            raise _err(path, f"constraints.{m}", f"expected a mapping with min and/or max, got {lim!r}")
        lo = _num(path, f"constraints.{m}.min", lim["min"]) if "min" in lim else None
        hi = _num(path, f"constraints.{m}.max", lim["max"]) if "max" in lim else None
        constraints.append((m, lo, hi))
    extra_metrics = [m for m, _ in objectives] + [m for m, _, _ in constraints]
    mets = tuple(dict.fromkeys([*mets, *extra_metrics]))
    chunk = data.get("chunk_size", 64)
    if not isinstance(chunk, int) or isinstance(chunk, bool) or chunk < 1:
        raise _err(path, "chunk_size", f"expected an integer >= 1, got {chunk!r}")
    req = data.get("requirements")
    if req is not None:
        if not isinstance(req, str):
            raise _err(path, "requirements", f"expected a file name, got {req!r}")
        rp = Path(req)
        req = str((rp if rp.is_absolute() else base_dir / rp).resolve())
        if not Path(req).is_file():
            raise _err(path, "requirements", f"file not found: {req}")
    name = data.get("name") or Path(path).stem
    return StudySpec(
        path=path,
        name=str(name),
        scenario=str(scen),
        design=design,
        params=params,
        metrics=mets,
        runs=runs,
        objectives=tuple(objectives),
        constraints=tuple(constraints),
        chunk_size=chunk,
        requirements=req,
    )


def _list_param(path: str, text: str) -> ParamSpec:
    spec = _param(path, text, {"values": [0]}, "grid")
    return ParamSpec(spec.text, spec.key, spec.in_scenario)


def load_study(path: str | Path) -> StudySpec:
    """Read and validate a study file.

    :raises ConfigError: one line naming the file and key, and what was expected (exit code 2).
    """
    data, _ = load_yaml(path)
    return study_from_data(data, path)
