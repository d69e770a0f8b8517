"""Requirements file (YAML) → pass / marginal / fail per criterion.

File layout (strict: unknown keys refused, every error one line naming file + key)::

    settings:                         # optional
      nominal_initial_speed_m_s: 22.22
      reference_stopping_distance_m: 180.0
      dry_adhesion_min: 0.16          # a numeric μ ≥ this counts as "dry" (needed by `adhesion:`)
    criteria:
      - id: service_mean_deceleration   # optional, default "<metric>"
        metric: mean_deceleration_m_s2  # a name in hilbench.report.metrics.METRICS
        mode: [service]                 # brake modes: every word must be in summary.json "mode"
                                        # ("service" matches "service, blended"); omitted = all
        load_case: [AW0, AW3]           # omitted = all
        scenario: ["stop_*"]            # fnmatch patterns on summary.json "scenario"
        min_demand_m_s2: 0.95           # applies only if the commanded deceleration reaches this
        adhesion: [dry]                 # rail condition classes (dry / wet / low); omitted = all
        index: [1, 2]                   # per-bogie/per-car metrics: which instances (default all)
        min: 0.8                        # and/or max, or max_abs (|value| ≤ max_abs)
        marginal: 0.05                  # band inside the limit that gives "marginal" (metric unit)
        required: true                  # metric not computable → fail (default: skipped)
        source: "[M] ..."               # where the limit comes from

Adhesion class of a session, from summary.json ``adhesion``: ``"dry"`` and ``"wet"`` as
written (the scenario's named rail conditions); a number μ (a fixed friction coefficient) is
``dry`` when μ ≥ ``settings.dry_adhesion_min`` and ``low`` below it; a session without the key
is ``dry`` (the scenario default).

Verdict: ``fail`` outside a limit; ``marginal`` inside but closer than ``marginal`` to
it; ``pass`` otherwise; ``skipped`` when the metric could not be computed (``fail``
if ``required``).  Margin = distance to the nearest limit in the metric's unit,
positive inside.
"""

from __future__ import annotations

import fnmatch
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from hilbench.config.loader import build, load_yaml, param
from hilbench.errors import ConfigError
from hilbench.report.metrics import METRICS, MetricValue
from hilbench.report.recording import EvalSettings, Recording

__all__ = [
    "Criterion",
    "Requirements",
    "Verdict",
    "load_requirements",
    "judge",
    "applicable",
    "not_applicable",
    "not_applicable_reason",
    "adhesion_class",
    "ADHESION_CLASSES",
]

Status = Literal["pass", "marginal", "fail", "skipped"]
#: Rail-condition classes a criterion can select with ``adhesion:``.
ADHESION_CLASSES = ("dry", "wet", "low")


@dataclass(frozen=True, slots=True, kw_only=True)
class Settings:
    nominal_initial_speed_m_s: float | None = param(None, unit="m/s", gt=0, doc="v_nom for the corrected distance")
    reference_stopping_distance_m: float | None = param(None, unit="m", gt=0, doc="reference s for the WSP penalty")
    dry_adhesion_min: float | None = param(
        None, unit="1", gt=0, le=1, doc="a numeric adhesion μ at or above this is class 'dry', below 'low'"
    )


