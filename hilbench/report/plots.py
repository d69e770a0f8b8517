"""Report figures as PNG bytes (matplotlib Agg canvas; no pyplot, no global backend state).

Each plot function takes the session's :class:`~hilbench.report.session.Signals`
(and timing) and returns a :class:`Plot`, or raises :class:`PlotUnavailable` with
the missing inputs.  Comparison plots overlay several sessions on time since brake
initiation.
"""

from __future__ import annotations

import io
from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from hilbench.report import timing as timing_mod
from hilbench.report.session import Signals

__all__ = ["Plot", "PlotUnavailable", "session_plots", "comparison_plots", "png_bytes"]

DPI = 90
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


class Plot(NamedTuple):
    title: str
    png: bytes


class PlotUnavailable(Exception):
    """The plot's inputs are missing (reason in the message)."""


def png_bytes(fig: Figure) -> bytes:
    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI)
    return buf.getvalue()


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


def _fig(rows: int, height: float = 2.6) -> tuple[Figure, list[Any]]:
    fig = Figure(figsize=(11, height * rows), layout="constrained")
    axes = fig.subplots(rows, 1, sharex=True, squeeze=False)[:, 0]
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    return fig, list(axes)


def plot_motion(sig: Signals | None, _t: Any = None) -> Plot:
    s = _need(sig, "time_s", "speed_m_s", "distance_m")
    t = s.get("time_s")
    fig, (a1, a2, a3) = _fig(3)
    a1.plot(t, s.col("speed_m_s") * 3.6, color="C0")
    a1.set_ylabel("speed [km/h]")
    a2.plot(t, s.get("distance_m"), color="C1")
    a2.set_ylabel("distance [m]")
    if "accel_m_s2" in s:
        a3.plot(t, -s.col("accel_m_s2"), color="C2", label="deceleration")
    if "brake_demand_m_s2" in s:
        a3.plot(t, s.get("brake_demand_m_s2"), color="k", ls="--", lw=1, label="commanded")
    a3.set_ylabel("deceleration [m/s²]")
    a3.legend(loc="upper right", fontsize=8)
    return Plot("Speed, distance and deceleration", png_bytes(fig))


def _per_bogie(sig: Signals | None, base: str, ylabel: str, title: str, target: str | None = None) -> Plot:
    s = _need(sig, "time_s")
    cols = _need_indexed(s, base)
    t = s.get("time_s")
    fig, (ax,) = _fig(1, 4.0)
    tg = s.indexed(target) if target else {}
    for b, p in cols.items():
        ax.plot(t, p, color=f"C{b - 1}", lw=1.2, label=f"bogie {b}")
        if b in tg:
            ax.plot(t, tg[b], color=f"C{b - 1}", lw=0.8, ls="--")
    ax.set_ylabel(ylabel)
    ax.legend(loc="upper right", fontsize=8, ncol=3, title="dashed: load-weighed setpoint" if tg else None,
              title_fontsize=8)
    return Plot(title, png_bytes(fig))


def plot_bc(sig: Signals | None, _t: Any = None) -> Plot:
    return _per_bogie(sig, "bc_pressure_kpa", "BC pressure [kPa(g)]", "Brake-cylinder pressure per bogie",
                      target="bc_target_kpa")


def plot_output_chamber(sig: Signals | None, _t: Any = None) -> Plot:
    return _per_bogie(sig, "output_chamber_pressure_kpa", "V1 pressure [kPa(g)]",
                      "Output-chamber (V1, sensor) pressure per bogie")


def plot_ebrake(sig: Signals | None, _t: Any = None) -> Plot:
    s = _need(sig, "time_s")
    ach = _need_indexed(s, "ebrake_force_kn")
    dem = s.indexed("ebrake_demand_kn")
    t = s.get("time_s")
    fig, (ax,) = _fig(1, 3.6)
    for k, f in ach.items():
        ax.plot(t, f, color=f"C{k - 1}", label=f"car {k} achieved")
        if k in dem:
            ax.plot(t, dem[k], color=f"C{k - 1}", ls="--", lw=0.9, label=f"car {k} demand")
    ax.set_ylabel("electric brake force [kN]")
    ax.legend(loc="upper right", fontsize=8, ncol=3)
    return Plot("Electric brake force: demand vs achieved", png_bytes(fig))


def plot_axle_loads(sig: Signals | None, _t: Any = None) -> Plot:
    s = _need(sig, "time_s")
    cols = _need_indexed(s, "axle_load_kn")
    t = s.get("time_s")
    fig, (ax,) = _fig(1, 3.6)
    for i, f in cols.items():
        ax.plot(t, f, lw=1, color=f"C{(i - 1) // 2}", ls="-" if i % 2 else ":", label=f"axle {i}")
    ax.set_ylabel("axle load [kN]")
    ax.legend(loc="upper right", fontsize=7, ncol=6)
    return Plot("Axle loads (rail normal force)", png_bytes(fig))


