"""Compiled passes of the report's stop metrics over a closed-loop run's record.

The numpy definitions live in :mod:`hilbench.report.metrics`, :mod:`hilbench.report.recording`
and :mod:`hilbench.report.signal_ops`; each function here names the one it follows and keeps
its semantics (same comparisons, same interpolation and rounding), so the two agree to
rounding (tests/study/test_fast_metrics.py).  The levels, bands and windows come in as the
vector ``k`` (``K_*`` indices), filled from the report's constants by
:mod:`hilbench.study.metrics`: this module imports nothing of the report (a kernel module's
imports are part of the JIT cache key, :mod:`hilbench.jit`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from hilbench.jit import njit

__all__ = [
    "K_BC_BAND",
    "K_BC_DEPART",
    "K_BUILD",
    "K_DELAY",
    "K_DEMAND_ON",
    "K_FORCE_BAND",
    "K_FORCE_DEPART",
    "K_P_ATM",
    "K_SMOOTH",
    "K_STANDSTILL",
    "K_WINDOW",
    "N_K",
    "N_O",
    "O_BUILD",
    "O_DELAY",
    "O_FINAL",
    "O_S",
    "O_TE",
    "O_T_STOP",
    "O_V0",
    "figures_into",
]

Arr = npt.NDArray[np.float64]
NB = 6  # bogies (hilbench.physics.train_layout.N_BOGIES; checked by hilbench.study.metrics)

# k vector: the definitions' constants
K_DELAY = 0  # DELAY_LEVEL (fraction of the step: t10)
K_BUILD = 1  # BUILD_UP_LEVEL (t90)
K_FORCE_BAND = 2  # FORCE_BAND_FRACTION (of the peak force)
K_FORCE_DEPART = 3  # FORCE_DEPART_FRACTION
K_BC_BAND = 4  # BC_BAND_KPA
K_BC_DEPART = 5  # BC_DEPART_KPA
K_DEMAND_ON = 6  # recording.DEMAND_ON_M_S2
K_STANDSTILL = 7  # recording.STANDSTILL_M_S
K_SMOOTH = 8  # response_times(smooth_s=)
K_WINDOW = 9  # response_times(window_s=)
K_P_ATM = 10  # Pa (gauge kPa columns)
N_K = 11

# out vector of figures_into
O_T_STOP, O_S, O_V0, O_TE = 0, 1, 2, 3
O_DELAY = 4
O_BUILD = O_DELAY + NB
O_FINAL = O_BUILD + NB
N_O = O_FINAL + NB


# --------------------------------------------------------------------------- numpy semantics
@njit(cache=True)
def _searchsorted(a: Arr, v: float, right: bool) -> Any:
    """np.searchsorted(a, v, side='right' if right else 'left') on a sorted array (nan: len(a))."""
    if v != v:
        return a.shape[0]
    lo, hi = 0, a.shape[0]
    while lo < hi:
        mid = (lo + hi) >> 1
        if (a[mid] <= v) if right else (a[mid] < v):
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True)
def _interp(x: float, xp: Arr, fp: Arr) -> Any:
    """np.interp for a scalar x (numpy's formula, ends clamped)."""
    n = xp.shape[0]
    if x != x:
        return np.nan
    if x <= xp[0]:
        return fp[0]
    if x >= xp[n - 1]:
        return fp[n - 1]
    j = _searchsorted(xp, x, True) - 1
    if xp[j] == x:
        return fp[j]
    slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])
    r = slope * (x - xp[j]) + fp[j]
    if r != r:
        r = slope * (x - xp[j + 1]) + fp[j + 1]
        if r != r and fp[j] == fp[j + 1]:
            r = fp[j]
    return r


