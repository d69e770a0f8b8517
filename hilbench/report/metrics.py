"""Brake test metrics: pure functions over recorded signals, and the METRICS registry.

Definitions (EN 14531-1 / UIC 544-1 / IEEE 1698 conventions, physics.md §5):

* t0 = brake initiation, the first sample with commanded deceleration
  ``brake_demand_m_s2 > 0.01 m/s²``; v0 = speed at t0.
* Stopping distance s = distance travelled from t0 to standstill (speed reaches 0, or
  ≤ 0.01 m/s if the recorded speed never gets to 0).
* Mean deceleration a_m = v0²/(2 s) (distance-based, includes the response time).
* Response times of a signal x (BC pressure; the total brake force ``brake_force_kn``
  when recorded, else the train deceleration, for t_e): x0 = x at
  t0, x_f = level of the first plateau after the application (see
  :func:`~hilbench.report.signal_ops.settled_segment`); t10/t90 are the first times x
  reaches x0 + 10 % / 90 % of (x_f − x0).  Delay t_a = t10 − t0, build-up
  t_b = t90 − t10, equivalent response time t_e = t_a + t_b/2 (on the brake effort).
  Plateaus are searched up to standstill (or the release command / end of record);
  per bogie only up to that bogie's first WSP activation (a WSP hold is no plateau of
  the application: the bogie is reported not computed).
* BC setpoint error and overshoot are judged against the bogie's target
  ``bc_target_kpa_b`` where it is held, and over steps of it, with WSP inactive
  (:mod:`hilbench.report.target_steps`): the target of a blended or WSP-controlled
  bogie changes during the stop, so the first BC plateau is not "the" setpoint.
* Corrected distance (EN 14531 step method in mean-value form): the fully developed
  part s − v0·t_e scales with v², so s_corr = v_nom·t_e + (s − v0·t_e)·(v_nom/v0)².
  This equals s + (v_nom − v0)·t_e + (v_nom² − v0²)/(2 a_e) with the measured
  equivalent deceleration a_e = v0²/[2 (s − v0·t_e)].
* Jerk: slope of the deceleration over a 0.5 s window (= derivative of its 0.5 s
  moving average), from t0 until the speed falls below 0.5 m/s (excludes the
  stopping jolt).

Every registered metric is ``METRICS[name] = Metric(function, unit, doc)``;
``function(recording)`` returns a float or ``{index: float | NA}`` (per bogie/car)
and raises :class:`~hilbench.report.recording.MetricUnavailable` with a reason.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from hilbench.report import target_steps as ts
from hilbench.report import timing
from hilbench.report.recording import NA, Metric, MetricResult, MetricUnavailable, Recording
from hilbench.report.signal_ops import Array, Mask, Settled, crossing_time, settled_segment, true_runs, window_slope

__all__ = [
    "Metric",
    "METRICS",
    "MetricValue",
    "evaluate",
    "ResponseTimes",
    "stopping_distance_m",
    "mean_deceleration_m_s2",
    "response_times",
    "equivalent_response_time_s",
    "corrected_stopping_distance_m",
    "equivalent_deceleration_m_s2",
    "release_time_s",
    "peak_jerk_m_s3",
    "max_shortfall_pct",
    "fade_window_s",
    "electric_step_time_s",
    "substitution_time_s",
]

#: Response-time levels as fractions of the step to the first plateau: t_a ends at 10 %,
#: t_b runs from 10 % to 90 % (EN 14531-1; release time the same levels of the fall) [S].
DELAY_LEVEL = 0.1
BUILD_UP_LEVEL = 0.9
#: Plateau band / minimum application for BC pressures, kPa [G] (≈ hysteresis ε, physics.md §3.7).
BC_BAND_KPA = 10.0
BC_DEPART_KPA = 20.0
#: Plateau band / departure for the total brake force, as fractions of its peak [G].
FORCE_BAND_FRACTION = 0.03
FORCE_DEPART_FRACTION = 0.10
#: Plateau band / minimum application for the train deceleration, m/s² [G].
DECEL_BAND_M_S2 = 0.03
DECEL_DEPART_M_S2 = 0.1
#: Jerk window and the speed below which jerk is no longer evaluated [G].
JERK_WINDOW_S = 0.5
JERK_END_SPEED_M_S = 0.5
#: An electric-force drop of this fraction of its peak within this time is a "step" (loss) [G].
ED_STEP_FRACTION = 0.4
ED_STEP_WINDOW_S = 0.5
#: Substitution is complete when deceleration is back at this fraction of the demand [G].
SUBSTITUTION_LEVEL = 0.9


log = logging.getLogger(__name__)


# --------------------------------------------------------------------------- pure functions
def stopping_distance_m(t_s: Array, distance_m: Array, t0_s: float, t_stop_s: float) -> float:
    """Distance travelled between brake initiation ``t0_s`` and standstill ``t_stop_s``, m."""
    return float(np.interp(t_stop_s, t_s, distance_m) - np.interp(t0_s, t_s, distance_m))


def mean_deceleration_m_s2(v0_m_s: float, s_m: float) -> float:
    """Distance-based mean deceleration v0²/(2 s), m/s²."""
    return v0_m_s * v0_m_s / (2.0 * s_m)


class ResponseTimes(NamedTuple):
    x0: float  # value at t0
    final: float  # first plateau level
    t10_s: float
    t90_s: float
    delay_s: float  # t10 − t0
    build_up_s: float  # t90 − t10
    plateau: Settled


def response_times(
    t_s: Array,
    x: Array,
    t0_s: float,
    *,
    band: float,
    depart: float,
    t_to_s: float = float("inf"),
    smooth_s: float = 0.2,
    window_s: float = 0.5,
) -> ResponseTimes | None:
    """Delay (t0 → 10 %) and build-up (10 → 90 %) of ``x`` towards its first plateau.

    ``None`` if ``x`` never settles at least ``depart`` away from its t0 value.
    """
    seg = settled_segment(t_s, x, t0_s, band=band, depart=depart, t_to_s=t_to_s, smooth_s=smooth_s, window_s=window_s)
    if seg is None:
        return None
    x0 = float(np.interp(t0_s, t_s, x))
    step = seg.level - x0
    rising = step > 0
    t10 = crossing_time(t_s, x, x0 + DELAY_LEVEL * step, t0_s, rising)
    t90 = crossing_time(t_s, x, x0 + BUILD_UP_LEVEL * step, t0_s, rising)
    return ResponseTimes(x0, seg.level, t10, t90, t10 - t0_s, t90 - t10, seg)


def equivalent_response_time_s(delay_s: float, build_up_s: float) -> float:
    """t_e = t_a + t_b/2 (EN 14531-1, UIC 544-1), s."""
    return delay_s + 0.5 * build_up_s


def corrected_stopping_distance_m(s_m: float, v0_m_s: float, v_nom_m_s: float, t_e_s: float) -> float:
    """Stopping distance corrected to the nominal initial speed, m.

    Quadratic correction of the fully developed part plus v_nom·t_e:
    ``v_nom·t_e + (s − v0·t_e)·(v_nom/v0)²``.
    """
    developed = s_m - v0_m_s * t_e_s
    if developed <= 0:
        raise MetricUnavailable("s ≤ v0·t_e: no fully developed braking part to correct")
    return v_nom_m_s * t_e_s + developed * (v_nom_m_s / v0_m_s) ** 2


def equivalent_deceleration_m_s2(s_m: float, v0_m_s: float, t_e_s: float) -> float:
    """a_e = v0²/[2 (s − v0·t_e)], m/s² (physics.md §5)."""
    developed = s_m - v0_m_s * t_e_s
    if developed <= 0:
        raise MetricUnavailable("s ≤ v0·t_e: equivalent deceleration undefined")
    return v0_m_s * v0_m_s / (2.0 * developed)


def release_time_s(t_s: Array, p: Array, t_release_s: float, *, band: float = BC_BAND_KPA) -> float:
    """Release time 90 % → 10 % of the fall from the level at the release command
    to the level the pressure settles at afterwards (or its minimum), s; nan if no fall."""
    p_r = float(np.interp(t_release_s, t_s, p))
    seg = settled_segment(t_s, p, t_release_s, band=band, depart=BC_DEPART_KPA)
    i_r = int(np.searchsorted(t_s, t_release_s))
    p_e = seg.level if seg is not None else float(np.min(p[i_r:]))
    drop = p_r - p_e
    if drop < BC_DEPART_KPA:
        return float("nan")
    t90 = crossing_time(t_s, p, p_e + BUILD_UP_LEVEL * drop, t_release_s, rising=False)
    t10 = crossing_time(t_s, p, p_e + DELAY_LEVEL * drop, t_release_s, rising=False)
    return t10 - t90


def peak_jerk_m_s3(
    t_s: Array, decel_m_s2: Array, t_from_s: float, t_to_s: float, window_s: float = JERK_WINDOW_S
) -> float:
    """max |slope of the deceleration over ``window_s``| within [t_from, t_to], m/s³."""
    j = window_slope(t_s, decel_m_s2, window_s, t_from_s, t_to_s)
    if j.size == 0:
        return float("nan")
    return float(np.max(np.abs(j)))


def max_shortfall_pct(t_s: Array, decel_m_s2: Array, demand_m_s2: Array, t_from_s: float, t_to_s: float) -> float:
    """max over [t_from, t_to] of 100·(demand − achieved)/demand where demand > 0.05 m/s², %.

    Negative when the achieved deceleration exceeds the demand throughout.
    """
    m = (t_s >= t_from_s) & (t_s <= t_to_s) & (demand_m_s2 > 0.05)
    if not np.any(m):
        return float("nan")
    return float(np.max(100.0 * (demand_m_s2[m] - decel_m_s2[m]) / demand_m_s2[m]))


def fade_window_s(t_s: Array, e_total_n: Array, t0_s: float, t_end_s: float) -> tuple[float, float]:
    """Electric fade-out: last time the total electric force is ≥ 90 % of its peak
    before ``t_end_s``, and the first time after that it is ≤ 10 % of the peak."""
    m = (t_s >= t0_s) & (t_s <= t_end_s)
    e_max = float(np.max(e_total_n[m])) if np.any(m) else 0.0
    if e_max <= 0:
        return float("nan"), float("nan")
    hi = np.flatnonzero(m & (e_total_n >= 0.9 * e_max))
    t_start = float(t_s[hi[-1]])
    return t_start, crossing_time(t_s, e_total_n, 0.1 * e_max, t_start, rising=False)


def electric_step_time_s(
    t_s: Array,
    e_total_n: Array,
    t_from_s: float,
    t_to_s: float,
    fraction: float = ED_STEP_FRACTION,
    window_s: float = ED_STEP_WINDOW_S,
) -> float:
    """Time of the first electric-force step (loss): a drop of ≥ ``fraction`` of the
    peak within ``window_s``; the step instant is where the force has fallen by 10 %
    of that drop.  nan if there is none."""
    m = (t_s >= t_from_s) & (t_s <= t_to_s - window_s)
    if not np.any(m):
        return float("nan")
    e_max = float(np.max(e_total_n[(t_s >= t_from_s) & (t_s <= t_to_s)]))
    if e_max <= 0:
        return float("nan")
    ts = t_s[m]
    later = np.interp(ts + window_s, t_s, e_total_n)
    drop = e_total_n[m] - later
    hit = np.flatnonzero(drop >= fraction * e_max)
    if hit.size == 0:
        return float("nan")
    k = int(hit[0])
    e_pre = float(e_total_n[m][k])
    return crossing_time(t_s, e_total_n, e_pre - 0.1 * float(drop[k]), float(ts[k]), rising=False)


def substitution_time_s(
    t_s: Array,
    decel_m_s2: Array,
    demand_m_s2: Array,
    t_step_s: float,
    level: float = SUBSTITUTION_LEVEL,
    horizon_s: float = 5.0,
) -> float:
    """Friction substitution time after an electric-force step at ``t_step_s``, s.

    From the step to the first time after the deepest dip (within ``horizon_s``)
    that the deceleration is back at ``level`` × demand; 0 if it never dips below.
    nan if it does not recover within the horizon.
    """
    gap = decel_m_s2 - level * demand_m_s2
    m = (t_s >= t_step_s) & (t_s <= t_step_s + horizon_s)
    if not np.any(m) or float(np.min(gap[m])) >= 0:
        return 0.0
    i_min = int(np.flatnonzero(m)[0] + np.argmin(gap[m]))
    t_rec = crossing_time(t_s, gap, 0.0, float(t_s[i_min]), rising=True)
    if np.isnan(t_rec) or t_rec > t_step_s + horizon_s:
        return float("nan")
    return t_rec - t_step_s


# --------------------------------------------------------------------------- registry adapters
def _require(value: float | None, reason: str) -> float:
    if value is None or not np.isfinite(value):
        raise MetricUnavailable(reason)
    return float(value)


def _stopping_distance(r: Recording) -> float:
    return stopping_distance_m(r.t, r.col("distance_m"), r.t0_s, r.t_stop_s)


def _mean_decel(r: Recording) -> float:
    s = _stopping_distance(r)
    if s <= 0:
        raise MetricUnavailable("stopping distance ≤ 0")
    return mean_deceleration_m_s2(r.v0_m_s, s)


def _effort_response(r: Recording) -> ResponseTimes:
    """Response of the total brake effort: ``brake_force_kn`` (Σ retarding brake force) when
    recorded (plateau band 3 %, departure 10 % of its peak), else the train deceleration."""

    def f() -> ResponseTimes:
        end = r.t_response_end_s
        if r.has("brake_force_kn"):
            force = r.col("brake_force_kn")
            win = (r.t >= r.t0_s) & (r.t <= end)
            peak = float(np.max(force[win])) if np.any(win) else 0.0
            rt = (
                None
                if peak <= 0
                else response_times(
                    r.t, force, r.t0_s, band=FORCE_BAND_FRACTION * peak, depart=FORCE_DEPART_FRACTION * peak, t_to_s=end
                )
            )
        else:
            rt = response_times(
                r.t,
                r.decel_m_s2,
                r.t0_s,
                band=DECEL_BAND_M_S2,
                depart=DECEL_DEPART_M_S2,
                t_to_s=min(end, _jerk_end(r)),
                smooth_s=0.3,
            )
        if rt is None or not np.isfinite(rt.t90_s):
            raise MetricUnavailable("the brake effort never settles (no fully developed braking)")
        return rt

    return r.cached("effort_rt", f)


def _t_e(r: Recording) -> float:
    rt = _effort_response(r)
    return equivalent_response_time_s(rt.delay_s, rt.build_up_s)


def _corrected(r: Recording) -> float:
    v_nom = r.settings.nominal_initial_speed_m_s or r.summary.get("nominal_initial_speed_m_s")
    if not isinstance(v_nom, (int, float)) or v_nom <= 0:
        raise MetricUnavailable("no nominal initial speed (requirements settings.nominal_initial_speed_m_s)")
    return corrected_stopping_distance_m(_stopping_distance(r), r.v0_m_s, float(v_nom), _t_e(r))


def _jerk_end(r: Recording) -> float:
    t_end = crossing_time(r.t, r.col("speed_m_s"), JERK_END_SPEED_M_S, r.t0_s, rising=False)
    return min(float(r.t[-1]) if np.isnan(t_end) else t_end, r.t_applied_end_s)


def _jerk(r: Recording) -> float:
    raw = -r.col("accel_m_s2") if r.has("accel_m_s2") else -np.gradient(r.col("speed_m_s"), r.t)
    return _require(peak_jerk_m_s3(r.t, raw, r.t0_s, _jerk_end(r)), "braking phase shorter than the jerk window")


def _wsp_free(r: Recording, b: int) -> Mask | None:
    """Samples where bogie ``b``'s WSP is inactive (None: no wsp_active_b column)."""
    if not r.has(f"wsp_active_{b}"):
        return None
    return r.col(f"wsp_active_{b}") <= 0.5


