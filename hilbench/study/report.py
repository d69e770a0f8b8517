"""``DIR/report.html`` of a study: what engineers look at, self-contained (PNG plots inline).

Sections: the table summary (runs ok/failed, per column min/median/max); sensitivity per
metric — Sobol first-order S1 and total ST with their confidence intervals (Saltelli design)
or Morris μ*/σ (Morris design), computed by SALib; scatter matrices of parameters vs
metrics; the Pareto front when two objectives are given; the constraint-feasible region
over the first two parameters; the best runs, linked to their kept folders.
"""

from __future__ import annotations

import base64
import html
import math
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from hilbench.report.html import CSS
from hilbench.report.plots import png_bytes
from hilbench.study.design import salib_problem, unit_design
from hilbench.study.keep import feasible
from hilbench.study.spec import StudySpec

__all__ = ["REPORT_HTML", "pareto_front", "sensitivity", "write_study_report"]

REPORT_HTML = "report.html"
MAX_SCATTER_POINTS = 4000


def _e(x: Any) -> str:
    return html.escape(str(x), quote=True)


def _f(v: Any) -> str:
    return "—" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.4g}"


def _img(fig: Figure, alt: str) -> str:
    data = base64.b64encode(png_bytes(fig)).decode("ascii")
    return (
        f'<figure><img alt="{_e(alt)}" src="data:image/png;base64,{data}"><figcaption>{_e(alt)}</figcaption></figure>'
    )


def _column(rows: list[dict[str, Any]], name: str) -> np.ndarray:
    return np.array([np.nan if r.get(name) is None else float(r[name]) for r in rows])


def sensitivity(spec: StudySpec, rows: list[dict[str, Any]], metric: str) -> dict[str, Any] | None:
    """SALib indices of ``metric`` (None without a Saltelli/Morris design, or with missing runs/values)."""
    kind = spec.design.kind
    if kind not in ("saltelli", "morris"):
        return None
    by_id = {r["run_id"]: r for r in rows}
    u = unit_design(spec)
    if len(by_id) != u.shape[0]:
        return None
    y = np.array([np.nan if by_id[i].get(metric) is None else float(by_id[i][metric]) for i in range(u.shape[0])])
    if not np.all(np.isfinite(y)) or np.ptp(y) == 0.0:
        return None
    problem = salib_problem(spec)
    if kind == "saltelli":
        from SALib.analyze import sobol

        r = sobol.analyze(problem, y, calc_second_order=spec.design.second_order, seed=spec.design.seed)
        return {"kind": "sobol", "S1": r["S1"], "S1_conf": r["S1_conf"], "ST": r["ST"], "ST_conf": r["ST_conf"]}
    from SALib.analyze import morris

    r = morris.analyze(problem, u, y, num_levels=spec.design.levels, seed=spec.design.seed)
    return {
        "kind": "morris",
        "mu_star": np.asarray(r["mu_star"]),
        "mu_star_conf": np.asarray(r["mu_star_conf"]),
        "sigma": np.asarray(r["sigma"]),
    }


