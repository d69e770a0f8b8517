"""Session folder → report.html + verdicts.xml (and the comparison page).

:func:`write_report` is what ``hilbench report``, ``hilbench sim`` and ``hilbench run``
call.  It never raises for damaged session files (they are listed in the report);
it raises :class:`~hilbench.errors.ConfigError` only for a folder that does not
exist or a bad requirements file.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import hashlib
import logging
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hilbench import __version__
from hilbench.atomicio import write_text_atomic
from hilbench.errors import ConfigError
from hilbench.paths import CONFIG_DIR, DEFAULT_DBC
from hilbench.report.html import ComparisonPage, ReportPage, render_comparison, render_report
from hilbench.report.junit import write_junit
from hilbench.report.metrics import METRICS, MetricValue, evaluate
from hilbench.report.plots import comparison_plots, session_plots
from hilbench.report.recording import MetricUnavailable, Recording
from hilbench.report.requirements import (
    Requirements,
    Verdict,
    adhesion_class,
    judge,
    load_requirements,
    not_applicable,
)
from hilbench.report.session import CONFIG, SIGNALS, SUMMARY, InputStatus, SessionFolder, load_session
from hilbench.report.timing import dbc_cycle_times, message_table

log = logging.getLogger(__name__)

__all__ = ["ReportResult", "write_report", "write_comparison", "DEFAULT_REQUIREMENTS", "REPORT_HTML", "VERDICTS_XML"]

DEFAULT_REQUIREMENTS = CONFIG_DIR / "requirements" / "default.yaml"
REPORT_HTML = "report.html"
VERDICTS_XML = "verdicts.xml"
COMPARE_HTML = "compare.html"
SESSION_FILES = (SIGNALS, SUMMARY)
"""A folder with neither is not a session (the report would be empty)."""
#: Relative tolerance for "matches summary.json" (times also get one sample period).
SUMMARY_REL_TOL = 5e-3


@dataclass(frozen=True, slots=True)
class ReportResult:
    html_path: Path
    junit_path: Path
    values: list[MetricValue]
    verdicts: list[Verdict]
    inputs: list[InputStatus]
    mismatches: frozenset[str]

    def count(self, status: str) -> int:
        return sum(v.status == status for v in self.verdicts)

    @property
    def failed(self) -> bool:
        return self.count("fail") > 0

    @property
    def exit_code(self) -> int:
        """0 unless a criterion failed (then 1)."""
        return 1 if self.failed else 0

    def line(self) -> str:
        c = ", ".join(f"{self.count(s)} {s}" for s in ("pass", "marginal", "fail", "skipped"))
        head = next((v.message.split(";")[0] + "; " for v in self.verdicts if v.criterion == "session_complete"), "")
        return f"{head}report {self.html_path} ({c}); JUnit {self.junit_path}"


def _requirements(req: str | Path | Requirements | None) -> Requirements:
    if isinstance(req, Requirements):
        return req
    return load_requirements(DEFAULT_REQUIREMENTS if req is None else req)


def _dbc_cycles(session: SessionFolder, dbc: str | Path | None) -> dict[str, float] | None:
    if session.timing is None:
        return None
    candidates = [Path(dbc)] if dbc else sorted(session.path.glob("*.dbc")) + [DEFAULT_DBC]
    for c in candidates:
        if c.is_file():
            try:
                return dbc_cycle_times(c)
            except Exception as e:  # cantools raises many types for a bad DBC
                session.inputs.append(InputStatus(c.name, "invalid", f"DBC not readable: {type(e).__name__}: {e}"))
                return None
    return None


def _mismatches(values: list[MetricValue], summary: dict[str, Any], rec: Recording) -> set[str]:
    try:
        dt = float(np.median(np.diff(rec.t)))
    except MetricUnavailable:
        dt = 0.0
    out: set[str] = set()
    for mv in values:
        ref = summary.get(mv.name)
        if mv.value is None or not isinstance(ref, (int, float)) or isinstance(ref, bool):
            continue
        tol = max(1e-9, SUMMARY_REL_TOL * abs(float(ref)))
        if mv.unit == "s":
            tol = max(tol, 1.01 * dt)
        if abs(mv.value - float(ref)) > tol:
            out.add(mv.name)
    return out


def _adhesion_text(summary: dict[str, Any], reqs: Requirements) -> str:
    """summary.json ``adhesion`` with the class the requirements' ``adhesion:`` conditions see."""
    raw = summary.get("adhesion")
    cls = adhesion_class(raw, reqs.settings.dry_adhesion_min)
    shown = "— (not recorded)" if raw is None else (f"μ = {raw:g}" if isinstance(raw, (int, float)) else str(raw))
    return f"{shown} → class {cls or '? (unclassified)'}" if cls != shown else shown


