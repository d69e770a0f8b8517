"""Session folder → report.html + verdicts.xml (and the comparison page).

:func:`write_report` is what ``hilbench report``, ``hilbench sim`` and ``hilbench run``
call.  It never raises for damaged session files (they are listed in the report);
it raises :class:`~hilbench.errors.ConfigError` only for a folder that does not
exist or a bad requirements file.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import logging
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hilbench.atomicio import write_text_atomic
from hilbench import __version__
from hilbench.errors import ConfigError
from hilbench.paths import CONFIG_DIR, DEFAULT_DBC
from hilbench.report.html import ComparisonPage, ReportPage, render_comparison, render_report
from hilbench.report.junit import write_junit
from hilbench.report.metrics import METRICS, MetricValue, evaluate
from hilbench.report.plots import comparison_plots, session_plots
from hilbench.report.recording import MetricUnavailable, Recording
from hilbench.report.requirements import (
    Requirements, Verdict, adhesion_class, judge, load_requirements, not_applicable,
)
from hilbench.report.session import CONFIG, InputStatus, SessionFolder, load_session
from hilbench.report.timing import dbc_cycle_times, message_table

log = logging.getLogger(__name__)

__all__ = ["ReportResult", "write_report", "write_comparison", "DEFAULT_REQUIREMENTS", "REPORT_HTML", "VERDICTS_XML"]

DEFAULT_REQUIREMENTS = CONFIG_DIR / "requirements" / "default.yaml"
REPORT_HTML = "report.html"
VERDICTS_XML = "verdicts.xml"
COMPARE_HTML = "compare.html"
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
        return f"report {self.html_path} ({c}); JUnit {self.junit_path}"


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


def _header(session: SessionFolder, values: list[MetricValue], reqs: Requirements) -> list[tuple[str, str]]:
    s = session.summary
    v0 = next((mv.value for mv in values if mv.name == "initial_speed_m_s"), None)
    cfg_hash = s.get("config_hash")
    if not cfg_hash and session.config_text is not None:
        cfg_hash = "sha256:" + hashlib.sha256((session.path / CONFIG).read_bytes()).hexdigest() + \
            " (of config.resolved.yaml; not in summary.json)"
    rows = [
        ("session", str(session.path)),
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
        ("report generated", _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC")),
    ]
    known = {"scenario", "mode", "load_case", "adhesion", "config_hash", "dbc_hash", "hilbench_version"}
    for k, v in s.items():
        if k not in known and isinstance(v, (str, int, float)) and re.sub(r"_\d+$", "", k) not in METRICS \
                and k not in METRICS:
            rows.append((k, str(v)))
    return rows


def write_report(session_dir: str | Path, requirements: str | Path | Requirements | None = None, *,
                 dbc: str | Path | None = None) -> ReportResult:
    """Write ``report.html`` and ``verdicts.xml`` into ``session_dir``.

    ``requirements``: a file, a loaded :class:`Requirements`, or None for
    configs/requirements/default.yaml.  ``dbc``: DBC for per-message cycle times
    missing from timing.json (default: a ``*.dbc`` in the folder, else the bench DBC).
    """
    d = Path(session_dir)
    if not d.is_dir():
        raise ConfigError(f"{d}: session folder not found")
    reqs = _requirements(requirements)
    session = load_session(d)
    rec = Recording.from_session(session, reqs.eval_settings(dbc_cycle_s=_dbc_cycles(session, dbc)))
    values = evaluate(rec)
    verdicts = judge(reqs, rec, values)
    mism = _mismatches(values, session.summary, rec)
    plots, skipped = session_plots(session.signals, session.timing)
    page = ReportPage(
        title=f"Brake test report — {session.name}", header=_header(session, values, reqs), inputs=session.inputs,
        values=values, summary=session.summary, mismatches=mism, verdicts=verdicts, requirements=reqs.path,
        plots=plots, skipped_plots=skipped, not_applicable=not_applicable(reqs, rec),
        messages=message_table(session.timing, rec.settings.dbc_cycle_s) if session.timing else [])
    html_path = d / REPORT_HTML
    write_text_atomic(html_path, render_report(page))
    props = {k: str(session.summary.get(k, "")) for k in ("scenario", "mode", "load_case", "config_hash")}
    junit_path = write_junit(d / VERDICTS_XML, verdicts, f"hilbench.brake.{session.name}", props)
    log.info("wrote %s and %s", html_path, junit_path)
    return ReportResult(html_path, junit_path, values, verdicts, session.inputs, frozenset(mism))


def write_comparison(session_dirs: Sequence[str | Path], out_path: str | Path,
                     requirements: str | Path | Requirements | None = None) -> Path:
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
                t0 = float(s.signals.get("time_s")[0])  # type: ignore[index]
            runs.append((label, s.signals, t0))
    page = ComparisonPage(f"Session comparison ({len(labels)} sessions)", labels, all_values, counts,
                          comparison_plots(runs) if runs else [])
    out = Path(out_path)
    write_text_atomic(out, render_comparison(page))
    return out
