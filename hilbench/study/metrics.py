"""A finished run's figures from its in-memory record: the brake test report's metrics.

The record a runner holds (``runner.recording()``, one row per output period) is wrapped
as the report's :class:`~hilbench.report.recording.Recording` with the summary a
``hilbench sim`` session would write, so a study's ``stopping_distance_m`` is the report's
``stopping_distance_m`` of that run, without writing or re-reading files.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from typing import Any

from hilbench.report.metrics import METRICS, evaluate
from hilbench.report.recording import Recording
from hilbench.report.requirements import Requirements, Verdict, judge
from hilbench.report.session import Signals
from hilbench.sim.recording import SimRecording
from hilbench.sim.scenario import Scenario
from hilbench.sim.summary import summarize

__all__ = ["run_figures", "run_summary"]

_INDEXED = re.compile(r"^(.*)_(\d+)$")


def run_summary(rec: SimRecording, scenario: Scenario, figures: bool = True) -> dict[str, Any]:
    """summary.json entries of the run (as :func:`hilbench.sim.session.run_loaded` writes them);
    ``figures=False``: only the facts the report's metrics read (mode, load case, adhesion, ...)."""
    s: dict[str, Any] = summarize(rec) if figures else {"stopped": rec.stopped}
    s.update(rec.meta)
    s.update(
        dict(
            scenario=scenario.name,
            brake_kind=type(scenario.brake).KIND,
            load_case=scenario.load_case,
            gradient_permille=scenario.gradient_permille,
            adhesion=scenario.adhesion,
            time_limit_s=scenario.time_limit_s,
            complete=True,
        )
    )
    return s


def _registry_names(names: Sequence[str]) -> list[str]:
    out: list[str] = []
    for n in names:
        base = n if n in METRICS else (m.group(1) if (m := _INDEXED.match(n)) and m.group(1) in METRICS else None)
        if base is not None and base not in out:
            out.append(base)
    return out


def run_figures(
    rec: SimRecording, scenario: Scenario, names: Sequence[str], reqs: Requirements | None
) -> tuple[dict[str, float | None], list[Verdict]]:
    """``names`` → value (None when not computable); verdicts when ``reqs`` is given.

    The report's Recording reads one figure of the summary, the brake initiation instant;
    the summary's own figures (:func:`~hilbench.sim.summary.summarize`, which computes the
    response times a second time) are computed only for a name the metric registry does
    not give."""
    summary = run_summary(rec, scenario, figures=False)
    t0 = rec.t_init_s
    summary["brake_initiation_time_s"] = float(t0) if math.isfinite(t0) else None  # as summarize() writes it
    cols = {n: rec.data[: rec.n_rows, i] for i, n in enumerate(rec.names)}
    settings = reqs.eval_settings() if reqs is not None else None
    r = Recording(Signals(cols), summary, None, settings)
    values = evaluate(r, list(METRICS) if reqs is not None else _registry_names(names))
    by_name = {mv.name: mv.value for mv in values}
    out: dict[str, float | None] = {}
    if any(n not in by_name for n in names):
        summary = run_summary(rec, scenario)
    for n in names:
        if n in by_name:
            out[n] = by_name[n]
        else:
            v = summary.get(n)
            out[n] = float(v) if isinstance(v, (int, float)) and v is not None else None
    verdicts = judge(reqs, r, values) if reqs is not None else []
    return out, verdicts