def plot_valves(sig: Signals | None, _t: Any = None) -> Plot:
    s = _need(sig, "time_s")
    inlet = _need_indexed(s, "inlet_valve")
    exhaust = s.indexed("exhaust_valve")
    wsp = s.indexed("wsp_active")
    t = s.get("time_s")
    fig, (ax,) = _fig(1, 4.0)
    ticks, labels = [], []
    for b in inlet:
        y0 = (len(inlet) - b) * 4.0
        ax.step(t, y0 + 2.0 + 0.8 * inlet[b], where="post", color="C2", lw=1)
        if b in exhaust:
            ax.step(t, y0 + 1.0 + 0.8 * exhaust[b], where="post", color="C3", lw=1)
        if b in wsp:
            ax.step(t, y0 + 0.8 * wsp[b], where="post", color="C4", lw=1)
        ticks.append(y0 + 1.4)
        labels.append(f"bogie {b}")
    ax.set_yticks(ticks, labels)
    ax.set_title("green: inlet, red: exhaust, purple: WSP active", fontsize=9)
    return Plot("Valve states and WSP per bogie", png_bytes(fig))


def plot_lateness(_sig: Signals | None, timing: dict[str, Any] | None) -> Plot:
    if timing is None:
        raise PlotUnavailable("no timing.json")
    h = timing_mod.histogram(timing)
    pct = timing_mod.lateness_percentiles(timing)
    if h is None and not pct:
        raise PlotUnavailable("timing.json has neither a lateness histogram nor lateness percentiles")
    fig = Figure(figsize=(11, 3.2), layout="constrained")
    ax = fig.subplots()
    ax.grid(True, alpha=0.3)
    if h is not None:
        edges, counts = h
        ax.bar(edges[:-1] * 1e3, np.maximum(counts, 0.5), width=np.diff(edges) * 1e3, align="edge", color="C0")
        ax.set_yscale("log")
        ax.set_xlabel("loop lateness [ms]")
        ax.set_ylabel("cycles")
        return Plot("Loop lateness histogram", png_bytes(fig))
    ax.bar([k for k, _ in pct], [v * 1e3 for _, v in pct], color="C0")
    ax.set_ylabel("loop lateness [ms]")
    return Plot("Loop lateness percentiles", png_bytes(fig))


PLOTS: tuple[tuple[str, Callable[[Signals | None, Any], Plot]], ...] = (
    ("motion", plot_motion),
    ("bc_pressure", plot_bc),
    ("output_chamber", plot_output_chamber),
    ("ebrake", plot_ebrake),
    ("axle_loads", plot_axle_loads),
    ("valves", plot_valves),
    ("lateness", plot_lateness),
)


def session_plots(sig: Signals | None, timing: dict[str, Any] | None) -> tuple[list[Plot], list[tuple[str, str]]]:
    """All report plots that can be drawn, and (plot name, reason) for those that cannot."""
    plots: list[Plot] = []
    skipped: list[tuple[str, str]] = []
    for name, fn in PLOTS:
        try:
            plots.append(fn(sig, timing))
        except PlotUnavailable as e:
            if name != "lateness" or timing is not None:
                skipped.append((name, str(e)))
    return plots, skipped


def comparison_plots(runs: Sequence[tuple[str, Signals, float]]) -> list[Plot]:
    """Overlay of several sessions ``(label, signals, t0_s)`` on time since brake initiation."""
    rows = [("speed_m_s", 3.6, "speed [km/h]"), ("accel_m_s2", -1.0, "deceleration [m/s²]"),
            ("distance_m", 1.0, "distance since t0 [m]")]
    fig, axes = _fig(len(rows))
    for label, sig, t0 in runs:
        t = sig.col("time_s") - t0
        for ax, (col, k, _) in zip(axes, rows):
            y = sig.get(col)
            if y is None:
                continue
            if col == "distance_m":
                y = y - float(np.interp(t0, sig.col("time_s"), y))
            ax.plot(t, y * k, lw=1.2, label=label)
    for ax, (_, _, yl) in zip(axes, rows):
        ax.set_ylabel(yl)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time since brake initiation [s]")
    out = [Plot("Speed, deceleration, distance (overlay)", png_bytes(fig))]
    fig, axes = _fig(2, 3.2)
    for label, sig, t0 in runs:
        t = sig.col("time_s") - t0
        bc = sig.indexed("bc_pressure_kpa")
        if bc:
            axes[0].plot(t, np.mean(np.vstack(list(bc.values())), axis=0), lw=1.2, label=label)
        eb = sig.indexed("ebrake_force_kn")
        if eb:
            axes[1].plot(t, np.sum(np.vstack(list(eb.values())), axis=0), lw=1.2, label=label)
    axes[0].set_ylabel("mean BC pressure [kPa(g)]")
    axes[1].set_ylabel("total electric force [kN]")
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time since brake initiation [s]")
    out.append(Plot("Brake-cylinder pressure (mean of bogies) and electric force (overlay)", png_bytes(fig)))
    return out