def _wsp_onset_s(r: Recording, b: int) -> float:
    """First time at or after t0 that bogie ``b``'s WSP is active (inf if never)."""
    free = _wsp_free(r, b)
    if free is None:
        return float("inf")
    on = np.flatnonzero(~free & (r.t >= r.t0_s))
    return float(r.t[on[0]]) if on.size else float("inf")


def _bc_response(r: Recording) -> dict[int, ResponseTimes | NA]:
    """Per-bogie BC response towards its first plateau, searched only up to the bogie's
    first WSP activation (a WSP hold is not the application's plateau)."""

    def f() -> dict[int, ResponseTimes | NA]:
        out: dict[int, ResponseTimes | NA] = {}
        end = r.t_response_end_s
        for b, p in r.indexed("bc_pressure_kpa").items():
            t_wsp = _wsp_onset_s(r, b)
            rt = response_times(r.t, p, r.t0_s, band=BC_BAND_KPA, depart=BC_DEPART_KPA, t_to_s=min(end, t_wsp))
            if rt is not None and np.isfinite(rt.t90_s):
                out[b] = rt
            elif t_wsp < end:
                out[b] = NA(f"bogie {b}: WSP active from {t_wsp:.2f} s, before the BC pressure settled")
            else:
                out[b] = NA(f"bogie {b}: BC pressure never settles ≥ {BC_DEPART_KPA:g} kPa above its initial value")
        return out

    return r.cached("bc_rt", f)


