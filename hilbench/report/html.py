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

__all__ = ["ReportPage", "ComparisonPage", "render_report", "render_comparison"]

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
.banner{padding:8px 12px;font-weight:600;display:inline-block;margin:6px 0}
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
    out = ['<table id="metrics"><tr><th>metric</th><th>value</th><th>unit</th><th>summary.json</th>'
           "<th>definition</th></tr>"]
    for mv in scalar:
        out.append(f"<tr><td>{_e(mv.name)}</td>{_cell(mv, summary, mismatches)}<td>{_e(mv.unit)}</td>"
                   f"{_summary_cell(mv.name, summary)}<td class=muted>{_e(METRICS[mv.metric].doc)}</td></tr>")
    out.append("</table>")
    if indexed:
        n = max(max(d) for d in indexed.values())
        out.append('<h2>Per-bogie metrics</h2><table id="per-index"><tr><th>metric</th><th>unit</th>'
                   + "".join(f"<th>{i}</th>" for i in range(1, n + 1)) + "<th>definition</th></tr>")
        for name, d in indexed.items():
            unit = METRICS[name].unit
            cells = []
            for i in range(1, n + 1):
                mvi = d.get(i)
                cells.append("<td></td>" if mvi is None else _cell(mvi, summary, mismatches))
            out.append(f"<tr><td>{_e(name)}</td><td>{_e(unit)}</td>{''.join(cells)}"
                       f"<td class=muted>{_e(METRICS[name].doc)}</td></tr>")
            srow = [_summary_cell(f"{name}_{i}", summary) for i in range(1, n + 1)]
            if any("data-summary" in c for c in srow):
                out.append(f"<tr><td class=muted>↳ summary.json</td><td></td>{''.join(srow)}<td></td></tr>")
        out.append("</table>")
    missing = [mv for mv in values if mv.value is None]
    if missing:
        out.append('<h2>Metrics not computed</h2><table id="not-computed"><tr><th>metric</th><th>reason</th></tr>')
        out += [f'<tr><td data-metric="{_e(mv.name)}">{_e(mv.name)}</td><td>{_e(mv.reason)}</td></tr>'
                for mv in missing]
        out.append("</table>")
    return "".join(out)


def _verdict_row(v: Verdict) -> str:
    if v.value is None:  # skipped / failed for lack of data: say why, visibly
        cells = f'<td colspan=2 class="muted why">{_e(v.message)}</td>'
    else:
        cells = f"<td class=num>{_fmt(v.value)}</td><td class=num>{_fmt(v.margin)}</td>"
    return (f"<tr><td>{_e(v.criterion)}</td><td>{_e(v.metric)}</td><td class=lim>{_e(v.limit)}</td>{cells}"
            f'<td class="{v.status}" title="{_e(v.message)}">{v.status}</td><td>{_e(v.source)}</td></tr>')


def _not_applicable_table(rows: list[tuple[str, str]]) -> str:
    if not rows:
        return ""
    return ('<h3>Criteria not applicable to this session</h3><table id="not-applicable"><tr><th>criterion</th>'
            "<th>reason</th></tr>" + "".join(f"<tr><td>{_e(c)}</td><td>{_e(w)}</td></tr>" for c, w in rows)
            + "</table>")


def _verdict_table(verdicts: list[Verdict], requirements: str) -> str:
    counts = {s: sum(v.status == s for v in verdicts) for s in ("pass", "marginal", "fail", "skipped")}
    overall = "fail" if counts["fail"] else ("marginal" if counts["marginal"] else "pass")
    head = (f'<div class="banner {overall}" id="overall">{overall.upper()}: ' +
            ", ".join(f"{n} {s}" for s, n in counts.items()) + "</div>"
            f"<p class=muted>requirements: {_e(requirements)}</p>")
    rows = ['<table id="verdicts"><tr><th>criterion</th><th>metric</th><th>limit</th><th>measured</th>'
            "<th>margin</th><th>verdict</th><th>origin of the limit</th></tr>"]
    rows += [_verdict_row(v) for v in verdicts]
    rows.append("</table>")
    return head + "".join(rows)


