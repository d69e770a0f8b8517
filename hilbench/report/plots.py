"""Report figures as PNG bytes (matplotlib Agg canvas; no pyplot, no global backend state).

Each plot function takes the session's :class:`~hilbench.report.session.Signals`
(and timing, and the brake initiation time t0) and returns a :class:`Plot`, or raises
:class:`PlotUnavailable` with the missing inputs.

Layout rules (checked by tests/report/test_render.py from the rendered page):

* time axes run from brake initiation, ``t − t0``, and mark t0; distance counts from t0;
* every axis label carries its unit in brackets;
* legends sit outside the axes (``fig.legend(loc="outside ...")`` under the constrained
  layout engine); each :class:`Plot` records its axis labels and any legend box that
  overlaps a plotted line's bounding box, measured on the drawn canvas;
* bogies with identical traces are drawn once and labelled ``bogies 3–4`` (the others
  would hide under them); per-bogie pressures are small multiples, one panel per bogie.
"""

from __future__ import annotations

import io
from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from hilbench.report import timing as timing_mod
from hilbench.report.session import Signals

__all__ = [
    "Plot",
    "PlotUnavailable",
    "session_plots",
    "comparison_plots",
    "png_bytes",
    "identical_groups",
    "group_label",
    "IDENTICAL_KPA",
]

DPI = 90
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
IDENTICAL_KPA = 0.5
"""Two bogies' pressure traces within this everywhere are drawn once (kPa)."""
T_AXIS = "time since brake initiation t − t0 [s]"


class Plot(NamedTuple):
    title: str
    png: bytes
    labels: tuple[tuple[str, str], ...] = ()
    """(x label, y label) of every axes that shows data."""
    overlaps: tuple[str, ...] = ()
    """Legend boxes that overlap a plotted line's bounding box (should be empty)."""
    note: str = ""
    """One line under the figure (e.g. which bogies are identical)."""


class PlotUnavailable(Exception):
    """The plot's inputs are missing (reason in the message)."""


def png_bytes(fig: Figure) -> bytes:
    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI)
    return buf.getvalue()


def _overlaps(fig: Figure) -> tuple[str, ...]:
    """Legend boxes (figure and axes legends) that intersect a data line's extent, on the canvas."""
    fig.canvas.draw()
    r = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    legends: list[Any] = list(fig.legends) + [a.get_legend() for a in fig.axes if a.get_legend() is not None]
    out = []
    for lg in legends:
        box = lg.get_window_extent(r)
        for ax in fig.axes:
            for ln in ax.get_lines():
                if ln.get_gid() == "t0" or np.size(ln.get_xdata()) < 2:
                    continue
                lb = ln.get_window_extent(r)
                clip = ax.get_window_extent(r)
                x0, x1 = max(lb.x0, clip.x0), min(lb.x1, clip.x1)
                y0, y1 = max(lb.y0, clip.y0), min(lb.y1, clip.y1)
                if x0 < box.x1 and box.x0 < x1 and y0 < box.y1 and box.y0 < y1:
                    out.append(f"legend over {ln.get_label() or 'a line'}")
    return tuple(out)


def _colspan(ax: Any) -> Any:
    spec = ax.get_subplotspec()
    return None if spec is None else spec.colspan


def _plot(fig: Figure, title: str, note: str = "") -> Plot:
    FigureCanvasAgg(fig)
    labels = []
    for ax in fig.axes:
        if not ax.has_data():
            continue
        xl = ax.get_xlabel() or next(
            (
                a.get_xlabel()
                for a in fig.axes
                if a.get_xlabel() and _colspan(a) is not None and _colspan(a) == _colspan(ax)
            ),
            "",
        )
        labels.append((xl, ax.get_ylabel()))
    overlaps = _overlaps(fig)
    return Plot(title, png_bytes(fig), tuple(labels), overlaps, note)


def _need(sig: Signals | None, *names: str) -> Signals:
    if sig is None:
        raise PlotUnavailable("no usable signals.csv")
    missing = [n for n in names if n not in sig]
    if missing:
        raise PlotUnavailable("missing column(s) " + ", ".join(missing))
    return sig