def _header(
    session: SessionFolder, values: list[MetricValue], reqs: Requirements, verdict: str
) -> list[tuple[str, str]]:
    """Provenance rows (shown at the end of the report): one ``session`` row, the verdict as the
    banner says it, then what identifies the inputs."""
    s = session.summary
    v0 = next((mv.value for mv in values if mv.name == "initial_speed_m_s"), None)
    cfg_hash = s.get("config_hash")
    if not cfg_hash and session.config_text is not None:
        cfg_hash = (
            "sha256:"
            + hashlib.sha256((session.path / CONFIG).read_bytes()).hexdigest()
            + " (of config.resolved.yaml; not in summary.json)"
        )
    kind = s.get("session")
    rows = [
        ("session", f"{session.path}" + (f" ({kind})" if isinstance(kind, str) else "")),
        ("verdict", verdict),
        ("scenario", str(s.get("scenario", "—"))),
        ("brake mode", str(s.get("mode", "—"))),
        ("load case", str(s.get("load_case", "—"))),
        ("adhesion", _adhesion_text(s, reqs)),
        ("initial speed v0", "—" if v0 is None else f"{v0:.3f} m/s ({v0 * 3.6:.1f} km/h)"),
        ("config hash", str(cfg_hash or "—")),
        ("DBC hash", str(s.get("dbc_hash", "— (no DBC in this session)"))),
        ("hilbench version (session)", str(s.get("hilbench_version", "—"))),
        ("hilbench version (report)", __version__),
        ("requirements", reqs.path or "(in memory)"),
        ("report generated", _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M:%S UTC")),
    ]
    known = {
        "scenario",
        "mode",
        "load_case",
        "adhesion",
        "config_hash",
        "dbc_hash",
        "hilbench_version",
        "session",
        "verdict",
    }
    for k, v in s.items():
        if (
            k not in known
            and isinstance(v, (str, int, float))
            and re.sub(r"_\d+$", "", k) not in METRICS
            and k not in METRICS
        ):
            rows.append((k, str(v)))
    if isinstance(s.get("verdict"), str):
        rows.append(("supervision verdict (summary.json)", s["verdict"]))
    return rows


def _num(values: list[MetricValue], name: str) -> float | None:
    return next((mv.value for mv in values if mv.name == name), None)


def _stop_rows(values: list[MetricValue]) -> list[tuple[str, str]]:
    """The stop in the figures an engineer asks for first (— where not computed)."""

    def f(name: str, spec: str, unit: str) -> str:
        v = _num(values, name)
        return "—" if v is None else f"{format(v, spec)} {unit}"

    v0 = _num(values, "initial_speed_m_s")
    return [
        ("v0", "—" if v0 is None else f"{v0 * 3.6:.1f} km/h ({v0:.2f} m/s)"),
        ("stopping distance from brake initiation", f("stopping_distance_m", ".1f", "m")),
        ("stopping time", f("stopping_time_s", ".2f", "s")),
        ("mean deceleration v0²/2s", f("mean_deceleration_m_s2", ".3f", "m/s²")),
        ("equivalent deceleration a_e", f("equivalent_deceleration_m_s2", ".3f", "m/s²")),
        ("equivalent response time t_e", f("equivalent_response_time_s", ".2f", "s")),
        ("max jerk", f("max_jerk_m_s3", ".2f", "m/s³")),
    ]


def supervision_events(summary: dict[str, Any]) -> list[dict[str, Any]]:
    """summary.json ``supervision.alarms`` as recorded (each a mapping; extra fields kept)."""
    sup = summary.get("supervision")
    alarms = sup.get("alarms") if isinstance(sup, dict) else None
    return [a for a in alarms if isinstance(a, dict)] if isinstance(alarms, list) else []


def _safe_state_t(summary: dict[str, Any]) -> float | None:
    sup = summary.get("supervision")
    if isinstance(sup, dict) and sup.get("safe_state_applied"):
        t = sup.get("safe_state_time_s")
        return float(t) if isinstance(t, (int, float)) else float("nan")
    return None


def incomplete_reason(summary: dict[str, Any] | None) -> str | None:
    """Why the recorded session is not complete, or None (complete, or stopped by the operator).

    A provisional summary (``provisional: true``, written at the start of a session and
    replaced at its end) means the session was killed or is still running."""
    if summary is None:
        return "no summary.json: the session never started or its folder is damaged"
    interrupted = summary.get("interrupted")
    if interrupted == "operator":
        return None
    if summary.get("provisional"):
        pid = summary.get("pid")
        return "provisional summary: the session was killed or is still running" + (f" (pid {pid})" if pid else "")
    if isinstance(interrupted, str) and interrupted:
        return f"interrupted by {interrupted}"
    if summary.get("error"):
        return f"ended by an error: {summary.get('error')}"
    if summary.get("complete") is False:
        return "summary.json says complete: false"
    return None


def _completeness_verdicts(verdicts: list[Verdict], session: SessionFolder) -> list[Verdict]:
    """An incomplete recording is a failed case of its own: its verdicts cover only part of the stop."""
    why = incomplete_reason(session.summary)
    if why is None:
        return verdicts
    return [
        Verdict(
            criterion="session_complete",
            metric="session",
            unit="",
            limit="complete",
            value=None,
            margin=None,
            status="fail",
            message=f"INCOMPLETE: {why}; the verdicts below cover the record up to its end",
            source="summary.json",
        ),
        *verdicts,
    ]


def _fault_verdicts(
    reqs: Requirements, verdicts: list[Verdict], summary: dict[str, Any], alarms: list[dict[str, Any]]
) -> list[Verdict]:
    """A supervision fault: criteria of a service stop are not applicable to a stop that ended in
    the safe state (emergency), and the fault itself is a failed case."""
    t_safe = _safe_state_t(summary)
    if not alarms and t_safe is None:
        return verdicts
    out = list(verdicts)
    if t_safe is not None:
        by_id = {c.id: c for c in reqs.criteria}
        why = f"not applicable: safe state at t = {t_safe:.3f} s (the stop ended in emergency)"
        for i, v in enumerate(out):
            c = by_id.get(v.criterion) or by_id.get(re.sub(r"_\d+$", "", v.criterion))
            modes = (c.mode,) if c is not None and isinstance(c.mode, str) else (c.mode if c is not None else ())
            if any("service" in m for m in modes):
                out[i] = dataclasses.replace(v, status="skipped", message=why)
    first = alarms[0] if alarms else None
    msg = (
        f"{first.get('node')} {first.get('message')}: {first.get('reason')} at cycle {first.get('cycle')} "
        f"(t = {first.get('t_s')} s); {len(alarms)} supervision event(s)"
        if first is not None
        else "safe state without a recorded alarm"
    )
    out.insert(
        0,
        Verdict(
            criterion="supervision",
            metric="supervision",
            unit="",
            limit="no alarm",
            value=None,
            margin=None,
            status="fail",
            message=msg,
            source="bus supervision (summary.json)",
        ),
    )
    return out


def _banner(summary: dict[str, Any], verdicts: list[Verdict], alarms: list[dict[str, Any]]) -> tuple[str, str, str]:
    counts = ", ".join(f"{sum(v.status == s for v in verdicts)} {s}" for s in ("pass", "marginal", "fail", "skipped"))
    t_safe = _safe_state_t(summary)
    if alarms or t_safe is not None:
        a = alarms[0] if alarms else {}
        head = (
            f"FAULT: {a.get('node', '?')} {a.get('message', '?')} {a.get('reason', '?')} at cycle {a.get('cycle', '?')}"
            if a
            else "FAULT: safe state"
        )
        why = (
            f"safe state (emergency) at t = {t_safe:.3f} s; " if t_safe is not None else ""
        ) + f"{len(alarms)} supervision event(s) below; {counts}"
        return "fault", head, why
    overall = (
        "fail"
        if any(v.status == "fail" for v in verdicts)
        else ("marginal" if any(v.status == "marginal" for v in verdicts) else "pass")
    )
    interrupted = summary.get("interrupted")
    if interrupted == "operator":
        return (
            "stopped",
            f"STOPPED BY THE OPERATOR — {overall.upper()}",
            f"the session ended before the scenario did; verdicts cover the run up to the stop; {counts}",
        )
    incomplete = incomplete_reason(summary)
    if incomplete is not None:
        return "fail", f"INCOMPLETE ({incomplete}) — {overall.upper()}", counts
    return overall, f"{overall.upper()}: {counts}", ""


def _notes(values: list[MetricValue], summary: dict[str, Any], session: SessionFolder, reqs: Requirements) -> list[str]:
    """Explain figures that look wrong but are right."""
    notes = []
    mode = str(summary.get("mode", ""))
    sig = session.signals
    if "blended" in mode and sig is not None:
        eb = sig.indexed("ebrake_force_kn")
        motor_cars = [k for k, f in eb.items() if f.size and float(np.nanmax(f)) > 1.0]
        late = [
            (mv.index, mv.value)
            for mv in values
            if mv.metric == "bc_delay_time_s"
            and mv.index is not None
            and mv.value is not None
            and (mv.index + 1) // 2 in motor_cars
        ]
        if late:
            cells = ", ".join(f"bogie {b}: {v:.2f} s" for b, v in late)
            notes.append(
                f"bc_delay_time_s on the motor bogies ({cells}): in a blended stop their electric brake "
                "carries the demand and their air comes in only as the electric force fades at low speed, "
                "so this delay runs to the fade-out, not to a valve response."
            )
    corr = _num(values, "corrected_stopping_distance_m")
    v0 = _num(values, "initial_speed_m_s")
    v_nom = reqs.eval_settings().nominal_initial_speed_m_s
    if corr is not None and v0 is not None and v_nom:
        notes.append(
            f"corrected_stopping_distance_m = {corr:.1f} m is this stop scaled to the nominal initial speed "
            f"v_nom = {v_nom:g} m/s ({v_nom * 3.6:.0f} km/h, requirements settings) from v0 = {v0:.2f} m/s: "
            "v_nom·t_e + (s − v0·t_e)·(v_nom/v0)², not a measured distance."
        )
    if summary.get("session") == "lockstep":
        notes.append(
            "Lock-step session: the loop runs on virtual time, so loop lateness and overruns are 0 by "
            "construction (they measure a real-time PC only)."
        )
    return notes


def write_report(
    session_dir: str | Path, requirements: str | Path | Requirements | None = None, *, dbc: str | Path | None = None
) -> ReportResult:
    """Write ``report.html`` and ``verdicts.xml`` into ``session_dir``.

    ``requirements``: a file, a loaded :class:`Requirements`, or None for
    configs/requirements/default.yaml.  ``dbc``: DBC for per-message cycle times
    missing from timing.json (default: a ``*.dbc`` in the folder, else the bench DBC).
    """
    d = Path(session_dir)
    if not d.is_dir():
        raise ConfigError(f"{d}: session folder not found")
    if not any((d / n).is_file() for n in SESSION_FILES):
        raise ConfigError(f"{d}: expected a session folder (with {' or '.join(SESSION_FILES)}), found neither")
    if dbc is not None and not Path(dbc).is_file():
        raise ConfigError(f"{dbc}: DBC file not found")
    reqs = _requirements(requirements)
    session = load_session(d)
    rec = Recording.from_session(session, reqs.eval_settings(dbc_cycle_s=_dbc_cycles(session, dbc)))
    values = evaluate(rec)
    alarms = supervision_events(session.summary)
    verdicts = _completeness_verdicts(_fault_verdicts(reqs, judge(reqs, rec, values), session.summary, alarms), session)
    mism = _mismatches(values, session.summary, rec)
    try:
        t0: float | None = rec.t0_s
    except MetricUnavailable:
        t0 = None
    plots, skipped = session_plots(session.signals, session.timing, t0)
    banner = _banner(session.summary, verdicts, alarms)
    page = ReportPage(
        title=f"Brake test report — {session.name}",
        header=_header(session, values, reqs, banner[1] + (f" ({banner[2]})" if banner[2] else "")),
        inputs=session.inputs,
        values=values,
        summary=session.summary,
        mismatches=mism,
        verdicts=verdicts,
        requirements=reqs.path,
        plots=plots,
        skipped_plots=skipped,
        not_applicable=not_applicable(reqs, rec),
        messages=message_table(session.timing, rec.settings.dbc_cycle_s) if session.timing else [],
        banner=banner,
        stop=_stop_rows(values),
        alarms=alarms,
        notes=_notes(values, session.summary, session, reqs),
    )
    html_path = d / REPORT_HTML
    write_text_atomic(html_path, render_report(page))
    props = {k: str(session.summary.get(k, "")) for k in ("scenario", "mode", "load_case", "config_hash")}
    junit_path = write_junit(d / VERDICTS_XML, verdicts, f"hilbench.brake.{session.name}", props)
    log.info("wrote %s and %s", html_path, junit_path)
    return ReportResult(html_path, junit_path, values, verdicts, session.inputs, frozenset(mism))


def write_comparison(
    session_dirs: Sequence[str | Path], out_path: str | Path, requirements: str | Path | Requirements | None = None
) -> Path:
    """Overlay the curves of several sessions (a parameter study) in one page."""
    reqs = _requirements(requirements)
    labels, all_values, counts, runs = [], [], [], []
    for sd in session_dirs:
        p = Path(sd)
        if not p.is_dir():
            raise ConfigError(f"{p}: session folder not found")
        s = load_session(p)
        rec = Recording.from_session(s, reqs.eval_settings())
        vals = evaluate(rec)
        verdicts = judge(reqs, rec, vals)
        label = f"{p.name} ({s.summary.get('mode', '?')}, {s.summary.get('load_case', '?')})"
        labels.append(label)
        all_values.append(vals)
        counts.append({st: sum(v.status == st for v in verdicts) for st in ("pass", "marginal", "fail", "skipped")})
        if s.signals is not None and "time_s" in s.signals:
            try:
                t0 = rec.t0_s
            except MetricUnavailable:
                t0 = float(s.signals.col("time_s")[0])
            runs.append((label, s.signals, t0))
    page = ComparisonPage(
        f"Session comparison ({len(labels)} sessions)",
        labels,
        all_values,
        counts,
        comparison_plots(runs) if runs else [],
        v_nom_m_s=reqs.eval_settings().nominal_initial_speed_m_s,
    )
    out = Path(out_path)
    write_text_atomic(out, render_comparison(page))
    return out
