"""Self-contained HTML for the brake test report and the comparison page.

No network, no external CSS/JS: styles inline in ``<style>``, plots as
``data:image/png;base64`` images.  Metric cells carry ``data-metric`` /
``data-value`` attributes (machine-checkable against summary.json).
"""

from __future__ import annotations

import base64
import html
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from hilbench.report.metrics import METRICS, MetricValue
from hilbench.report.plots import Plot
from hilbench.report.requirements import Verdict
from hilbench.report.session import InputStatus
from hilbench.report.timing import MessageTiming

__all__ = ["ReportPage", "ComparisonPage", "render_report", "render_comparison", "alarm_table"]

CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",sans-serif;margin:24px;color:#1d2330;background:#fff}
h1{font-size:22px;margin:0 0 6px}h2{font-size:17px;margin:26px 0 8px;border-bottom:1px solid #ccd}
h3{font-size:14px;margin:16px 0 6px}td.lim{white-space:nowrap}td.why{max-width:340px;font-size:12px}
table{border-collapse:collapse;font-size:13px;margin:6px 0}
td,th{border:1px solid #ccd;padding:3px 8px;text-align:left;vertical-align:top}
th{background:#eef0f6}td.num{text-align:right;font-variant-numeric:tabular-nums}
.pass{background:#d9f2dd}.marginal{background:#fff1c2}.fail{background:#f8d0d0}.skipped{background:#eceef2}
.mismatch{background:#f8d0d0}.muted{color:#667}.missing{color:#a33}
figure{margin:10px 0 18px}figure img{max-width:100%;border:1px solid #dde}
figcaption{font-size:13px;color:#445}
.banner{padding:8px 12px;font-weight:600;display:block;margin:6px 0;font-size:16px}
.banner .why{font-weight:400;font-size:13px;display:block;margin-top:2px}
.fault{background:#f3b3b3}.stopped{background:#e4e6f5}
table.stop td,table.stop th{font-size:14px;padding:4px 10px}table.stop td{font-weight:600}
p.note{font-size:12px;color:#445;margin:2px 0 8px}
"""


def _e(x: Any) -> str:
    return html.escape(str(x), quote=True)


def _fmt(v: float | None, unit: str = "") -> str:
    if v is None:
        return "—"
    if unit == "1" and float(v).is_integer():
        return f"{int(v)}"
    return f"{v:.4g}"


@dataclass
class ReportPage:
    title: str
    header: list[tuple[str, str]]
    inputs: list[InputStatus]
    values: list[MetricValue]
    summary: dict[str, Any]
    mismatches: set[str]
    verdicts: list[Verdict]
    requirements: str
    plots: list[Plot]
    skipped_plots: list[tuple[str, str]]
    messages: list[MessageTiming] = field(default_factory=list)
    #: (criterion id, why it does not apply to this session)
    not_applicable: list[tuple[str, str]] = field(default_factory=list)
    #: (css class, headline, why) of the verdict banner
    banner: tuple[str, str, str] = ("pass", "PASS", "")
    #: (label, value) of the stop figures shown first
    stop: list[tuple[str, str]] = field(default_factory=list)
    #: supervision events (summary.json supervision.alarms), any extra keys become columns
    alarms: list[dict[str, Any]] = field(default_factory=list)
    #: explanations of figures that look wrong but are right (shown under the metric tables)
    notes: list[str] = field(default_factory=list)


def _kv_table(rows: Sequence[tuple[str, str]]) -> str:
    return "<table>" + "".join(f"<tr><th>{_e(k)}</th><td>{_e(v)}</td></tr>" for k, v in rows) + "</table>"


def _cell(mv: MetricValue, summary: dict[str, Any], mismatches: set[str]) -> str:
    val = "" if mv.value is None else f' data-value="{mv.value!r}"'
    title = f' title="{_e(mv.reason)}"' if mv.reason else ""
    cls = "num mismatch" if mv.name in mismatches else "num"
    return f'<td class="{cls}" data-metric="{_e(mv.name)}"{val}{title}>{_fmt(mv.value, mv.unit)}</td>'


def _summary_cell(name: str, summary: dict[str, Any]) -> str:
    v = summary.get(name)
    if not isinstance(v, (int, float)) or isinstance(v, bool):
        return '<td class="muted">—</td>'
    return f'<td class="num" data-summary="{_e(name)}">{_fmt(float(v))}</td>'


def _metric_tables(values: list[MetricValue], summary: dict[str, Any], mismatches: set[str]) -> str:
    scalar = [mv for mv in values if mv.index is None and mv.value is not None]
    indexed: dict[str, dict[int, MetricValue]] = {}
    for mv in values:
        if mv.index is not None:
            indexed.setdefault(mv.metric, {})[mv.index] = mv
    out = [
        '<table id="metrics"><tr><th>metric</th><th>value</th><th>unit</th><th>summary.json</th>'
        "<th>definition</th></tr>"
    ]
    for mv in scalar:
        out.append(
            f"<tr><td>{_e(mv.name)}</td>{_cell(mv, summary, mismatches)}<td>{_e(mv.unit)}</td>"
            f"{_summary_cell(mv.name, summary)}<td class=muted>{_e(METRICS[mv.metric].doc)}</td></tr>"
        )
    out.append("</table>")
    if indexed:
        n = max(max(d) for d in indexed.values())
        out.append(
            '<h2>Per-bogie metrics</h2><table id="per-index"><tr><th>metric</th><th>unit</th>'
            + "".join(f"<th>{i}</th>" for i in range(1, n + 1))
            + "<th>definition</th></tr>"
        )
        for name, d in indexed.items():
            unit = METRICS[name].unit
            cells = []
            for i in range(1, n + 1):
                mvi = d.get(i)
                cells.append("<td></td>" if mvi is None else _cell(mvi, summary, mismatches))
            out.append(
                f"<tr><td>{_e(name)}</td><td>{_e(unit)}</td>{''.join(cells)}"
                f"<td class=muted>{_e(METRICS[name].doc)}</td></tr>"
            )
            srow = [_summary_cell(f"{name}_{i}", summary) for i in range(1, n + 1)]
            if any("data-summary" in c for c in srow):
                out.append(f"<tr><td class=muted>↳ summary.json</td><td></td>{''.join(srow)}<td></td></tr>")
        out.append("</table>")
    missing = [mv for mv in values if mv.value is None]
    if missing:
        out.append('<h2>Metrics not computed</h2><table id="not-computed"><tr><th>metric</th><th>reason</th></tr>')
        out += [
            f'<tr><td data-metric="{_e(mv.name)}">{_e(mv.name)}</td><td>{_e(mv.reason)}</td></tr>' for mv in missing
        ]
        out.append("</table>")
    return "".join(out)


def _verdict_row(v: Verdict) -> str:
    if v.value is None or v.status == "skipped":  # skipped / failed for lack of data: say why, visibly
        cells = f'<td colspan=2 class="muted why">{_e(v.message)}</td>'
    else:
        cells = f"<td class=num>{_fmt(v.value)}</td><td class=num>{_fmt(v.margin)}</td>"
    return (
        f"<tr><td>{_e(v.criterion)}</td><td>{_e(v.metric)}</td><td class=lim>{_e(v.limit)}</td>{cells}"
        f'<td class="{v.status}" title="{_e(v.message)}">{v.status}</td><td>{_e(v.source)}</td></tr>'
    )


def _not_applicable_table(rows: list[tuple[str, str]]) -> str:
    if not rows:
        return ""
    return (
        '<h3>Criteria not applicable to this session</h3><table id="not-applicable"><tr><th>criterion</th>'
        "<th>reason</th></tr>" + "".join(f"<tr><td>{_e(c)}</td><td>{_e(w)}</td></tr>" for c, w in rows) + "</table>"
    )


def _verdict_table(verdicts: list[Verdict], requirements: str) -> str:
    rows = [
        f"<p class=muted>requirements: {_e(requirements)}</p>",
        '<table id="verdicts"><tr><th>criterion</th><th>metric</th><th>limit</th><th>measured</th>'
        "<th>margin</th><th>verdict</th><th>origin of the limit</th></tr>",
    ]
    rows += [_verdict_row(v) for v in verdicts]
    rows.append("</table>")
    return "".join(rows)


def _banner(b: tuple[str, str, str]) -> str:
    cls, head, why = b
    return (
        f'<div class="banner {cls}" id="overall">{_e(head)}'
        + (f'<span class="why">{_e(why)}</span>' if why else "")
        + "</div>"
    )


def _stop_table(rows: list[tuple[str, str]]) -> str:
    if not rows:
        return ""
    return (
        '<table class="stop" id="stop"><tr>'
        + "".join(f"<th>{_e(k)}</th>" for k, _ in rows)
        + "</tr><tr>"
        + "".join(f"<td>{_e(v)}</td>" for _, v in rows)
        + "</tr></table>"
    )


ALARM_COLUMNS = (
    ("node", "node", ""),
    ("message", "message", ""),
    ("kind", "kind", ""),
    ("reason", "reason", ""),
    ("cycle", "cycle", ""),
    ("t_s", "t [s]", "s"),
    ("age_s", "age at detection [ms]", "ms"),
    ("loop_lateness_s", "loop lateness then [ms]", "ms"),
    ("max_loop_lateness_s", "max loop lateness since last frame [ms]", "ms"),
    ("last_valid_t_s", "last usable frame t [s]", "s"),
)


def _alarm_value(v: Any, unit: str) -> str:
    if v is None:
        return "—" if unit != "ms" else "— (not measured)"
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return f"{v * 1e3:.1f}" if unit == "ms" else (f"{v:.3f}" if unit == "s" else str(v))
    return str(v)


def alarm_table(alarms: list[dict[str, Any]]) -> str:
    """Every supervision event; known fields first, any further field as its own column."""
    if not alarms:
        return ""
    known = [c for c in ALARM_COLUMNS if any(c[0] in a for a in alarms)]
    shown = {c[0] for c in ALARM_COLUMNS} | {"lateness_s"}  # lateness_s: the same as loop_lateness_s
    extra = [k for a in alarms for k in a if k not in shown]
    extra = list(dict.fromkeys(extra))
    head = "".join(f"<th>{_e(h)}</th>" for _, h, _ in known) + "".join(f"<th>{_e(k)}</th>" for k in extra)
    body = "".join(
        "<tr>"
        + "".join(f"<td>{_e(_alarm_value(a.get(k), u))}</td>" for k, _, u in known)
        + "".join(f"<td>{_e(_alarm_value(a.get(k), ''))}</td>" for k in extra)
        + "</tr>"
        for a in alarms
    )
    return f'<table id="alarms"><tr>{head}</tr>{body}</table>'


def _figures(plots: Sequence[Plot]) -> str:
    out = []
    for p in plots:
        xl = "|".join(x for x, _ in p.labels)
        yl = "|".join(y for _, y in p.labels)
        note = f'<p class="note">{_e(p.note)}</p>' if p.note else ""
        out.append(
            f'<figure class="plot" data-xlabels="{_e(xl)}" data-ylabels="{_e(yl)}" '
            f'data-legend-overlaps="{len(p.overlaps)}"><img alt="{_e(p.title)}" src="data:image/png;base64,'
            f'{base64.b64encode(p.png).decode("ascii")}"><figcaption>{_e(p.title)}</figcaption>{note}</figure>'
        )
    return "".join(out)


def _messages_table(msgs: list[MessageTiming]) -> str:
    rows = [
        '<table id="cycle-times"><tr><th>message</th><th>count</th><th>mean [ms]</th><th>min [ms]</th>'
        "<th>max [ms]</th><th>DBC cycle [ms]</th><th>deviation [%]</th><th>violations</th></tr>"
    ]

    def ms(x: float | None) -> str:
        return _fmt(None if x is None else x * 1e3)

    for m in msgs:
        rows.append(
            f"<tr><td>{_e(m.name)}</td><td class=num>{_fmt(m.count)}</td><td class=num>{ms(m.mean_s)}</td>"
            f"<td class=num>{ms(m.min_s)}</td><td class=num>{ms(m.max_s)}</td>"
            f"<td class=num>{ms(m.dbc_cycle_s)}</td><td class=num>{_fmt(m.deviation_pct)}</td>"
            f"<td class=num>{_fmt(m.violations)}</td></tr>"
        )
    return "".join(rows) + "</table>"


def _page(title: str, body: str) -> str:
    return (
        f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>{_e(title)}</title>'
        f"<style>{CSS}</style></head><body>{body}</body></html>\n"
    )


def render_report(p: ReportPage) -> str:
    plots = list(p.plots)
    first = plots.pop(0) if plots and plots[0].title.startswith("Stop") else None
    parts = [f"<h1>{_e(p.title)}</h1>", _banner(p.banner), _stop_table(p.stop)]
    if first is not None:
        parts.append(_figures([first]))
    if p.alarms:
        parts.append("<h2>Supervision events</h2>" + alarm_table(p.alarms))
    parts.append(
        "<h2>Verdicts</h2>" + _verdict_table(p.verdicts, p.requirements) + _not_applicable_table(p.not_applicable)
    )
    parts.append("<h2>Metrics</h2>" + _metric_tables(p.values, p.summary, p.mismatches))
    if p.notes:
        parts.append('<div id="notes">' + "".join(f'<p class="note">{_e(n)}</p>' for n in p.notes) + "</div>")
    if p.mismatches:
        parts.append(
            "<p class=missing>Differs from summary.json beyond one sample / 0.5 %: "
            + _e(", ".join(sorted(p.mismatches)))
            + "</p>"
        )
    parts.append("<h2>Plots</h2>" + _figures(plots))
    if p.skipped_plots:
        parts.append(
            "<p class=muted>Plots not drawn: " + _e("; ".join(f"{n}: {r}" for n, r in p.skipped_plots)) + "</p>"
        )
    if p.messages:
        parts.append("<h2>Timing: per-message cycle time vs DBC</h2>" + _messages_table(p.messages))
    problems = [s for s in p.inputs if s.status != "ok"]
    parts.append('<h2>Inputs</h2><table id="inputs"><tr><th>file</th><th>status</th><th>detail</th></tr>')
    parts += [
        f'<tr><td>{_e(s.name)}</td><td class="{"missing" if s.status != "ok" else ""}">{_e(s.status)}</td>'
        f"<td>{_e(s.detail)}</td></tr>"
        for s in p.inputs
    ]
    parts.append("</table>")
    if problems:
        parts.append(
            "<p class=missing>Missing or damaged inputs: "
            + _e(", ".join(f"{s.name} ({s.status})" for s in problems))
            + "</p>"
        )
    parts.append(
        '<h2>Provenance</h2><table id="provenance">'
        + "".join(f"<tr><th>{_e(k)}</th><td>{_e(v)}</td></tr>" for k, v in p.header)
        + "</table>"
    )
    return _page(p.title, "".join(parts))


@dataclass
class ComparisonPage:
    title: str
    labels: list[str]
    values: list[list[MetricValue]]
    counts: list[dict[str, int]]
    plots: list[Plot]
    v_nom_m_s: float | None = None


def render_comparison(p: ComparisonPage) -> str:
    names: list[str] = []
    metric_of: dict[str, str] = {}
    for vals in p.values:
        for mv in vals:
            if mv.name not in names and mv.value is not None:
                names.append(mv.name)
                metric_of[mv.name] = mv.metric
    table = [
        '<table id="comparison"><tr><th>metric</th><th>unit</th>'
        + "".join(f"<th>{_e(x)}</th>" for x in p.labels)
        + "<th>definition</th></tr>"
    ]
    for n in names:
        m = METRICS[metric_of[n]]
        cells = []
        for vals in p.values:
            found = next((x for x in vals if x.name == n), None)
            cells.append("<td class=muted>—</td>" if found is None else _cell(found, {}, set()))
        doc = m.doc + (
            f" (v_nom = {p.v_nom_m_s:g} m/s = {p.v_nom_m_s * 3.6:g} km/h)"
            if n == "corrected_stopping_distance_m" and p.v_nom_m_s
            else ""
        )
        table.append(f"<tr><td>{_e(n)}</td><td>{_e(m.unit)}</td>{''.join(cells)}<td class=muted>{_e(doc)}</td></tr>")
    verdict_row = "".join(f"<td>{_e(', '.join(f'{v} {k}' for k, v in c.items()))}</td>" for c in p.counts)
    table.append(f"<tr><th>verdicts</th><td></td>{verdict_row}<td></td></tr></table>")
    body = (
        f"<h1>{_e(p.title)}</h1><h2>Metrics</h2>{''.join(table)}"
        "<p class=note>Distances and times count from each session's brake initiation t0; per-bogie "
        "metrics carry the bogie number as suffix (_1 … _6).</p>"
        f"<h2>Plots</h2>{_figures(p.plots)}"
    )
    return _page(p.title, body)