def _need_indexed(sig: Signals, base: str) -> dict[int, np.ndarray]:
    cols = sig.indexed(base)
    if not cols:
        raise PlotUnavailable(f"missing columns {base}_<n>")
    return cols


def _fig(rows: int, height: float = 2.2, cols: int = 1, width: float = 11.0) -> tuple[Figure, np.ndarray]:
    fig = Figure(figsize=(width, height * rows), layout="constrained")
    axes = fig.subplots(rows, cols, sharex=True, squeeze=False)
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel(T_AXIS)
    return fig, axes


def _time(sig: Signals, t0: float) -> np.ndarray:
    return np.asarray(sig.get("time_s"), dtype=np.float64) - t0


def _mark_t0(axes: Any, t0: float | None) -> None:
    """A dotted vertical line at t − t0 = 0 on every axes (in the first one's legend)."""
    text = "t0: each session's brake initiation" if t0 is None else f"t0 = {t0:.2f} s (brake initiation)"
    for i, ax in enumerate(axes):
        ln = ax.axvline(0.0, color="0.35", lw=0.8, ls=":", label=text if i == 0 else "_t0")
        ln.set_gid("t0")


def _axes_legends(axes: Any) -> None:
    """One legend per axes, outside it on the right (the constrained layout makes room)."""
    for ax in axes:
        if any(not h.get_label().startswith("_") for h in ax.get_lines() + list(ax.collections)):
            ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=8)


def identical_groups(
    cols: dict[int, np.ndarray], extra: dict[int, np.ndarray] | None = None, tol: float = IDENTICAL_KPA
) -> list[list[int]]:
    """Indices grouped by identical traces (max |difference| ≤ tol, in ``cols`` and ``extra``)."""
    groups: list[list[int]] = []
    for i, x in cols.items():
        for g in groups:
            j = g[0]
            same = np.nanmax(np.abs(x - cols[j])) <= tol if x.size else True
            if same and extra and i in extra and j in extra:
                same = bool(np.nanmax(np.abs(extra[i] - extra[j])) <= tol)
            if same:
                g.append(i)
                break
        else:
            groups.append([i])
    return groups


def group_label(g: Sequence[int], noun: str = "bogie") -> str:
    if len(g) == 1:
        return f"{noun} {g[0]}"
    if list(g) == list(range(g[0], g[0] + len(g))):
        return f"{noun}s {g[0]}–{g[-1]}"
    return f"{noun}s " + ", ".join(map(str, g))


def identical_note(groups: list[list[int]], noun: str = "bogie", drawn_once: bool = True) -> str:
    same = [group_label(g, noun) for g in groups if len(g) > 1]
    return "; ".join(f"{s} identical" + (" (drawn once)" if drawn_once else "") for s in same)


def _legend(
    fig: Figure, handles: Sequence[Any] | None = None, labels: Sequence[str] | None = None, ncols: int = 1
) -> None:
    if handles is None:
        fig.legend(loc="outside right upper", fontsize=8, ncols=ncols)
    else:
        fig.legend(
            list(handles),
            list(labels or [str(h.get_label()) for h in handles]),
            loc="outside right upper",
            fontsize=8,
            ncols=ncols,
        )