def _per_bogie(fn: Callable[[Recording, int, ResponseTimes], float]) -> Callable[[Recording], MetricResult]:
    def wrapped(r: Recording) -> MetricResult:
        res: dict[int, float | NA] = {}
        for b, rt in _bc_response(r).items():
            if isinstance(rt, NA):
                res[b] = rt
                continue
            try:
                res[b] = float(fn(r, b, rt))
            except MetricUnavailable as e:
                res[b] = NA(f"bogie {b}: {e}")
        return res

    return wrapped


def _per_target(
    fn: Callable[[Recording, int, Array, Array, Mask | None], float | NA],
) -> Callable[[Recording], MetricResult]:
    """Per bogie with a BC pressure: ``fn(r, b, bc, target, wsp_free)``; NA without a target column."""

    def wrapped(r: Recording) -> MetricResult:
        targets = r.indexed("bc_target_kpa")
        res: dict[int, float | NA] = {}
        for b, p in r.indexed("bc_pressure_kpa").items():
            if b not in targets:
                res[b] = NA(f"bogie {b}: signals.csv has no column bc_target_kpa_{b}")
            else:
                res[b] = fn(r, b, p, targets[b], _wsp_free(r, b))
        return res

    return wrapped


def _setpoint_error(r: Recording, b: int, p: Array, target: Array, free: Mask | None) -> float | NA:
    sp = ts.setpoint_error(r.t, p, target, valid=free)
    if sp is None:
        wsp = "" if free is None or np.all(free) else ", WSP inactive"
        holds = [
            h for h in ts.held_levels(r.t, target, hold_s=0.0, valid=free) if h.level >= ts.SETPOINT_MIN_TARGET_KPA
        ]
        longest = max(holds, key=lambda h: h.i_end - h.i_start, default=None)
        best = (
            ""
            if longest is None
            else (f"; longest: {(longest.i_end - longest.i_start) * _dt(r):.2f} s at {longest.level:.0f} kPa")
        )
        return NA(
            f"bogie {b}: no window with the target held (spread ≤ {ts.TARGET_BAND_KPA:g} kPa{wsp}) for "
            f"≥ {ts.SETPOINT_SETTLE_S:g} s at ≥ {ts.SETPOINT_MIN_TARGET_KPA:g} kPa{best}"
        )
    return sp.error_kpa