def _figures(plots: Sequence[Plot]) -> str:
    return "".join(f'<figure><img alt="{_e(p.title)}" src="data:image/png;base64,'
                   f'{base64.b64encode(p.png).decode("ascii")}"><figcaption>{_e(p.title)}</figcaption></figure>'
                   for p in plots)


def _messages_table(msgs: list[MessageTiming]) -> str:
    rows = ['<table id="cycle-times"><tr><th>message</th><th>count</th><th>mean [ms]</th><th>min [ms]</th>'
            "<th>max [ms]</th><th>DBC cycle [ms]</th><th>deviation [%]</th><th>violations</th></tr>"]
    def ms(x: float | None) -> str:
        return _fmt(None if x is None else x * 1e3)

    for m in msgs:
        rows.append(f"<tr><td>{_e(m.name)}</td><td class=num>{_fmt(m.count)}</td><td class=num>{ms(m.mean_s)}</td>"
                    f"<td class=num>{ms(m.min_s)}</td><td class=num>{ms(m.max_s)}</td>"
                    f"<td class=num>{ms(m.dbc_cycle_s)}</td><td class=num>{_fmt(m.deviation_pct)}</td>"
                    f"<td class=num>{_fmt(m.violations)}</td></tr>")
    return "".join(rows) + "</table>"


def _page(title: str, body: str) -> str:
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>{_e(title)}</title>'
            f"<style>{CSS}</style></head><body>{body}</body></html>\n")


def render_report(p: ReportPage) -> str:
    parts = [f"<h1>{_e(p.title)}</h1>", _kv_table(p.header)]
    problems = [s for s in p.inputs if s.status != "ok"]
    parts.append('<h2>Inputs</h2><table id="inputs"><tr><th>file</th><th>status</th><th>detail</th></tr>')
    parts += [f'<tr><td>{_e(s.name)}</td><td class="{"missing" if s.status != "ok" else ""}">{_e(s.status)}</td>'
              f"<td>{_e(s.detail)}</td></tr>" for s in p.inputs]
    parts.append("</table>")
    if problems:
        parts.append("<p class=missing>Missing or damaged inputs: "
                     + _e(", ".join(f"{s.name} ({s.status})" for s in problems)) + "</p>")
    parts.append("<h2>Verdicts</h2>" + _verdict_table(p.verdicts, p.requirements)
                 + _not_applicable_table(p.not_applicable))
    parts.append("<h2>Metrics</h2>" + _metric_tables(p.values, p.summary, p.mismatches))
    if p.mismatches:
        parts.append("<p class=missing>Differs from summary.json beyond one sample / 0.5 %: "
                     + _e(", ".join(sorted(p.mismatches))) + "</p>")
    if p.messages:
        parts.append("<h2>Timing: per-message cycle time vs DBC</h2>" + _messages_table(p.messages))
    parts.append("<h2>Plots</h2>" + _figures(p.plots))
    if p.skipped_plots:
        parts.append("<p class=muted>Plots not drawn: " +
                     _e("; ".join(f"{n}: {r}" for n, r in p.skipped_plots)) + "</p>")
    return _page(p.title, "".join(parts))


@dataclass
class ComparisonPage:
    title: str
    labels: list[str]
    values: list[list[MetricValue]]
    counts: list[dict[str, int]]
    plots: list[Plot]


def render_comparison(p: ComparisonPage) -> str:
    names: list[str] = []
    for vals in p.values:
        names += [mv.name for mv in vals if mv.name not in names and mv.value is not None]
    table = ['<table id="comparison"><tr><th>metric</th>' + "".join(f"<th>{_e(x)}</th>" for x in p.labels) + "</tr>"]
    for n in names:
        cells = []
        for vals in p.values:
            mv = next((m for m in vals if m.name == n), None)
            cells.append("<td class=muted>—</td>" if mv is None else _cell(mv, {}, set()))
        table.append(f"<tr><td>{_e(n)}</td>{''.join(cells)}</tr>")
    verdict_row = "".join(f"<td>{_e(', '.join(f'{v} {k}' for k, v in c.items()))}</td>" for c in p.counts)
    table.append(f"<tr><th>verdicts</th>{verdict_row}</tr></table>")
    body = f"<h1>{_e(p.title)}</h1><h2>Plots</h2>{_figures(p.plots)}<h2>Metrics</h2>{''.join(table)}"
    return _page(p.title, body)