def plot_stop(sig: Signals | None, _timing: Any = None, t0: float = 0.0) -> Plot:
    """First screen: speed, deceleration (achieved, commanded) and BC pressure per bogie."""
    s = _need(sig, "time_s", "speed_m_s")
    t = _time(s, t0)
    fig, axes = _fig(3, 2.0)
    a1, a2, a3 = axes[:, 0]
    a1.plot(t, s.get("speed_m_s") * 3.6, color="C0", label="speed")  # type: ignore[operator]
    a1.set_ylabel("speed [km/h]")
    if "accel_m_s2" in s:
        a2.plot(t, -s.get("accel_m_s2"), color="C2", lw=1.0, label="deceleration")  # type: ignore[operator]
    if "brake_demand_m_s2" in s:
        a2.plot(t, s.get("brake_demand_m_s2"), color="k", ls="--", lw=1, label="commanded")
    a2.set_ylabel("deceleration [m/s²]")
    bc = s.indexed("bc_pressure_kpa")
    note = ""
    if bc:
        groups = identical_groups(bc)
        colours = ("C3", "C4", "C1", "C5", "C6", "C7")
        for i, g in enumerate(groups):  # the first drawn thickest: a near-identical later one stays visible
            a3.plot(
                t,
                bc[g[0]],
                color=colours[i % len(colours)],
                lw=1.0 + 1.2 * (len(groups) - 1 - i) / max(1, len(groups) - 1),
                label=group_label(g),
            )
        note = identical_note(groups)
    a3.set_ylabel("BC pressure [kPa(g)]")
    _mark_t0(axes[:, 0], t0)
    _axes_legends(axes[:, 0])
    return _plot(fig, "Stop: speed, deceleration and brake-cylinder pressure", note)


def plot_distance(sig: Signals | None, _timing: Any = None, t0: float = 0.0) -> Plot:
    s = _need(sig, "time_s", "distance_m")
    t = _time(s, t0)
    d = s.get("distance_m")
    fig, axes = _fig(1, 2.4)
    ax = axes[0, 0]
    after = t >= 0.0
    d = np.asarray(d, dtype=np.float64)
    ax.plot(
        t[after],
        (d - float(np.interp(t0, np.asarray(s.get("time_s"), dtype=np.float64), d)))[after],
        color="C1",
        label="distance from t0",
    )
    ax.set_ylabel("distance from brake initiation [m]")
    _mark_t0([ax], t0)
    _axes_legends([ax])
    return _plot(fig, "Distance from brake initiation")


def _per_bogie(sig: Signals | None, base: str, ylabel: str, title: str, t0: float, target: str | None = None) -> Plot:
    """Small multiples: one panel per bogie (rows = cars, columns = bogie a/b)."""
    s = _need(sig, "time_s")
    cols = _need_indexed(s, base)
    t = _time(s, t0)
    tg = s.indexed(target) if target else {}
    n = max(cols)
    rows = (n + 1) // 2
    fig = Figure(figsize=(11, 1.7 * rows + 0.6), layout="constrained")
    axes = fig.subplots(rows, 2, sharex=True, sharey=True, squeeze=False)
    groups = identical_groups(cols, tg)
    twin_of = {b: g for g in groups for b in g}
    for b in range(1, 2 * rows + 1):
        ax = axes[(b - 1) // 2, (b - 1) % 2]
        ax.grid(True, alpha=0.3)
        if b not in cols:
            ax.set_visible(False)
            continue
        ax.plot(t, cols[b], color="C0", lw=1.2, label="measured" if b == 1 else "_")
        if b in tg:
            ax.plot(t, tg[b], color="C3", lw=0.9, ls="--", label="setpoint" if b == 1 else "_")
        g = twin_of[b]
        same = f" (= {group_label([x for x in g if x != b])})" if len(g) > 1 else ""
        ax.set_title(f"bogie {b}, car {(b + 1) // 2}{same}", fontsize=9, loc="left")
        ax.set_ylabel(ylabel)
        ax.axvline(0.0, color="0.35", lw=0.8, ls=":", label="_t0").set_gid("t0")
    for ax in axes[-1]:
        ax.set_xlabel(T_AXIS)
    handles = [Line2D([], [], color="C0", lw=1.2)]
    labels = ["measured"]
    if tg:
        handles.append(Line2D([], [], color="C3", lw=0.9, ls="--"))
        labels.append("load-weighed setpoint")
    handles.append(Line2D([], [], color="0.35", lw=0.8, ls=":"))
    labels.append(f"t0 = {t0:.2f} s")
    _legend(fig, handles, labels)
    return _plot(fig, title, identical_note(groups, drawn_once=False))


def plot_bc(sig: Signals | None, _t: Any = None, t0: float = 0.0) -> Plot:
    return _per_bogie(
        sig, "bc_pressure_kpa", "BC [kPa(g)]", "Brake-cylinder pressure per bogie", t0, target="bc_target_kpa"
    )


def plot_output_chamber(sig: Signals | None, _t: Any = None, t0: float = 0.0) -> Plot:
    return _per_bogie(
        sig, "output_chamber_pressure_kpa", "V1 [kPa(g)]", "Output-chamber (V1, sensor) pressure per bogie", t0
    )


def plot_ebrake(sig: Signals | None, _t: Any = None, t0: float = 0.0) -> Plot:
    s = _need(sig, "time_s")
    ach = _need_indexed(s, "ebrake_force_kn")
    dem = s.indexed("ebrake_demand_kn")
    t = _time(s, t0)
    fig, axes = _fig(1, 3.0)
    ax = axes[0, 0]
    groups = identical_groups(ach, dem, tol=0.05)
    for g in groups:
        k = g[0]
        ax.plot(t, ach[k], color=f"C{k - 1}", label=f"{group_label(g, 'car')} achieved")
        if k in dem:
            ax.plot(t, dem[k], color=f"C{k - 1}", ls="--", lw=0.9, label=f"{group_label(g, 'car')} demand")
    ax.set_ylabel("electric brake force [kN]")
    _mark_t0([ax], t0)
    _axes_legends([ax])
    return _plot(fig, "Electric brake force: demand vs achieved", identical_note(groups, "car"))


def plot_axle_loads(sig: Signals | None, _t: Any = None, t0: float = 0.0) -> Plot:
    s = _need(sig, "time_s")
    cols = _need_indexed(s, "axle_load_kn")
    t = _time(s, t0)
    fig, axes = _fig(1, 3.2)
    ax = axes[0, 0]
    for i, f in cols.items():
        ax.plot(t, f, lw=1, color=f"C{(i - 1) // 2}", ls="-" if i % 2 else ":", label=f"axle {i}")
    ax.set_ylabel("axle load [kN]")
    _mark_t0([ax], t0)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=7, ncols=2)
    return _plot(fig, "Axle loads (rail normal force)")