def _overshoot(r: Recording, b: int, p: Array, target: Array, free: Mask | None) -> float | NA:
    steps, rejected = ts.target_steps(r.t, target, valid=free)
    pcts = [v for v in (ts.step_overshoot_pct(p, st) for st in steps) if v is not None]
    if pcts:
        return max(pcts)
    if steps:
        rejected = {
            **rejected,
            f"BC not within {ts.REACH_BAND_KPA:g} kPa of the new target before it changed": len(steps),
        }
    why = "; ".join(f"{n} rejected: {k}" for k, n in sorted(rejected.items()))
    return NA(
        f"bogie {b}: no target step ≥ {ts.STEP_MIN_KPA:g} kPa between levels held ≥ {ts.STEP_HOLD_S:g} s"
        + (f" ({why})" if why else "")
    )


def _ripple(r: Recording, b: int, rt: ResponseTimes) -> float:
    """Peak-to-peak over the plateau after its first settling window (the approach is not ripple)."""
    i0, i1 = rt.plateau.i_start, rt.plateau.i_end
    w = max(1, int(round(0.5 / _dt(r))))
    start = i0 + w if i1 - i0 > 2 * w else (i0 + i1) // 2
    p = r.indexed("bc_pressure_kpa")[b][start:i1]
    return float(np.max(p) - np.min(p))


