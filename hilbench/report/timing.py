"""Timing evidence from ``timing.json`` (real-time and lock-step sessions).

Schema read (written by the real-time session; all keys optional)::

    {"period_s": 0.001, "cycles": 60000, "overruns": 0,
     "lateness_s": {"p50": 2e-5, "p90": ..., "p99": ..., "p99_9": ..., "max": ...},
     "lateness_histogram": {"edges_s": [e0, ..., en], "counts": [c1, ..., cn]},
     "messages": {"NAME": {"id": 256, "dbc_cycle_s": 0.01, "count": 6000,
                           "mean_s": 0.01, "min_s": ..., "max_s": ..., "std_s": ...}}}

``messages`` may also be a list of such objects with a ``"name"`` key.  A message
without ``dbc_cycle_s`` takes the cycle time from the DBC
(:func:`dbc_cycle_times`, ``GenMsgCycleTime``) when one is known.

The form ``hilbench run`` writes (hilbench/runtime/session.py) is read as well:
``"lateness_us": {"p50", "p90", "p99", "p99.9", "max", "mean"}`` in µs and
``"message_cycle_times": {NAME: {"frames", "dbc_cycle_ms", "mean_ms", "min_ms", "max_ms",
"violations"}}`` in ms.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from hilbench.report.recording import Metric, MetricUnavailable, Recording

__all__ = [
    "MessageTiming",
    "message_table",
    "lateness",
    "lateness_percentiles",
    "histogram",
    "dbc_cycle_times",
    "TIMING_METRICS",
]


class MessageTiming(NamedTuple):
    name: str
    count: int | None  # type: ignore[assignment]  # NamedTuple field shadows tuple.count (fine at runtime)
    mean_s: float | None
    min_s: float | None
    max_s: float | None
    dbc_cycle_s: float | None
    violations: int | None = None

    @property
    def deviation_pct(self) -> float | None:
        """100·|mean − DBC cycle|/DBC cycle, or None if either is unknown."""
        if self.mean_s is None or not self.dbc_cycle_s:
            return None
        return 100.0 * abs(self.mean_s - self.dbc_cycle_s) / self.dbc_cycle_s


def _num(v: Any) -> float | None:
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v) else None


def message_table(timing: dict[str, Any], dbc_cycle_s: dict[str, float] | None = None) -> list[MessageTiming]:
    """Per-message cycle-time statistics, with the DBC cycle time filled in."""
    raw = timing.get("messages") or timing.get("message_cycle_times") or {}
    items = raw.items() if isinstance(raw, dict) else ((m.get("name", "?"), m) for m in raw if isinstance(m, dict))
    out: list[MessageTiming] = []
    for name, m in items:
        if not isinstance(m, dict):
            continue
        cyc = _sec(m, "dbc_cycle")
        if cyc is None and dbc_cycle_s:
            cyc = dbc_cycle_s.get(str(name))
        cnt = _num(m.get("count", m.get("frames")))
        viol = _num(m.get("violations"))
        out.append(
            MessageTiming(
                str(name),
                None if cnt is None else int(cnt),
                _sec(m, "mean"),
                _sec(m, "min"),
                _sec(m, "max"),
                cyc,
                None if viol is None else int(viol),
            )
        )
    return out


def _sec(m: dict[str, Any], key: str) -> float | None:
    """``key_s`` in seconds, else ``key_ms`` converted."""
    v = _num(m.get(f"{key}_s"))
    if v is None and (ms := _num(m.get(f"{key}_ms"))) is not None:
        v = ms / 1e3
    return v


def lateness(timing: dict[str, Any], key: str) -> float | None:
    """A loop lateness percentile (``p50``, ``p99``, ``p99.9``, ``max``, ...) in seconds."""
    lat = timing.get("lateness_s")
    if isinstance(lat, dict):
        return _num(lat.get(key, lat.get(key.replace(".", "_"))))
    lat = timing.get("lateness_us")
    if isinstance(lat, dict) and (us := _num(lat.get(key))) is not None:
        return us * 1e-6
    return None


def lateness_percentiles(timing: dict[str, Any]) -> list[tuple[str, float]]:
    """(label, seconds) for the percentiles present, in order."""
    keys = ("p50", "p90", "p99", "p99.9", "max")
    return [(k, v) for k in keys if (v := lateness(timing, k)) is not None]


def histogram(timing: dict[str, Any]) -> tuple[np.ndarray, np.ndarray] | None:
    """(edges_s, counts) of the lateness histogram, or None if absent/inconsistent."""
    h = timing.get("lateness_histogram")
    if not isinstance(h, dict):
        return None
    try:
        edges = np.asarray(h["edges_s"], dtype=np.float64)
        counts = np.asarray(h["counts"], dtype=np.float64)
    except (KeyError, TypeError, ValueError):
        return None
    if edges.ndim != 1 or counts.ndim != 1 or len(edges) != len(counts) + 1:
        return None
    return edges, counts


def dbc_cycle_times(path: str | Path) -> dict[str, float]:
    """Message name → cycle time (s) from a DBC's ``GenMsgCycleTime`` (messages without one omitted)."""
    from hilbench.protocol.dbc import load_trace_dbc  # local: only needed when timing.json lacks the DBC figure

    db = load_trace_dbc(path)
    return {m.name: m.cycle_time / 1000.0 for m in db.messages if m.cycle_time}


def _timing(r: Recording) -> dict[str, Any]:
    if r.timing is None:
        raise MetricUnavailable("no timing.json (not a real-time session)")
    return r.timing


def _overruns(r: Recording) -> float:
    v = _num(_timing(r).get("overruns"))
    if v is None:
        raise MetricUnavailable("timing.json has no overruns count")
    return v


def _lat(key: str) -> Callable[[Recording], float]:
    def f(r: Recording) -> float:
        v = lateness(_timing(r), key)
        if v is None:
            raise MetricUnavailable(f"timing.json has no lateness_s.{key}")
        return v

    return f


def _cycle_dev(r: Recording) -> float:
    devs = [m.deviation_pct for m in message_table(_timing(r), r.settings.dbc_cycle_s)]
    known = [d for d in devs if d is not None]
    if not known:
        raise MetricUnavailable("timing.json has no message with both a mean cycle time and a DBC cycle time")
    return max(known)


TIMING_METRICS: dict[str, Metric] = {
    "loop_overruns": Metric(_overruns, "1", "real-time loop cycles that missed their deadline (timing.json)"),
    "loop_lateness_p99_s": Metric(_lat("p99"), "s", "99th percentile of loop wake-up lateness"),
    "loop_lateness_max_s": Metric(_lat("max"), "s", "maximum loop wake-up lateness"),
    "cycle_time_max_deviation_pct": Metric(
        _cycle_dev, "%", "max over messages of |mean cycle time − DBC cycle time|/DBC cycle time"
    ),
}