def plot_valves(sig: Signals | None, _t: Any = None, t0: float = 0.0) -> Plot:
    s = _need(sig, "time_s")
    inlet = _need_indexed(s, "inlet_valve")
    exhaust = s.indexed("exhaust_valve")
    wsp = s.indexed("wsp_active")
    t = _time(s, t0)
    fig, axes = _fig(1, 3.6)
    ax = axes[0, 0]
    ticks, labels = [], []
    for b in inlet:
        y0 = (len(inlet) - b) * 4.0
        ax.step(t, y0 + 2.0 + 0.8 * inlet[b], where="post", color="C2", lw=1, label="inlet open" if b == 1 else "_")
        if b in exhaust:
            ax.step(
                t, y0 + 1.0 + 0.8 * exhaust[b], where="post", color="C3", lw=1, label="exhaust open" if b == 1 else "_"
            )
        if b in wsp:
            ax.step(t, y0 + 0.8 * wsp[b], where="post", color="C4", lw=1, label="WSP active" if b == 1 else "_")
        ticks.append(y0 + 1.4)
        labels.append(f"bogie {b}")
    ax.set_yticks(ticks, labels)
    ax.set_ylabel("valve state per bogie [closed / open]")
    _mark_t0([ax], t0)
    _axes_legends([ax])
    return _plot(fig, "Valve states and WSP per bogie")


def plot_lateness(_sig: Signals | None, timing: dict[str, Any] | None, t0: float = 0.0) -> Plot:
    if timing is None:
        raise PlotUnavailable("no timing.json")
    h = timing_mod.histogram(timing)
    pct = timing_mod.lateness_percentiles(timing)
    if h is None and not pct:
        raise PlotUnavailable("timing.json has neither a lateness histogram nor lateness percentiles")
    fig = Figure(figsize=(11, 2.8), layout="constrained")
    ax = fig.subplots()
    ax.grid(True, alpha=0.3)
    if h is not None:
        edges, counts = h
        ax.bar(edges[:-1] * 1e3, np.maximum(counts, 0.5), width=np.diff(edges) * 1e3, align="edge", color="C0")
        ax.set_yscale("log")
        ax.set_xlabel("loop lateness [ms]")
        ax.set_ylabel("cycles [count]")
        return _plot(fig, "Loop lateness histogram")
    ax.bar([k for k, _ in pct], [v * 1e3 for _, v in pct], color="C0")
    ax.set_xlabel("percentile [%]")
    ax.set_ylabel("loop lateness [ms]")
    return _plot(fig, "Loop lateness percentiles")