@dataclass(frozen=True, slots=True, kw_only=True)
class Criterion:
    metric: str
    id: str = ""
    mode: tuple[str, ...] | str = ()
    load_case: tuple[str, ...] | str = ()
    scenario: tuple[str, ...] | str = ()
    min_demand_m_s2: float | None = param(None, unit="m/s²", ge=0)
    adhesion: tuple[str, ...] | str = ()
    index: tuple[int, ...] = ()
    min: float | None = None
    max: float | None = None
    max_abs: float | None = param(None, ge=0)
    marginal: float = param(0.0, ge=0)
    required: bool = False
    source: str = ""

    def __post_init__(self) -> None:
        for f in ("mode", "load_case", "scenario", "adhesion"):
            v = getattr(self, f)
            if isinstance(v, str):
                object.__setattr__(self, f, (v,))
        bad = [a for a in self.adhesion if a not in ADHESION_CLASSES]
        if bad:
            raise ValueError(f"adhesion: expected classes from {', '.join(ADHESION_CLASSES)}, got {bad[0]!r}")
        if self.min is None and self.max is None and self.max_abs is None:
            raise ValueError("expected at least one limit (min, max or max_abs)")
        if self.max_abs is not None and (self.min is not None or self.max is not None):
            raise ValueError("max_abs cannot be combined with min/max")
        if self.min is not None and self.max is not None and self.min > self.max:
            raise ValueError(f"min ({self.min:g}) > max ({self.max:g})")
        if not self.id:
            object.__setattr__(self, "id", self.metric)

    def limit_text(self, unit: str) -> str:
        unit = "" if unit == "1" else unit
        if self.max_abs is not None:
            return f"|x| ≤ {self.max_abs:g} {unit}"
        parts = []
        if self.min is not None:
            parts.append(f"≥ {self.min:g}")
        if self.max is not None:
            parts.append(f"≤ {self.max:g}")
        return (" and ".join(parts) + f" {unit}").rstrip()


@dataclass(frozen=True, slots=True, kw_only=True)
class Requirements:
    criteria: tuple[Criterion, ...]
    settings: Settings = Settings()
    path: str = ""

    def eval_settings(self, **extra: object) -> EvalSettings:
        return EvalSettings(
            nominal_initial_speed_m_s=self.settings.nominal_initial_speed_m_s,
            reference_stopping_distance_m=self.settings.reference_stopping_distance_m,
            **extra,  # type: ignore[arg-type]  # extra: the optional settings by name, each checked when parsed
        )


@dataclass(frozen=True, slots=True, kw_only=True)
class _File:
    criteria: tuple[Criterion, ...]
    settings: Settings = Settings()


def load_requirements(path: str | Path) -> Requirements:
    """Load and check a requirements file; unknown metric names are refused."""
    data, origins = load_yaml(path)
    f = build(_File, data, "", origins)
    uses = [i for i, c in enumerate(f.criteria) if c.adhesion]
    if uses and f.settings.dry_adhesion_min is None:
        raise origins.error(
            f"criteria[{uses[0]}].adhesion",
            "needs settings.dry_adhesion_min (the μ from which a numeric adhesion counts as dry)",
        )
    for i, c in enumerate(f.criteria):
        if c.metric not in METRICS:
            raise origins.error(
                f"criteria[{i}].metric", f"unknown metric {c.metric!r} (known: {', '.join(sorted(METRICS))})"
            )
    ids = [c.id for c in f.criteria]
    dup = sorted({x for x in ids if ids.count(x) > 1})
    if dup:
        raise ConfigError(f"{path}: criteria: duplicate id {dup[0]!r} (give each criterion a unique id)")
    return Requirements(criteria=f.criteria, settings=f.settings, path=str(path))


@dataclass(frozen=True, slots=True)
class Verdict:
    criterion: str  # criterion id (+ "_<index>" for per-index metrics)
    metric: str  # full metric name
    unit: str
    limit: str
    value: float | None
    margin: float | None
    status: Status
    message: str
    source: str


def _tokens(mode: str) -> set[str]:
    return {w for w in re.split(r"[\s,;+/]+", mode.lower()) if w}


def _mode_matches(want: str, mode: str) -> bool:
    """``want`` matches a session mode such as "service, blended" if all its words are in it."""
    w = _tokens(want)
    return bool(w) and w <= _tokens(mode)


def adhesion_class(adhesion: object, dry_adhesion_min: float | None) -> str:
    """Rail-condition class of summary.json ``adhesion`` (module docstring); "" if unclassifiable."""
    if adhesion is None:
        return "dry"
    if isinstance(adhesion, str):
        a = adhesion.strip().lower()
        return a if a in ("dry", "wet") else ""
    if isinstance(adhesion, (int, float)) and not isinstance(adhesion, bool) and np.isfinite(adhesion):
        if dry_adhesion_min is None:
            return ""
        return "dry" if float(adhesion) >= dry_adhesion_min else "low"
    return ""


