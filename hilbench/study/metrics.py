"""A finished run's figures from its in-memory record: the brake test report's metrics.

The record a runner holds (``runner.recording()``, one row per output period) is wrapped
as the report's :class:`~hilbench.report.recording.Recording` with the summary a
``hilbench sim`` session would write, so a study's ``stopping_distance_m`` is the report's
``stopping_distance_m`` of that run, without writing or re-reading files.

The figures a study usually asks for (:data:`FAST_NAMES`: stopping distance and time, v0,
mean deceleration, t_e, and per bogie the BC delay, build-up and plateau level) of a
closed-loop run come from :func:`stop_figures` instead: one compiled pass over the runner's
record (:mod:`hilbench.study.fast_metrics`) with the same definitions, no columns built.
"""

from __future__ import annotations

import inspect
import math
import re
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from hilbench.physics import train_layout as tl
from hilbench.report import metrics as rm
from hilbench.report import recording as rrec
from hilbench.report.metrics import METRICS, evaluate
from hilbench.report.recording import Recording
from hilbench.report.requirements import Requirements, Verdict, judge
from hilbench.report.session import Signals
from hilbench.sim.recording import EV_INITIATED, EV_T_INIT, SimRecording
from hilbench.sim.scenario import Scenario
from hilbench.sim.summary import summarize
from hilbench.study import fast_metrics as fm
from hilbench.units import P_ATM_PA

__all__ = ["FAST_NAMES", "FastPlan", "fast_plan", "run_figures", "run_summary", "split_fast", "stop_figures"]

_INDEXED = re.compile(r"^(.*)_(\d+)$")

FAST_NAMES = (
    "brake_initiation_time_s",
    "initial_speed_m_s",
    "stopping_time_s",
    "stopping_distance_m",
    "mean_deceleration_m_s2",
    "equivalent_response_time_s",
)
"""Whole-train figures :func:`stop_figures` computes (and ``bc_delay_time_s_b``,
``bc_build_up_time_s_b``, ``bc_final_pressure_kpa_b`` for bogie b = 1..6)."""
_PER_BOGIE = {"bc_delay_time_s": fm.O_DELAY, "bc_build_up_time_s": fm.O_BUILD, "bc_final_pressure_kpa": fm.O_FINAL}
if tl.N_BOGIES != fm.NB:  # pragma: no cover - a layout change must reach fast_metrics too
    raise ImportError(f"hilbench.study.fast_metrics.NB = {fm.NB}, expected N_BOGIES = {tl.N_BOGIES}")

_K = np.zeros(fm.N_K)
_K[fm.K_DELAY] = rm.DELAY_LEVEL
_K[fm.K_BUILD] = rm.BUILD_UP_LEVEL
_K[fm.K_FORCE_BAND] = rm.FORCE_BAND_FRACTION
_K[fm.K_FORCE_DEPART] = rm.FORCE_DEPART_FRACTION
_K[fm.K_BC_BAND] = rm.BC_BAND_KPA
_K[fm.K_BC_DEPART] = rm.BC_DEPART_KPA
_K[fm.K_DEMAND_ON] = rrec.DEMAND_ON_M_S2
_K[fm.K_STANDSTILL] = rrec.STANDSTILL_M_S
_K[fm.K_SMOOTH] = inspect.signature(rm.response_times).parameters["smooth_s"].default
_K[fm.K_WINDOW] = inspect.signature(rm.response_times).parameters["window_s"].default
_K[fm.K_P_ATM] = P_ATM_PA


class FastPlan(NamedTuple):
    names: tuple[str, ...]
    bogies: np.ndarray  # bool per bogie: its BC response is asked for
    effort: bool  # t_e is asked for


def fast_plan(names: Sequence[str]) -> FastPlan | None:
    """How :func:`stop_figures` computes ``names``; None if one of them is not among its figures."""
    bogies = np.zeros(tl.N_BOGIES, dtype=np.bool_)
    for n in names:
        if n in FAST_NAMES:
            continue
        m = _INDEXED.match(n)
        if m is None or m.group(1) not in _PER_BOGIE or not 1 <= int(m.group(2)) <= tl.N_BOGIES:
            return None
        bogies[int(m.group(2)) - 1] = True
    return FastPlan(tuple(names), bogies, "equivalent_response_time_s" in names)


def split_fast(names: Sequence[str]) -> tuple[FastPlan | None, list[str]]:
    """(the plan for the names :func:`stop_figures` computes, the other names)."""
    fast = [n for n in names if fast_plan([n]) is not None]
    return (fast_plan(fast) if fast else None), [n for n in names if n not in fast]


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def stop_figures(runner: Any, plan: FastPlan) -> dict[str, float | None] | None:
    """The plan's figures of a finished :class:`~hilbench.sim.closed_loop.ClosedLoopRun` from its
    record in one compiled pass (None: not initiated or < 3 rows — use :func:`run_figures`)."""
    from hilbench.sim import closed_loop as cl

    ev = runner.events
    if runner.rows < 3 or ev[EV_INITIATED] != 1.0 or not math.isfinite(ev[EV_T_INIT]):
        return None
    t0 = float(ev[EV_T_INIT])
    out = np.empty(fm.N_O)
    cols = np.array([tl.Y_TIME, tl.Y_SPEED, tl.Y_DISTANCE, tl.Y_BRAKE_FORCE, cl.R_DRIVER, cl.R_BC, cl.R_WSP])
    fm.figures_into(runner.out_y, runner.out_r, runner.rows, t0, cols, plan.bogies, plan.effort, _K, out)
    s, v0 = out[fm.O_S], out[fm.O_V0]
    whole = {
        "brake_initiation_time_s": t0,
        "initial_speed_m_s": v0,
        "stopping_time_s": out[fm.O_T_STOP] - t0,
        "stopping_distance_m": s,
        "mean_deceleration_m_s2": rm.mean_deceleration_m_s2(v0, s) if s > 0 else math.nan,
        "equivalent_response_time_s": out[fm.O_TE],
    }
    res: dict[str, float | None] = {}
    for n in plan.names:
        if n in whole:
            res[n] = _finite(whole[n])
        else:
            base, b = n.rsplit("_", 1)
            res[n] = _finite(out[_PER_BOGIE[base] + int(b) - 1])
    return res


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