def pareto_front(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Mask of the non-dominated points when both ``a`` and ``b`` are minimised."""
    n = a.shape[0]
    mask = np.isfinite(a) & np.isfinite(b)
    out = np.zeros(n, dtype=bool)
    idx = np.flatnonzero(mask)
    order = idx[np.lexsort((b[idx], a[idx]))]
    best_b = math.inf
    for i in order:
        if b[i] < best_b:
            out[i] = True
            best_b = b[i]
    return out


def _sens_plot(spec: StudySpec, metric: str, s: dict[str, Any]) -> str:
    names = list(spec.param_names)
    x = np.arange(len(names))
    fig = Figure(figsize=(7.5, 2.8), layout="constrained")
    ax = fig.add_subplot()
    if s["kind"] == "sobol":
        ax.bar(x - 0.2, s["S1"], 0.4, yerr=s["S1_conf"], capsize=3, label="S1 (first order)")
        ax.bar(x + 0.2, s["ST"], 0.4, yerr=s["ST_conf"], capsize=3, label="ST (total)")
        ax.set_ylabel("Sobol index")
        ax.axhline(0.0, color="k", lw=0.5)
    else:
        ax.bar(x - 0.2, s["mu_star"], 0.4, yerr=s["mu_star_conf"], capsize=3, label="μ*")
        ax.bar(x + 0.2, s["sigma"], 0.4, label="σ")
        ax.set_ylabel(f"{metric} per unit range")
    ax.set_xticks(x, names, rotation=12, fontsize=8)
    ax.legend(fontsize=8)
    ax.set_title(metric, fontsize=10)
    return _img(fig, f"sensitivity of {metric} ({'Sobol S1/ST, 95 % CI' if s['kind'] == 'sobol' else 'Morris μ*/σ'})")


def _sens_table(spec: StudySpec, metric: str, s: dict[str, Any]) -> str:
    rows = [
        f"<tr><th>{_e(metric)}</th>"
        + (
            "<th>S1</th><th>±95 %</th><th>ST</th><th>±95 %</th>"
            if s["kind"] == "sobol"
            else "<th>μ*</th><th>±95 %</th><th>σ</th>"
        )
        + "</tr>"
    ]
    for j, n in enumerate(spec.param_names):
        if s["kind"] == "sobol":
            cells = [s["S1"][j], s["S1_conf"][j], s["ST"][j], s["ST_conf"][j]]
        else:
            cells = [s["mu_star"][j], s["mu_star_conf"][j], s["sigma"][j]]
        rows.append(f"<tr><td>{_e(n)}</td>" + "".join(f"<td class=num>{_f(float(c))}</td>" for c in cells) + "</tr>")
    return f'<table class="sensitivity" data-metric="{_e(metric)}">' + "".join(rows) + "</table>"


def _scatter_matrix(spec: StudySpec, rows: list[dict[str, Any]]) -> str:
    numeric = [p for p in spec.param_names if np.all(np.isfinite(_column_safe(rows, p)))]
    mets = list(spec.metrics)
    if not numeric or not mets:
        return "<p class=muted>no numeric parameters to plot</p>"
    sub = rows if len(rows) <= MAX_SCATTER_POINTS else rows[:: math.ceil(len(rows) / MAX_SCATTER_POINTS)]
    fig = Figure(figsize=(2.2 * len(numeric) + 0.8, 1.9 * len(mets) + 0.6), layout="constrained")
    axes = fig.subplots(len(mets), len(numeric), squeeze=False)
    ok = [r for r in sub if r["status"] == "ok"]
    for i, m in enumerate(mets):
        y = _column(ok, m)
        for j, p in enumerate(numeric):
            ax = axes[i][j]
            ax.scatter(_column(ok, p), y, s=4, alpha=0.5)
            if i == len(mets) - 1:
                ax.set_xlabel(p.split(".")[-1], fontsize=8)
            if j == 0:
                ax.set_ylabel(m, fontsize=8)
            ax.tick_params(labelsize=7)
    return _img(fig, "scatter matrix: parameters (columns) vs metrics (rows)")


def _column_safe(rows: list[dict[str, Any]], name: str) -> np.ndarray:
    try:
        return _column(rows, name)
    except (TypeError, ValueError):
        return np.array([np.nan])


def _pareto(spec: StudySpec, rows: list[dict[str, Any]]) -> tuple[str, set[int]]:
    if len(spec.objectives) != 2:
        return "", set()
    (ma, sa), (mb, sb) = spec.objectives
    ok = [r for r in rows if r["status"] == "ok"]
    a, b = _column(ok, ma), _column(ok, mb)
    front = pareto_front(a if sa == "minimize" else -a, b if sb == "minimize" else -b)
    feas = np.array([feasible(spec, r) for r in ok], dtype=bool)
    fig = Figure(figsize=(6.5, 4.0), layout="constrained")
    ax = fig.add_subplot()
    ax.scatter(a[~feas], b[~feas], s=6, c="#bbb", label="infeasible")
    ax.scatter(a[feas], b[feas], s=6, c="#4a7ebb", label="feasible")
    o = np.argsort(a[front])
    ax.plot(a[front][o], b[front][o], "o-", c="#c33", ms=4, label="Pareto front (all runs)")
    ax.set_xlabel(f"{ma} ({sa})")
    ax.set_ylabel(f"{mb} ({sb})")
    ax.legend(fontsize=8)
    ids = {ok[i]["run_id"] for i in np.flatnonzero(front)}
    return _img(fig, f"Pareto front: {ma} vs {mb}"), ids


def _feasible_region(spec: StudySpec, rows: list[dict[str, Any]]) -> str:
    if not spec.constraints:
        return ""
    ps = [p for p in spec.param_names if np.all(np.isfinite(_column_safe(rows, p)))][:2]
    if len(ps) < 2:
        return "<p class=muted>feasible region: needs two numeric parameters</p>"
    feas = np.array([r["status"] == "ok" and feasible(spec, r) for r in rows], dtype=bool)
    x, y = _column(rows, ps[0]), _column(rows, ps[1])
    fig = Figure(figsize=(6.0, 4.0), layout="constrained")
    ax = fig.add_subplot()
    ax.scatter(x[~feas], y[~feas], s=8, c="#d77", marker="x", label="violates a constraint (or failed)")
    ax.scatter(x[feas], y[feas], s=8, c="#3a3", label="meets every constraint")
    ax.set_xlabel(ps[0])
    ax.set_ylabel(ps[1])
    ax.legend(fontsize=8)
    cons = ", ".join(
        f"{m}{' ≥ ' + _f(lo) if lo is not None else ''}{' ≤ ' + _f(hi) if hi is not None else ''}"
        for m, lo, hi in spec.constraints
    )
    return _img(fig, f"constraint-feasible region ({cons}): {int(feas.sum())} of {len(rows)} runs")


def _summary_table(spec: StudySpec, rows: list[dict[str, Any]]) -> str:
    ok = [r for r in rows if r["status"] == "ok"]
    out = ['<table id="summary"><tr><th>column</th><th>n</th><th>min</th><th>median</th><th>max</th></tr>']
    for name in [*spec.param_names, *spec.metrics, "wall_time_s", "sim_time_s"]:
        v = _column_safe(ok, name)
        v = v[np.isfinite(v)]
        if v.size == 0:
            out.append(f"<tr><td>{_e(name)}</td><td class=num>0</td><td>—</td><td>—</td><td>—</td></tr>")
            continue
        out.append(
            f"<tr><td>{_e(name)}</td><td class=num>{v.size}</td><td class=num>{_f(float(v.min()))}</td>"
            f"<td class=num>{_f(float(np.median(v)))}</td><td class=num>{_f(float(v.max()))}</td></tr>"
        )
    return "".join(out) + "</table>"


def _best_table(spec: StudySpec, rows: list[dict[str, Any]], kept: dict[int, Path], out: Path, front: set[int]) -> str:
    from hilbench.study.keep import select_runs

    if spec.objectives:
        import pyarrow as pa

        ids = select_runs(spec, pa.Table.from_pylist(rows), ["best:10"])
        title = f"best runs by {spec.objectives[0][0]} ({spec.objectives[0][1]}; feasible first)"
    else:
        ids = sorted(kept)[:20]
        title = "kept runs"
    if not ids:
        return ""
    by_id = {r["run_id"]: r for r in rows}
    cols = [*spec.param_names, *spec.metrics]
    head = "<tr><th>run</th>" + "".join(f"<th>{_e(c)}</th>" for c in cols) + "<th>feasible</th><th>folder</th></tr>"
    body = []
    for i in ids:
        r = by_id[i]
        link = (
            f'<a href="{_e(kept[i].relative_to(out).as_posix())}/report.html">{_e(kept[i].name)}</a>'
            if i in kept
            else "<span class=muted>not kept (--keep)</span>"
        )
        mark = " ★" if i in front else ""
        body.append(
            f"<tr><td>{i}{mark}</td>"
            + "".join(f"<td class=num>{_e(_cellv(r.get(c)))}</td>" for c in cols)
            + f"<td>{'yes' if feasible(spec, r) else 'no'}</td><td>{link}</td></tr>"
        )
    note = "<p class=muted>★ on the Pareto front</p>" if front else ""
    return f"<h2>{_e(title)}</h2><table id=best>{head}{''.join(body)}</table>{note}"


def _cellv(v: Any) -> str:
    return _f(v) if isinstance(v, float) or v is None else str(v)


def write_study_report(spec: StudySpec, out: Path, table: Any, kept: dict[int, Path]) -> Path:
    rows = table.to_pylist()
    n_fail = sum(r["status"] != "ok" for r in rows)
    parts = [
        f"<h1>Parameter study — {_e(spec.name)}</h1>",
        f"<p>{len(rows)} runs ({len(rows) - n_fail} ok, {n_fail} failed); design {_e(spec.design.kind)}"
        f"{', ' + str(spec.design.samples) + ' samples' if spec.design.samples else ''}, seed "
        f"{spec.design.seed}; base scenario <code>{_e(spec.scenario)}</code>; table "
        "<code>results.parquet</code></p>",
        "<h2>Results summary</h2>",
        _summary_table(spec, rows),
    ]
    if n_fail:
        errs: dict[str, int] = {}
        for r in rows:
            if r["status"] != "ok":
                errs[str(r["error"])] = errs.get(str(r["error"]), 0) + 1
        parts.append(
            "<h3>failed runs</h3><table>"
            + "".join(f"<tr><td class=num>{n}</td><td>{_e(e)}</td></tr>" for e, n in sorted(errs.items()))
            + "</table>"
        )
    sens = [(m, sensitivity(spec, rows, m)) for m in spec.metrics] if spec.design.kind in ("saltelli", "morris") else []
    if sens:
        parts.append("<h2>Sensitivity</h2>")
        for m, s in sens:
            if s is None:
                parts.append(f"<p class=muted>{_e(m)}: not computed (missing runs or values, or a constant metric)</p>")
            else:
                parts += [_sens_plot(spec, m, s), _sens_table(spec, m, s)]
    parts += ["<h2>Parameters vs metrics</h2>", _scatter_matrix(spec, rows)]
    pareto, front = _pareto(spec, rows)
    if pareto:
        parts += ["<h2>Pareto front</h2>", pareto]
    region = _feasible_region(spec, rows)
    if region:
        parts += ["<h2>Feasible region</h2>", region]
    parts.append(_best_table(spec, rows, kept, out, front))
    page = (
        f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>Study {_e(spec.name)}</title>'
        f"<style>{CSS}</style></head><body>{''.join(parts)}</body></html>\n"
    )
    path = out / REPORT_HTML
    path.write_text(page, encoding="utf-8")
    return path