def not_applicable_reason(c: Criterion, rec: Recording, dry_adhesion_min: float | None = None) -> str | None:
    """Why criterion ``c`` does not apply to this recording (mode, load case, scenario,
    adhesion, demand), or None if it applies.

    An adhesion condition never matches a session whose adhesion cannot be classified.
    """
    if c.mode and not any(_mode_matches(m, rec.mode) for m in c.mode):
        return f"mode {rec.mode or '(none)'!r} is not {' / '.join(c.mode)}"
    if c.load_case and rec.load_case.upper() not in {x.upper() for x in c.load_case}:
        return f"load case {rec.load_case or '(none)'} is not {' / '.join(c.load_case)}"
    if c.scenario and not any(fnmatch.fnmatchcase(rec.scenario, pat) for pat in c.scenario):
        return f"scenario {rec.scenario or '(none)'!r} does not match {' / '.join(c.scenario)}"
    if c.adhesion:
        cls = adhesion_class(rec.summary.get("adhesion"), dry_adhesion_min)
        if cls not in c.adhesion:
            return f"adhesion class {cls or '(unclassified)'} is not {' / '.join(c.adhesion)}"
    # Without the command signal the demand cannot be shown to be below the threshold:
    # the criterion applies (and a required one then fails for lack of data).
    if c.min_demand_m_s2 is not None and rec.has("brake_demand_m_s2"):
        peak = float(np.max(rec.col("brake_demand_m_s2")))
        if peak < c.min_demand_m_s2 - 1e-9:
            return f"commanded deceleration peaks at {peak:.3g} m/s² < {c.min_demand_m_s2:g} m/s²"
    return None


def applicable(c: Criterion, rec: Recording, dry_adhesion_min: float | None = None) -> bool:
    """Does criterion ``c`` apply to this recording? (:func:`not_applicable_reason` is None.)"""
    return not_applicable_reason(c, rec, dry_adhesion_min) is None


def not_applicable(reqs: Requirements, rec: Recording) -> list[tuple[str, str]]:
    """(criterion id, reason) for every criterion that does not apply to this recording."""
    out = []
    for c in reqs.criteria:
        why = not_applicable_reason(c, rec, reqs.settings.dry_adhesion_min)
        if why is not None:
            out.append((c.id, why))
    return out


def _judge_value(c: Criterion, v: float) -> tuple[Status, float]:
    if c.max_abs is not None:
        margin = c.max_abs - abs(v)
    else:
        margins = []
        if c.min is not None:
            margins.append(v - c.min)
        if c.max is not None:
            margins.append(c.max - v)
        margin = min(margins)
    if margin < 0:
        return "fail", margin
    if margin < c.marginal:
        return "marginal", margin
    return "pass", margin


def judge(reqs: Requirements, rec: Recording, values: list[MetricValue]) -> list[Verdict]:
    """One verdict per applicable criterion (per index for per-bogie metrics)."""
    by_metric: dict[str, list[MetricValue]] = {}
    for mv in values:
        by_metric.setdefault(mv.metric, []).append(mv)
    out: list[Verdict] = []
    for c in reqs.criteria:
        if not applicable(c, rec, reqs.settings.dry_adhesion_min):
            continue
        unit = METRICS[c.metric].unit
        limit = c.limit_text(unit)
        mvs = [mv for mv in by_metric.get(c.metric, []) if not c.index or mv.index in c.index]
        if not mvs:
            mvs = [MetricValue(c.metric, c.metric, None, None, unit, "not evaluated")]
        for mv in mvs:
            cid = c.id if mv.index is None else f"{c.id}_{mv.index}"
            if mv.value is None:
                st: Status = "fail" if c.required else "skipped"
                out.append(Verdict(cid, mv.name, unit, limit, None, None, st, f"not computed: {mv.reason}", c.source))
                continue
            status, margin = _judge_value(c, mv.value)
            u = "" if unit == "1" else f" {unit}"
            msg = f"measured {mv.value:.4g}{u}, limit {limit}, margin {margin:+.3g}{u}"
            out.append(Verdict(cid, mv.name, unit, limit, mv.value, margin, status, msg, c.source))
    return out
