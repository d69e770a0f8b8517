"""The evaluation context a registered metric reads: signals + session facts.

:class:`Recording` hands out columns (raising :class:`MetricUnavailable` with the
missing column's name) and caches the derived events every metric shares (brake
initiation, standstill, release, filtered deceleration).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, NamedTuple, TypeVar, cast

import numpy as np

from hilbench.report.session import SessionFolder, Signals
from hilbench.report.signal_ops import Array, crossing_time, moving_average

__all__ = ["MetricUnavailable", "NA", "Recording", "EvalSettings", "Metric", "MetricResult"]

#: Brake command threshold on ``brake_demand_m_s2`` that marks brake initiation [G].
DEMAND_ON_M_S2 = 0.01
#: Speed at or below which the train counts as stopped [G].
STANDSTILL_M_S = 0.01
#: Centred moving-average width applied to the deceleration for event metrics [G].
DECEL_SMOOTH_S = 0.2

_T = TypeVar("_T")


class MetricUnavailable(Exception):
    """The metric cannot be computed from this recording (reason in the message)."""


@dataclass(frozen=True, slots=True)
class NA:
    """A per-index entry that could not be computed, with the reason."""

    reason: str


MetricResult = float | dict[int, float | NA]


class Metric(NamedTuple):
    """A registry entry: ``function(recording)`` → value, its unit and its definition."""

    function: Callable[[Recording], MetricResult]
    unit: str
    doc: str


@dataclass(frozen=True, slots=True)
class EvalSettings:
    """Inputs that are not in the recording itself."""

    nominal_initial_speed_m_s: float | None = None
    reference_stopping_distance_m: float | None = None
    #: message name → DBC cycle time (s), for timing.json entries without ``dbc_cycle_s``.
    dbc_cycle_s: dict[str, float] | None = None


class Recording:
    """One session's signals and facts, with cached shared events."""

    def __init__(
        self,
        signals: Signals | None,
        summary: dict[str, Any] | None = None,
        timing: dict[str, Any] | None = None,
        settings: EvalSettings | None = None,
    ) -> None:
        self.signals = signals
        self.summary = summary or {}
        self.timing = timing
        self.settings = settings or EvalSettings()
        self._cache: dict[str, Any] = {}

    @classmethod
    def from_session(cls, session: SessionFolder, settings: EvalSettings | None = None) -> Recording:
        return cls(session.signals, session.summary, session.timing, settings)

    # --- facts -----------------------------------------------------------------
    @property
    def mode(self) -> str:
        return str(self.summary.get("mode", ""))

    @property
    def load_case(self) -> str:
        return str(self.summary.get("load_case", ""))

    @property
    def scenario(self) -> str:
        return str(self.summary.get("scenario", ""))

    # --- columns ---------------------------------------------------------------
    def col(self, name: str) -> Array:
        if self.signals is None:
            raise MetricUnavailable("no usable signals.csv")
        c = self.signals.get(name)
        if c is None:
            raise MetricUnavailable(f"signals.csv has no column {name}")
        return c

    @property
    def t(self) -> Array:
        return self.col("time_s")

    def indexed(self, base: str) -> dict[int, Array]:
        if self.signals is None:
            raise MetricUnavailable("no usable signals.csv")
        cols = self.signals.indexed(base)
        if not cols:
            raise MetricUnavailable(f"signals.csv has no column {base}_<n>")
        return cols

    def has(self, name: str) -> bool:
        return self.signals is not None and name in self.signals

    def cached(self, key: str, fn: Callable[[], _T]) -> _T:
        """``fn()`` once per recording (a MetricUnavailable is cached and re-raised)."""
        if key not in self._cache:
            try:
                self._cache[key] = fn()
            except MetricUnavailable as e:
                self._cache[key] = e
        v = self._cache[key]
        if isinstance(v, MetricUnavailable):
            raise v
        return cast(_T, v)  # the cache holds what fn returned for this key

    # --- shared events -----------------------------------------------------------
    @property
    def t0_s(self) -> float:
        """Brake initiation: summary.json ``brake_initiation_time_s`` when the session wrote it
        (it knows the command instant; the record only brackets it within one output
        period), else the first sample with ``brake_demand_m_s2 > DEMAND_ON_M_S2``."""

        def f() -> float:
            v = self.summary.get("brake_initiation_time_s")
            if isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v):
                return float(v)
            if self.has("brake_demand_m_s2"):
                on = np.flatnonzero(self.col("brake_demand_m_s2") > DEMAND_ON_M_S2)
                if on.size == 0:
                    raise MetricUnavailable("brake_demand_m_s2 never rises above 0.01 m/s² (no brake applied)")
                return float(self.t[on[0]])  # a command is a discrete event: first sample, no interpolation
            raise MetricUnavailable("no brake_demand_m_s2 column and no brake_initiation_time_s in summary.json")

        return float(self.cached("t0", f))

    @property
    def v0_m_s(self) -> float:
        return float(self.cached("v0", lambda: float(np.interp(self.t0_s, self.t, self.col("speed_m_s")))))

    @property
    def t_stop_s(self) -> float:
        """Standstill: where the speed reaches 0 after initiation (the last two moving samples
        extrapolated to 0, not later than the first stopped sample); if the recorded speed
        never gets to 0 (sensor noise), the first time it is ≤ ``STANDSTILL_M_S``."""

        def f() -> float:
            v = self.col("speed_m_s")
            i0 = int(np.searchsorted(self.t, self.t0_s))
            level = 0.0 if i0 < len(v) and float(np.min(v[i0:])) <= 0.0 else STANDSTILL_M_S
            ts = crossing_time(self.t, v, level, self.t0_s, rising=False)
            j = int(np.searchsorted(self.t, ts))
            if level == 0.0 and i0 + 2 <= j < len(v) and v[j - 2] > v[j - 1] > 0.0:
                # the speed has a kink at the stop: extrapolate the last two moving samples to 0
                t = self.t
                ts = min(float(t[j]), float(t[j - 1] + v[j - 1] * (t[j - 1] - t[j - 2]) / (v[j - 2] - v[j - 1])))
            if np.isnan(ts):
                raise MetricUnavailable("the train does not reach standstill before the end of the record")
            return ts

        return float(self.cached("t_stop", f))

    @property
    def t_release_s(self) -> float:
        """First time after initiation that ``brake_demand_m_s2`` returns to ≤ threshold."""

        def f() -> float:
            tr = crossing_time(self.t, self.col("brake_demand_m_s2"), DEMAND_ON_M_S2, self.t0_s, rising=False)
            if np.isnan(tr) or tr <= self.t0_s:
                raise MetricUnavailable("the brake is not released within the record")
            return tr

        return float(self.cached("t_release", f))

    @property
    def t_applied_end_s(self) -> float:
        """End of the applied phase: release command if any, else end of record."""
        try:
            return self.t_release_s
        except MetricUnavailable:
            return float(self.t[-1])

    @property
    def t_response_end_s(self) -> float:
        """Where response-time plateaus are searched up to: standstill, else end of the applied phase."""
        try:
            return min(self.t_stop_s, self.t_applied_end_s)
        except MetricUnavailable:
            return self.t_applied_end_s

    @property
    def decel_m_s2(self) -> Array:
        """Train deceleration (> 0 braking), smoothed over ``DECEL_SMOOTH_S``.

        From ``accel_m_s2`` (negated) if recorded, else from the speed gradient.
        """

        def f() -> Array:
            if self.has("accel_m_s2"):
                raw = -self.col("accel_m_s2")
            else:
                raw = -np.gradient(self.col("speed_m_s"), self.t)
            return moving_average(self.t, raw, DECEL_SMOOTH_S)

        return self.cached("decel", f)

    @property
    def ebrake_total_n(self) -> Array:
        """Sum of achieved electric brake force over cars, N."""

        def f() -> Array:
            cols = self.indexed("ebrake_force_kn")
            return np.asarray(np.sum(np.vstack(list(cols.values())), axis=0) * 1e3, dtype=np.float64)

        return self.cached("etot", f)