PlotFn = Callable[[Signals | None, Any, float], Plot]
PLOTS: tuple[tuple[str, PlotFn], ...] = (
    ("stop", plot_stop),
    ("distance", plot_distance),
    ("bc_pressure", plot_bc),
    ("output_chamber", plot_output_chamber),
    ("ebrake", plot_ebrake),
    ("axle_loads", plot_axle_loads),
    ("valves", plot_valves),
    ("lateness", plot_lateness),
)


def session_plots(
    sig: Signals | None, timing: dict[str, Any] | None, t0_s: float | None = None
) -> tuple[list[Plot], list[tuple[str, str]]]:
    """All report plots that can be drawn (the stop plot first), and (plot name, reason) for
    those that cannot.  ``t0_s``: brake initiation (default: the first sample)."""
    if t0_s is None:
        t = sig.get("time_s") if sig is not None else None
        t0_s = float(t[0]) if t is not None and len(t) else 0.0
    plots: list[Plot] = []
    skipped: list[tuple[str, str]] = []
    for name, fn in PLOTS:
        try:
            plots.append(fn(sig, timing, t0_s))
        except PlotUnavailable as e:
            if name != "lateness" or timing is not None:
                skipped.append((name, str(e)))
    return plots, skipped


def comparison_plots(runs: Sequence[tuple[str, Signals, float]]) -> list[Plot]:
    """Overlay of several sessions ``(label, signals, t0_s)`` on time since brake initiation."""
    rows = [
        ("speed_m_s", 3.6, "speed [km/h]"),
        ("accel_m_s2", -1.0, "deceleration [m/s²]"),
        ("distance_m", 1.0, "distance from brake initiation [m]"),
    ]
    fig, axes = _fig(len(rows))
    ax_list = list(axes[:, 0])
    for label, sig, t0 in runs:
        t = sig.get("time_s") - t0  # type: ignore[operator]
        for i, (ax, (col, k, _)) in enumerate(zip(ax_list, rows)):
            y = sig.get(col)
            if y is None:
                continue
            if col == "distance_m":
                y = y - float(np.interp(t0, sig.get("time_s"), y))  # type: ignore[arg-type]
            ax.plot(t, y * k, lw=1.2, label=label if i == 0 else "_")
    for ax, (_, _, yl) in zip(ax_list, rows):
        ax.set_ylabel(yl)
    _mark_t0(ax_list, None)
    _legend(fig)
    out = [_plot(fig, "Speed, deceleration, distance (overlay; t0 = each session's brake initiation)")]
    fig, axes = _fig(2, 2.6)
    ax_list = list(axes[:, 0])
    for label, sig, t0 in runs:
        t = sig.get("time_s") - t0  # type: ignore[operator]
        bc = sig.indexed("bc_pressure_kpa")
        if bc:
            ax_list[0].plot(t, np.mean(np.vstack(list(bc.values())), axis=0), lw=1.2, label=label)
        eb = sig.indexed("ebrake_force_kn")
        if eb:
            ax_list[1].plot(t, np.sum(np.vstack(list(eb.values())), axis=0), lw=1.2, label=label if not bc else "_")
    ax_list[0].set_ylabel("mean BC pressure [kPa(g)]")
    ax_list[1].set_ylabel("total electric force [kN]")
    _mark_t0(ax_list, None)
    _legend(fig)
    out.append(_plot(fig, "Brake-cylinder pressure (mean of bogies) and electric force (overlay)"))
    return out
