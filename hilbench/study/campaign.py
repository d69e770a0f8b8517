"""Type-test campaigns: the standard matrix of stops, each judged against the requirements.

::

    name: type_test
    scenario: ../scenarios/ep_compound_45kmh.yaml   # base: config, time base, initiation time
    load_cases: [AW0, AW1, AW2, AW3]
    speeds_kmh: [30, 60, 80]
    modes: [service, emergency, blended, pure_air]  # names of MODES, or a mapping name -> brake
    adhesion: [dry, wet]
    requirements: ../requirements/default.yaml      # optional (default: the project's)
    time_limit_s: 90                                 # optional
    chunk_size: 32                                   # optional

Modes (:data:`MODES`, a campaign may define its own as ``name: {blending: ..., steps: [...]}``):
``service`` full service (B7) with the train's blending, ``emergency`` the emergency brake
(pure air, not jerk-limited), ``blended`` a partial service step (B4) where electric and air
share the demand, ``pure_air`` full service (B7) without the electric brake.  The matrix runs
as a list-design study (:mod:`hilbench.study`), one run per cell, with verdicts, verdict
counts and the worst margin per criterion in the table; ``DIR/campaign.html`` shows the
pass/marginal/fail matrix and the worst margin per requirement.
"""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Any

from hilbench.config.loader import load_yaml
from hilbench.errors import ConfigError
from hilbench.paths import DEFAULT_CONFIG
from hilbench.study.spec import StudySpec, study_from_data

__all__ = ["CAMPAIGN_HTML", "MODES", "Campaign", "load_campaign", "write_campaign_page"]

CAMPAIGN_HTML = "campaign.html"
MODES: dict[str, dict[str, Any]] = {
    "service": {
        "kind": "driver_demand",
        "blending": "ep_compound",
        "steps": [{"time_s": 0.0, "mode": "service", "service_step": 7}],
    },
    "emergency": {"kind": "driver_demand", "blending": "pure_air", "steps": [{"time_s": 0.0, "mode": "emergency"}]},
    "blended": {
        "kind": "driver_demand",
        "blending": "ep_compound",
        "steps": [{"time_s": 0.0, "mode": "service", "service_step": 4}],
    },
    "pure_air": {
        "kind": "driver_demand",
        "blending": "pure_air",
        "steps": [{"time_s": 0.0, "mode": "service", "service_step": 7}],
    },
}
_KEYS = (
    "name",
    "scenario",
    "load_cases",
    "speeds_kmh",
    "modes",
    "adhesion",
    "requirements",
    "time_limit_s",
    "chunk_size",
)
METRICS = ("stopping_distance_m", "mean_deceleration_m_s2", "equivalent_response_time_s", "max_jerk_m_s3")


class Campaign:
    """The campaign's study plus its matrix axes (run id = row of the product, in this order)."""

    def __init__(self, study: StudySpec, axes: dict[str, list[Any]], cells: list[tuple[Any, ...]]) -> None:
        self.study = study
        self.axes = axes
        self.cells = cells


def _list(path: str, data: dict[str, Any], key: str, default: list[Any] | None = None) -> list[Any]:
    v = data.get(key, default)
    if not isinstance(v, list) or not v:
        raise ConfigError(f"{path}: {key}: expected a non-empty list, got {v!r}")
    if len({repr(x) for x in v}) != len(v):
        raise ConfigError(f"{path}: {key}: expected distinct values, got {v!r}")
    return v


def load_campaign(path: str | Path) -> Campaign:
    """:raises ConfigError: one line naming the file and key (exit code 2)."""
    path = str(path)
    data, _ = load_yaml(path)
    bad = [k for k in data if k not in _KEYS]
    if bad:
        raise ConfigError(f"{path}: {bad[0]}: unknown key (expected one of: {', '.join(_KEYS)})")
    loads = _list(path, data, "load_cases", ["AW0", "AW1", "AW2", "AW3"])
    speeds = _list(path, data, "speeds_kmh")
    for s in speeds:
        if isinstance(s, bool) or not isinstance(s, (int, float)) or not s > 0:
            raise ConfigError(f"{path}: speeds_kmh: expected speeds > 0 km/h, got {s!r}")
    raw_modes = data.get("modes", list(MODES))
    if isinstance(raw_modes, list):
        unknown = [m for m in raw_modes if m not in MODES]
        if unknown:
            raise ConfigError(
                f"{path}: modes: unknown mode {unknown[0]!r} (expected one of: {', '.join(MODES)}, "
                "or a mapping name -> brake)"
            )
        modes = {m: MODES[m] for m in raw_modes}
    elif isinstance(raw_modes, dict) and raw_modes:
        modes = {}
        for name, b in raw_modes.items():
            if not isinstance(b, dict):
                raise ConfigError(f"{path}: modes.{name}: expected a brake mapping (blending, steps), got {b!r}")
            modes[str(name)] = {"kind": "driver_demand", **b}
    else:
        raise ConfigError(f"{path}: modes: expected a list of mode names or a mapping name -> brake")
    adhesion = _list(path, data, "adhesion", ["dry", "wet"])
    req = data.get("requirements")
    base = Path(path).parent
    if req is None:
        req = str(DEFAULT_CONFIG.parent / "requirements" / "default.yaml")
    cells = list(itertools.product(loads, speeds, list(modes), adhesion))
    runs = []
    for lc, v, m, a in cells:
        r: dict[str, Any] = {
            "scenario.load_case": lc,
            "scenario.initial_speed_kmh": v,
            "scenario.brake": modes[m],
            "scenario.adhesion": a,
        }
        if "time_limit_s" in data:
            r["scenario.time_limit_s"] = data["time_limit_s"]
        runs.append(r)
    study_data: dict[str, Any] = {
        "name": data.get("name") or Path(path).stem,
        "scenario": data.get("scenario"),
        "design": {"kind": "list"},
        "runs": runs,
        "metrics": list(METRICS),
        "requirements": req,
        "chunk_size": data.get("chunk_size", 32),
    }
    spec = study_from_data(study_data, path, base_dir=base)
    labels = tuple(f"{lc} {v:g} km/h {m} {a}" for lc, v, m, a in cells)
    from dataclasses import replace

    spec = replace(spec, labels=labels)
    return Campaign(spec, {"load_case": loads, "speed_kmh": speeds, "mode": list(modes), "adhesion": adhesion}, cells)


