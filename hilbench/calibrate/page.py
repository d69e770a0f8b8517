"""``calibration.html``: self-contained page of a calibration (PNG plots inline, no network).

Per record: measured vs simulated before (start values) and after the fit, and the
residual after; then the parameter table (start, fitted, standard error, 95 % interval,
bound hit), the correlation matrix and what the records cannot identify.  The simulated
curves are those of the fit itself (measured + residual), no extra simulation.
"""

from __future__ import annotations

import base64
import html
import math
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from hilbench.calibrate.fit import FitResult
from hilbench.calibrate.residuals import Layout
from hilbench.report.html import CSS
from hilbench.report.plots import png_bytes

__all__ = ["CALIBRATION_HTML", "write_page"]

CALIBRATION_HTML = "calibration.html"


def _e(x: Any) -> str:
    return html.escape(str(x), quote=True)


def _g(v: float | None, spec: str = ".4g") -> str:
    return "—" if v is None or not math.isfinite(v) else format(v, spec)


def _img(png: bytes, alt: str) -> str:
    return (
        f'<figure><img alt="{_e(alt)}" src="data:image/png;base64,{base64.b64encode(png).decode()}">'
        f"<figcaption>{_e(alt)}</figcaption></figure>"
    )


def _record_plot(rec: Any, slices: Any, r0: np.ndarray, r: np.ndarray) -> bytes | None:
    if not rec.channels:
        return None
    n = len(rec.channels)
    fig = Figure(figsize=(11, 2.9 * n + 0.4), constrained_layout=True)
    axes = fig.subplots(n, 2, squeeze=False, gridspec_kw={"width_ratios": [2.2, 1]})
    for k, c in enumerate(rec.channels):
        f = c.sigma / math.sqrt(c.weight)
        before = c.y + r0[slices[k]] * f
        after = c.y + r[slices[k]] * f
        ax = axes[k][0]
        ax.plot(c.t, c.y, ".", ms=1.6, color="0.35", label="measured")
        ax.plot(c.t, before, lw=1.0, color="tab:orange", alpha=0.9, label="simulated, start values")
        ax.plot(c.t, after, lw=1.2, color="tab:blue", label="simulated, fitted")
        ax.set_title(f"{c.label} (vs {c.signal})", fontsize=10)
        ax.set_xlabel("time [s]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="best")
        ax2 = axes[k][1]
        ax2.plot(c.t, after - c.y, lw=0.7, color="tab:blue", label="fitted")
        ax2.plot(c.t, before - c.y, lw=0.7, color="tab:orange", alpha=0.6, label="start")
        lim = 4 * float(np.sqrt(np.mean((after - c.y) ** 2))) or 1.0
        ax2.set_ylim(-lim, lim)
        ax2.axhline(0, color="0.3", lw=0.6)
        ax2.set_title("residual simulated − measured", fontsize=10)
        ax2.set_xlabel("time [s]")
        ax2.grid(True, alpha=0.3)
        ax2.legend(fontsize=8, loc="best")
    return png_bytes(fig)


def write_page(out: Path, fit: FitResult, lay: Layout, data: dict[str, Any]) -> Path:
    parts = [f"<h1>Calibration — {_e(Path(data['scenario']).name)}</h1>"]
    ok = fit.converged and not fit.not_identifiable
    status = "converged" if fit.converged else f"NOT converged: {fit.reason}"
    parts.append(
        f'<div class="banner {"pass" if ok else "fail"}">{_e(status)}'
        + (f" — {len(fit.not_identifiable)} direction(s) not identifiable" if fit.not_identifiable else "")
        + "</div>"
    )
    parts.append(
        "<table>"
        + "".join(
            f"<tr><th>{_e(k)}</th><td>{_e(v)}</td></tr>"
            for k, v in [
                ("scenario", data["scenario"]),
                ("config", data["config"]),
                ("model", data["model"]),
                ("method", f"{data['method']}, loss {data['loss']}"),
                (
                    "simulations",
                    f"{fit.simulations} (budget {data['budget_simulations']}), {fit.wall_s:.1f} s wall "
                    f"with {data['jobs']} job(s): the fit only, from the first simulation to the last",
                ),
                ("residuals", f"{fit.r.size} (dof {fit.dof}), residual scale s² = {fit.s2:.3g}"),
                ("condition number (log parameters)", _g(fit.condition_number, ".3g")),
            ]
        )
        + "</table>"
    )
    if fit.not_identifiable:
        parts.append(
            "<h2>Not identifiable</h2><ul>"
            + "".join(
                f"<li>{_e(d['words'])} (singular value ratio {d['singular_value_ratio']:.1e})</li>"
                for d in fit.not_identifiable
            )
            + "</ul>"
        )
    parts.append(
        "<h2>Parameters</h2><table><tr><th>key</th><th>start</th><th>fitted</th><th>standard error</th>"
        "<th>95 % interval</th><th>bounds</th><th>bound hit</th></tr>"
    )
    for i, p in enumerate(fit.params):
        ci = fit.ci[i]
        se = fit.se[i]
        fitted = _g(float(fit.x[i])) if se is not None else f"not identifiable (end {_g(float(fit.x[i]))})"
        parts.append(
            f"<tr><td>{_e(p.path)}</td><td class=num>{_g(p.start)}</td><td class=num>{_e(fitted)}</td>"
            f"<td class=num>{_g(se, '.3g')}{'' if se is None or fit.x[i] == 0 else f' ({100 * se / abs(fit.x[i]):.2g} %)'}</td>"
            f"<td class=num>{'—' if ci is None else f'{ci[0]:.4g} … {ci[1]:.4g}'}</td>"
            f"<td class=num>{p.lo:.4g} … {p.hi:.4g}</td><td>{_e(fit.bound_hit[i] or 'no')}</td></tr>"
        )
    parts.append("</table>")
    names = [
        p.path.rsplit(".", 2)[-2] + "." + p.path.rsplit(".", 1)[-1] if p.path.count(".") else p.path for p in fit.params
    ]
    parts.append(
        "<h3>Correlation</h3><table><tr><th></th>"
        + "".join(f"<th>{_e(n)}</th>" for n in names)
        + "</tr>"
        + "".join(
            f"<tr><th>{_e(n)}</th>" + "".join(f"<td class=num>{_g(v, '+.3f')}</td>" for v in row) + "</tr>"
            for n, row in zip(names, fit.corr)
        )
        + "</table>"
    )
    parts.append("<h2>Records</h2>")
    for rec, slices, st0, st in zip(lay.records, lay.slices, data["records_start"], data["records"]):
        parts.append(f"<h3>{_e(rec.path)} ({_e(rec.kind)})</h3>")
        if rec.channels:
            parts.append(
                "<table><tr><th>column</th><th>vs</th><th>samples</th><th>σ</th><th>RMS start</th>"
                "<th>RMS fitted</th></tr>"
                + "".join(
                    f"<tr><td>{_e(a['column'])}</td><td>{_e(a['signal'])}</td><td class=num>{a['samples']}</td>"
                    f"<td class=num>{a['sigma']:.3g}</td><td class=num>{a['rms']:.4g}</td>"
                    f"<td class=num>{b['rms']:.4g}</td></tr>"
                    for a, b in zip(st0["channels"], st["channels"])
                )
                + "</table>"
            )
            png = _record_plot(rec, slices, fit.r0, fit.r)
            if png is not None:
                parts.append(_img(png, f"{rec.path.name}: measured vs simulated before and after the fit, residuals"))
        if rec.scalars:
            parts.append(
                "<table><tr><th>result</th><th>measured</th><th>σ</th><th>simulated, start</th>"
                "<th>simulated, fitted</th></tr>"
                + "".join(
                    f"<tr><td>{_e(a['name'])}</td><td class=num>{a['measured']:.4g}</td>"
                    f"<td class=num>{a['sigma']:.3g}</td><td class=num>{a['simulated']:.4g}</td>"
                    f"<td class=num>{b['simulated']:.4g}</td></tr>"
                    for a, b in zip(st0["scalars"], st["scalars"])
                )
                + "</table>"
            )
    body = "\n".join(parts)
    page = (
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>Calibration</title><style>{CSS}</style>"
        f"</head><body>{body}</body></html>\n"
    )
    path = out / CALIBRATION_HTML
    path.write_text(page, encoding="utf-8")
    return path