def _release(r: Recording) -> MetricResult:
    tr = r.t_release_s
    out: dict[int, float | NA] = {}
    for b, p in r.indexed("bc_pressure_kpa").items():
        v = release_time_s(r.t, p, tr)
        out[b] = v if np.isfinite(v) else NA(f"bogie {b}: no BC pressure fall after the release command")
    return out


def _shortfall(r: Recording) -> float:
    t_fs, t_fe = fade_window_s(r.t, r.ebrake_total_n, r.t0_s, r.t_stop_s)
    if np.isnan(t_fs) or np.isnan(t_fe):
        raise MetricUnavailable("no electric brake fade-out in the record")
    end = min(t_fe + 1.0, _jerk_end(r))
    return _require(
        max_shortfall_pct(r.t, r.decel_m_s2, r.col("brake_demand_m_s2"), t_fs - 0.5, end),
        "no commanded deceleration during the fade-out",
    )


def _substitution(r: Recording) -> float:
    end = _jerk_end(r)
    t_step = electric_step_time_s(r.t, r.ebrake_total_n, r.t0_s, end)
    if np.isnan(t_step):
        raise MetricUnavailable("no electric-force step (loss) in the record")
    return _require(
        substitution_time_s(r.t, r.decel_m_s2, r.col("brake_demand_m_s2"), t_step, horizon_s=max(0.1, end - t_step)),
        "deceleration does not recover to 90 % of the demand after the electric-force step",
    )


