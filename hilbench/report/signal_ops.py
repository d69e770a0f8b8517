"""Primitive operations on sampled signals (time base ``t_s`` + value array).

Pure numpy functions used by :mod:`hilbench.report.metrics`.  Times are seconds,
arrays are 1-D float64 of equal length, ``t_s`` strictly increasing.  Functions
return ``nan`` (never raise) when the asked-for event does not occur; the metric
layer turns that into a reason.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
Mask = NDArray[np.bool_]

__all__ = [
    "crossing_time",
    "moving_average",
    "Settled",
    "settled_segment",
    "steady_runs",
    "true_runs",
    "window_slope",
]


def crossing_time(t_s: Array, x: Array, level: float, t_from_s: float, rising: bool = True) -> float:
    """First time at or after ``t_from_s`` where ``x`` reaches ``level``.

    ``rising``: first ``x >= level``; otherwise first ``x <= level``.  The crossing
    is linearly interpolated between the two samples that bracket it; if the
    signal is already past ``level`` at ``t_from_s`` that time is returned.
    ``nan`` if it never happens.
    """
    i0 = int(np.searchsorted(t_s, t_from_s, side="left"))
    if i0 >= len(t_s):
        return float("nan")
    x0 = float(np.interp(t_from_s, t_s, x))
    if (x0 >= level) if rising else (x0 <= level):
        return float(t_from_s)
    seg = x[i0:]
    hit = np.flatnonzero(seg >= level if rising else seg <= level)
    if hit.size == 0:
        return float("nan")
    j = i0 + int(hit[0])
    if j == i0:
        ta, xa = float(t_from_s), x0
    else:
        ta, xa = float(t_s[j - 1]), float(x[j - 1])
    tb, xb = float(t_s[j]), float(x[j])
    if xb == xa:
        return tb
    return ta + (level - xa) * (tb - ta) / (xb - xa)


def moving_average(t_s: Array, x: Array, window_s: float) -> Array:
    """Centred moving average over ``window_s`` (odd number of samples).

    The window shrinks symmetrically-in-count at the ends (mean of the samples
    that exist), so a constant stays constant and a straight line stays straight
    away from the ends.  The sample period is the median spacing of ``t_s``.
    """
    n = len(x)
    if n < 2 or window_s <= 0:
        return x.astype(np.float64, copy=True)
    dt = float(np.median(np.diff(t_s)))
    half = max(0, int(round(window_s / dt / 2.0)))
    if half == 0:
        return x.astype(np.float64, copy=True)
    c = np.concatenate(([0.0], np.cumsum(x, dtype=np.float64)))
    idx = np.arange(n)
    lo = np.maximum(idx - half, 0)
    hi = np.minimum(idx + half + 1, n)
    return np.asarray((c[hi] - c[lo]) / (hi - lo), dtype=np.float64)


def window_slope(t_s: Array, x: Array, window_s: float, t_from_s: float, t_to_s: float) -> Array:
    """Slope ``(x(t+T/2) − x(t−T/2))/T`` for sample times with the whole window in range.

    This equals the derivative of a width-``T`` moving average of ``x``; values
    between samples are linearly interpolated.  Empty if no window fits.
    """
    half = window_s / 2.0
    centres = t_s[(t_s >= t_from_s + half) & (t_s <= t_to_s - half)]
    if centres.size == 0:
        return np.empty(0)
    hi = np.interp(centres + half, t_s, x)
    lo = np.interp(centres - half, t_s, x)
    return (hi - lo) / window_s


class Settled(NamedTuple):
    """A settled (plateau) segment: sample indices [i_start, i_end) and its level."""

    i_start: int
    i_end: int
    level: float


def settled_segment(
    t_s: Array,
    x: Array,
    t_from_s: float,
    *,
    band: float,
    window_s: float = 0.5,
    smooth_s: float = 0.2,
    depart: float = 0.0,
    t_to_s: float = float("inf"),
) -> Settled | None:
    """First plateau of ``x`` after ``t_from_s`` (and before ``t_to_s``).

    Definition: ``x`` is smoothed with a ``smooth_s`` centred moving average
    (removes PWM ripple of shorter period).  The plateau starts at the first
    sample ``i`` after ``t_from_s`` where the smoothed signal's spread
    (max − min) over ``[t_i, t_i + window_s]`` is at most ``band``.  With
    ``depart > 0`` the smoothed window must also lie at least ``depart`` away
    from the value at ``t_from_s`` (skips the resting level before an
    application).  The level is the median of the *raw* signal over that first
    window; the segment extends while the smoothed signal stays within
    ``±band`` of the level.  ``None`` if there is no plateau.
    """
    n = len(x)
    i0 = int(np.searchsorted(t_s, t_from_s, side="left"))
    i_last = min(int(np.searchsorted(t_s, t_to_s, side="right")), n)
    if n < 2 or i0 >= i_last:
        return None
    dt = float(np.median(np.diff(t_s)))
    w = max(1, int(round(window_s / dt)))
    if i_last - i0 < w:
        return None
    sm = moving_average(t_s, x, smooth_s)
    view = np.lib.stride_tricks.sliding_window_view(sm[i0:i_last], w)
    hi, lo = view.max(axis=1), view.min(axis=1)
    ok = (hi - lo) <= band
    if depart > 0:
        base = float(np.interp(t_from_s, t_s, x))
        ok &= np.minimum(np.abs(hi - base), np.abs(lo - base)) >= depart
        ok &= ((hi - base) * (lo - base)) > 0  # whole window on one side of base
    cand = np.flatnonzero(ok)
    if cand.size == 0:
        return None
    i = i0 + int(cand[0])
    level = float(np.median(x[i : i + w]))
    outside = np.flatnonzero(np.abs(sm[i + w : i_last] - level) > band)
    i_end = i + w + int(outside[0]) if outside.size else i_last
    return Settled(i, i_end, level)


def true_runs(flag: Array | Mask) -> list[tuple[int, int]]:
    """Index ranges [start, end) where ``flag > 0.5``."""
    on = np.asarray(flag, dtype=np.float64) > 0.5
    if on.size == 0:
        return []
    d = np.diff(np.concatenate(([0], on.astype(np.int8), [0])))
    starts = np.flatnonzero(d == 1)
    ends = np.flatnonzero(d == -1)
    return list(zip(starts.tolist(), ends.tolist()))


def steady_runs(x: Array, band: float, valid: Array | Mask | None = None) -> list[tuple[int, int]]:
    """Greedy left-to-right partition of the valid samples into steady runs, [start, end).

    A run starts at the first valid sample not yet covered and extends while the next
    sample is valid and the run's spread (max − min) stays ≤ ``band``.  Invalid samples
    (``valid`` false) belong to no run and split runs.  A constant stretch is one run; a
    ramp of slope k is chopped into runs spanning ``band``/k each.
    """
    n = len(x)
    ok = np.ones(n, dtype=bool) if valid is None else np.asarray(valid, dtype=bool)
    runs: list[tuple[int, int]] = []
    i = 0
    while i < n:
        if not ok[i]:
            i += 1
            continue
        lo = hi = float(x[i])
        j = i + 1
        while j < n and ok[j]:
            v = float(x[j])
            lo, hi = min(lo, v), max(hi, v)
            if hi - lo > band:
                break
            j += 1
        runs.append((i, j))
        i = j
    return runs