@njit(cache=True)
def _median(a: Arr) -> Any:
    s = np.sort(a)
    n = s.shape[0]
    if n % 2 == 1:
        return s[n // 2]
    return (s[n // 2 - 1] + s[n // 2]) / 2.0


@njit(cache=True)
def _median_dt(t: Arr) -> Any:
    return _median(t[1:] - t[:-1])


@njit(cache=True)
def _moving_average(t: Arr, x: Arr, window_s: float) -> Arr:
    """signal_ops.moving_average: centred, shrinking symmetrically-in-count at the ends."""
    n = x.shape[0]
    if n < 2 or window_s <= 0:
        return x.copy()
    half = max(0, int(np.rint(window_s / _median_dt(t) / 2.0)))
    if half == 0:
        return x.copy()
    c = np.zeros(n + 1)
    acc = 0.0
    for i in range(n):
        acc += x[i]
        c[i + 1] = acc
    out = np.empty(n)
    for i in range(n):
        lo = max(i - half, 0)
        hi = min(i + half + 1, n)
        out[i] = (c[hi] - c[lo]) / (hi - lo)
    return out


@njit(cache=True)
def _crossing_time(t: Arr, x: Arr, level: float, t_from: float, rising: bool) -> Any:
    """signal_ops.crossing_time."""
    n = t.shape[0]
    i0 = _searchsorted(t, t_from, False)
    if i0 >= n:
        return np.nan
    x0 = _interp(t_from, t, x)
    if (x0 >= level) if rising else (x0 <= level):
        return t_from
    j = -1
    for i in range(i0, n):
        if (x[i] >= level) if rising else (x[i] <= level):
            j = i
            break
    if j < 0:
        return np.nan
    if j == i0:
        ta, xa = t_from, x0
    else:
        ta, xa = t[j - 1], x[j - 1]
    tb, xb = t[j], x[j]
    if xb == xa:
        return tb
    return ta + (level - xa) * (tb - ta) / (xb - xa)


@njit(cache=True)
def _settled_level(t: Arr, x: Arr, t_from: float, band: float, depart: float, t_to: float, k: Arr) -> Any:
    """signal_ops.settled_segment(window_s=k[K_WINDOW], smooth_s=k[K_SMOOTH]): the level of the
    first plateau (nan: none)."""
    n = x.shape[0]
    i0 = _searchsorted(t, t_from, False)
    i_last = min(_searchsorted(t, t_to, True), n)
    if n < 2 or i0 >= i_last:
        return np.nan
    w = max(1, int(np.rint(k[K_WINDOW] / _median_dt(t))))
    if i_last - i0 < w:
        return np.nan
    sm = _moving_average(t, x, k[K_SMOOTH])
    base = _interp(t_from, t, x)
    for j in range(i0, i_last - w + 1):
        hi = sm[j]
        lo = sm[j]
        for m in range(j + 1, j + w):
            v = sm[m]
            hi = max(hi, v)
            lo = min(lo, v)
        if not hi - lo <= band:
            continue
        if depart > 0 and not (min(abs(hi - base), abs(lo - base)) >= depart and (hi - base) * (lo - base) > 0):
            continue
        return _median(x[j : j + w])
    return np.nan


@njit(cache=True)
def _response(
    t: Arr,
    x: Arr,
    t0: float,
    band: float,
    depart: float,
    t_to: float,
    k: Arr,
    out: Arr,
    o_delay: int,
    o_build: int,
    o_final: int,
) -> None:
    """metrics.response_times: delay, build-up and plateau level into ``out`` (when t90 is finite)."""
    level = _settled_level(t, x, t0, band, depart, t_to, k)
    if level != level:
        return
    x0 = _interp(t0, t, x)
    step = level - x0
    rising = step > 0
    t10 = _crossing_time(t, x, x0 + k[K_DELAY] * step, t0, rising)
    t90 = _crossing_time(t, x, x0 + k[K_BUILD] * step, t0, rising)
    if not np.isfinite(t90):
        return
    out[o_delay] = t10 - t0
    out[o_build] = t90 - t10
    if o_final >= 0:
        out[o_final] = level


@njit(cache=True)
def figures_into(
    y: Arr,
    r: Arr,
    rows: int,
    t0: float,
    cols: npt.NDArray[np.int64],
    bogies: npt.NDArray[np.bool_],
    effort: bool,
    k: Arr,
    out: Arr,
) -> None:
    """Every figure of one run into ``out`` (``O_*``; nan where not computable).

    ``y``/``r``: the record (rows × columns), ``cols`` = column indices (time, speed, distance,
    brake force N in ``y``; driver demand, first BC pressure (Pa abs), first WSP flag in ``r``),
    ``bogies``: bool per bogie whose BC response to compute, ``effort``: compute t_e."""
    out[:] = np.nan
    iy_t, iy_v, iy_d, iy_f, ir_dem, ir_bc, ir_wsp = cols[0], cols[1], cols[2], cols[3], cols[4], cols[5], cols[6]
    t = y[:rows, iy_t].copy()
    v = y[:rows, iy_v].copy()
    n = rows
    # standstill: Recording.t_stop_s
    i0 = _searchsorted(t, t0, False)
    level = k[K_STANDSTILL]
    if i0 < n and np.min(v[i0:]) <= 0.0:
        level = 0.0
    ts = _crossing_time(t, v, level, t0, False)
    j = _searchsorted(t, ts, False)
    if level == 0.0 and i0 + 2 <= j < n and v[j - 2] > v[j - 1] > 0.0:
        ts = min(t[j], t[j - 1] + v[j - 1] * (t[j - 1] - t[j - 2]) / (v[j - 2] - v[j - 1]))
    out[O_T_STOP] = ts
    out[O_V0] = _interp(t0, t, v)
    if ts == ts:
        d = y[:rows, iy_d].copy()
        out[O_S] = _interp(ts, t, d) - _interp(t0, t, d)
    # Recording.t_release_s / t_applied_end_s / t_response_end_s
    dem = r[:rows, ir_dem].copy()
    t_rel = _crossing_time(t, dem, k[K_DEMAND_ON], t0, False)
    applied_end = t[n - 1] if (t_rel != t_rel or t_rel <= t0) else t_rel
    end = min(ts, applied_end) if ts == ts else applied_end
    if effort:  # metrics._effort_response on brake_force_kn
        f = y[:rows, iy_f] * 1e-3
        peak = -np.inf
        for i in range(n):
            if t[i] >= t0 and t[i] <= end:
                peak = max(peak, f[i])
        if peak > 0.0:
            tmp = np.full(2, np.nan)
            _response(t, f, t0, k[K_FORCE_BAND] * peak, k[K_FORCE_DEPART] * peak, end, k, tmp, 0, 1, -1)
            if np.isfinite(tmp[1]):
                out[O_TE] = tmp[0] + 0.5 * tmp[1]
    for b in range(bogies.shape[0]):  # metrics._bc_response
        if not bogies[b]:
            continue
        p = (r[:rows, ir_bc + b] - k[K_P_ATM]) * 1e-3
        t_wsp = np.inf
        for i in range(n):
            if t[i] >= t0 and not r[i, ir_wsp + b] <= 0.5:
                t_wsp = t[i]
                break
        _response(
            t, p, t0, k[K_BC_BAND], k[K_BC_DEPART], min(end, t_wsp), k, out, O_DELAY + b, O_BUILD + b, O_FINAL + b
        )