def _wsp_runs(r: Recording) -> dict[int, list[tuple[int, int]]]:
    return {b: true_runs(f) for b, f in r.indexed("wsp_active").items()}


def _dt(r: Recording) -> float:
    return float(np.median(np.diff(r.t)))


def _wsp_dumps(r: Recording) -> list[float]:
    """Durations of exhaust-valve openings while WSP is active, s."""
    exhaust = r.indexed("exhaust_valve")
    out: list[float] = []
    for b, f in r.indexed("wsp_active").items():
        if b in exhaust:
            out += [(e - s) * _dt(r) for s, e in true_runs((f > 0.5) & (exhaust[b] > 0.5))]
    return out


def _wsp_penalty(r: Recording, pct: bool) -> float:
    ref = r.settings.reference_stopping_distance_m or r.summary.get("reference_stopping_distance_m")
    if not isinstance(ref, (int, float)) or ref <= 0:
        raise MetricUnavailable("no reference stopping distance (settings.reference_stopping_distance_m)")
    d = _stopping_distance(r) - float(ref)
    return 100.0 * d / float(ref) if pct else d


def _max_slip(r: Recording) -> float:
    i0 = int(np.searchsorted(r.t, r.t0_s))
    return float(max(np.max(np.abs(s[i0:])) for s in r.indexed("wheel_slip").values()))