def write_campaign_page(c: Campaign, out: Path, table: Any, kept: dict[int, Path]) -> Path:
    """``DIR/campaign.html``: pass/marginal/fail matrix and the worst margin per requirement."""
    import html

    from hilbench.report.html import CSS
    from hilbench.report.requirements import load_requirements

    def e(x: object) -> str:
        return html.escape(str(x), quote=True)

    rows = {r["run_id"]: r for r in table.to_pylist()}
    reqs = load_requirements(c.study.requirements) if c.study.requirements else None
    index = {cell: i for i, cell in enumerate(c.cells)}
    cols = list(itertools.product(c.axes["mode"], c.axes["adhesion"]))
    head = "<tr><th>load</th><th>v0 [km/h]</th>" + "".join(f"<th>{e(m)}<br>{e(a)}</th>" for m, a in cols) + "</tr>"
    body = []
    totals = {"pass": 0, "marginal": 0, "fail": 0, "skipped": 0, "error": 0}
    for lc in c.axes["load_case"]:
        for v in c.axes["speed_kmh"]:
            cells = []
            for m, a in cols:
                i = index[(lc, v, m, a)]
                r = rows.get(i)
                if r is None:
                    cells.append("<td class=skipped>not run</td>")
                    continue
                if r["status"] != "ok":
                    totals["error"] += 1
                    cells.append(f'<td class=fail title="{e(r["error"])}">error</td>')
                    continue
                st = r.get("verdict") or "skipped"
                totals[st] += 1
                txt = f"{st}<br><small>{r.get('n_fail', 0)}F {r.get('n_marginal', 0)}M {r.get('n_pass', 0)}P</small>"
                if i in kept:
                    txt = f'<a href="{e(kept[i].relative_to(out).as_posix())}/report.html">{txt}</a>'
                cells.append(f'<td class="{e(st)}" data-run="{i}">{txt}</td>')
            body.append(f"<tr><th>{e(lc)}</th><th>{v:g}</th>{''.join(cells)}</tr>")
    worst = ['<table id="worst"><tr><th>requirement</th><th>worst margin</th><th>run</th><th>status</th></tr>']
    for cr in reqs.criteria if reqs else ():
        col = f"margin:{cr.id}"
        vals = [(r[col], i) for i, r in rows.items() if r.get(col) is not None]
        if not vals:
            worst.append(f"<tr><td>{e(cr.id)}</td><td colspan=3 class=muted>not applicable to any run</td></tr>")
            continue
        m, i = min(vals)
        st = "fail" if m < 0 else ("marginal" if m < cr.marginal else "pass")
        worst.append(
            f"<tr><td>{e(cr.id)}</td><td class=num>{m:.4g}</td><td>{i}: {e(rows[i].get('label', ''))}</td>"
            f"<td class={st}>{st}</td></tr>"
        )
    summary = ", ".join(f"{n} {k}" for k, n in totals.items() if n)
    page = (
        f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>Campaign {e(c.study.name)}</title>'
        f"<style>{CSS}</style></head><body><h1>Type-test campaign — {e(c.study.name)}</h1>"
        f"<p>{len(c.cells)} runs: {e(summary)}; requirements <code>{e(c.study.requirements)}</code>; "
        "table <code>results.parquet</code>; cell = the worst verdict of the run (counts F/M/P)</p>"
        f"<h2>Verdict matrix</h2><table id=matrix>{head}{''.join(body)}</table>"
        f"<h2>Worst margin per requirement</h2>{''.join(worst)}</table></body></html>\n"
    )
    p = out / CAMPAIGN_HTML
    p.write_text(page, encoding="utf-8")
    return p