METRICS: dict[str, Metric] = {
    "brake_initiation_time_s": Metric(
        lambda r: r.t0_s, "s", "t0: first sample with commanded deceleration > 0.01 m/s²"
    ),
    "initial_speed_m_s": Metric(lambda r: r.v0_m_s, "m/s", "v0: train speed at brake initiation"),
    "stopping_time_s": Metric(lambda r: r.t_stop_s - r.t0_s, "s", "t0 → standstill (speed reaches 0, or ≤ 0.01 m/s)"),
    "stopping_distance_m": Metric(_stopping_distance, "m", "distance from t0 to standstill"),
    "mean_deceleration_m_s2": Metric(_mean_decel, "m/s²", "v0²/(2 s), distance-based from t0"),
    "peak_deceleration_m_s2": Metric(
        lambda r: float(np.max(r.decel_m_s2[(r.t >= r.t0_s) & (r.t <= _jerk_end(r))])),
        "m/s²",
        "max deceleration (0.2 s moving average) from t0 until speed < 0.5 m/s",
    ),
    "equivalent_response_time_s": Metric(
        _t_e,
        "s",
        "t_e = t_a + t_b/2 on the total brake force (brake_force_kn; else the deceleration), 10/90 % of its first plateau",
    ),
    "equivalent_deceleration_m_s2": Metric(
        lambda r: equivalent_deceleration_m_s2(_stopping_distance(r), r.v0_m_s, _t_e(r)),
        "m/s²",
        "a_e = v0²/[2 (s − v0·t_e)]",
    ),
    "corrected_stopping_distance_m": Metric(
        _corrected, "m", "v_nom·t_e + (s − v0·t_e)·(v_nom/v0)²: distance corrected to the nominal initial speed"
    ),
    "max_jerk_m_s3": Metric(_jerk, "m/s³", "max |Δa/Δt| over a 0.5 s window, t0 until speed < 0.5 m/s"),
    "bc_delay_time_s": Metric(
        _per_bogie(lambda r, b, rt: rt.delay_s), "s", "per bogie: t0 → BC pressure at 10 % of its first plateau"
    ),
    "bc_build_up_time_s": Metric(
        _per_bogie(lambda r, b, rt: rt.build_up_s), "s", "per bogie: BC pressure 10 % → 90 % of its first plateau"
    ),
    "bc_final_pressure_kpa": Metric(
        _per_bogie(lambda r, b, rt: rt.final), "kPa", "per bogie: level of the first BC plateau (median, gauge)"
    ),
    "bc_setpoint_error_kpa": Metric(
        _per_target(_setpoint_error),
        "kPa",
        f"per bogie: mean(BC − bc_target_kpa) over the last {ts.SETPOINT_EVAL_S:g} s of each target level held "
        f"≥ {ts.SETPOINT_SETTLE_S:g} s (spread ≤ {ts.TARGET_BAND_KPA:g} kPa, ≥ {ts.SETPOINT_MIN_TARGET_KPA:g} kPa, "
        "WSP inactive); the worst window",
    ),
    "bc_overshoot_pct": Metric(
        _per_target(_overshoot),
        "%",
        f"per bogie: max excursion of BC beyond the new target / step size, over target steps "
        f"≥ {ts.STEP_MIN_KPA:g} kPa between levels held ≥ {ts.STEP_HOLD_S:g} s (monotone, WSP inactive), "
        f"transient until {ts.SETPOINT_SETTLE_S:g} s after arrival; the worst step",
    ),
    "bc_ripple_kpa": Metric(
        _per_bogie(_ripple),
        "kPa",
        "per bogie: peak-to-peak BC pressure over the plateau after its first 0.5 s (PWM ripple)",
    ),
    "bc_release_time_s": Metric(
        _release, "s", "per bogie: BC pressure 90 % → 10 % of its fall after the release command"
    ),
    "blending_max_shortfall_pct": Metric(
        _shortfall, "%", "max (demand − achieved deceleration)/demand through the electric fade-out"
    ),
    "friction_substitution_time_s": Metric(
        _substitution, "s", "electric-force step → deceleration back at 90 % of the demand"
    ),
    "wsp_event_count": Metric(
        lambda r: float(sum(len(v) for v in _wsp_runs(r).values())),
        "1",
        "number of WSP activations (rising edges of wsp_active, all bogies)",
    ),
    "wsp_active_time_s": Metric(
        lambda r: sum(e - s for v in _wsp_runs(r).values() for s, e in v) * _dt(r),
        "s",
        "total WSP-active time, summed over bogies",
    ),
    "wsp_dump_count": Metric(
        lambda r: float(len(_wsp_dumps(r))), "1", "exhaust-valve openings while WSP is active (dumps), all bogies"
    ),
    "wsp_max_dump_time_s": Metric(
        lambda r: max(_wsp_dumps(r), default=0.0), "s", "longest continuous dump (exhaust open with WSP active)"
    ),
    "max_wheel_slip": Metric(_max_slip, "1", "max |slip ratio| over all axles after t0"),
    "wsp_distance_penalty_m": Metric(
        lambda r: _wsp_penalty(r, False), "m", "stopping distance − reference stopping distance"
    ),
    "wsp_distance_penalty_pct": Metric(lambda r: _wsp_penalty(r, True), "%", "100·(s − s_ref)/s_ref"),
    **timing.TIMING_METRICS,
}


class MetricValue(NamedTuple):
    name: str  # full name, e.g. "bc_delay_time_s_3"
    metric: str  # registry name, e.g. "bc_delay_time_s"
    index: int | None  # type: ignore[assignment]  # NamedTuple field shadows tuple.index (fine at runtime)
    value: float | None  # None when unavailable
    unit: str
    reason: str = ""


def evaluate(rec: Recording, names: list[str] | None = None) -> list[MetricValue]:
    """Evaluate ``names`` (default: all registered metrics); never raises for bad data."""
    out: list[MetricValue] = []
    for name in names or list(METRICS):
        m = METRICS[name]
        try:
            res = m.function(rec)
        except MetricUnavailable as e:
            out.append(MetricValue(name, name, None, None, m.unit, str(e)))
            continue
        except (ValueError, IndexError, ZeroDivisionError, FloatingPointError, TypeError, KeyError) as e:
            log.warning("metric %s failed on this recording", name, exc_info=True)
            out.append(MetricValue(name, name, None, None, m.unit, f"could not compute ({type(e).__name__}: {e})"))
            continue
        if isinstance(res, dict):
            for i, v in res.items():
                if isinstance(v, NA):
                    out.append(MetricValue(f"{name}_{i}", name, i, None, m.unit, v.reason))
                else:
                    out.append(MetricValue(f"{name}_{i}", name, i, float(v), m.unit))
        else:
            out.append(MetricValue(name, name, None, float(res), m.unit))
    return out
