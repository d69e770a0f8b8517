"""summary.json figures of a simulated stop, from a :class:`SimRecording`.

Definitions (physics.md §5; the same pure functions as the brake test report,
:mod:`hilbench.report.metrics`, so a session and its report agree):

* t0 = ``brake_initiation_time_s`` (first step with the brake applied); v0 = lead-car speed then.
* ``stopping_distance_m`` / ``stopping_time_s``: from t0 to standstill (every wheelset at rest),
  taken from the exact state of that step.
* ``mean_deceleration_m_s2`` = v0²/(2 s).
* ``equivalent_response_time_s`` = t_a + t_b/2 (EN 14531-1) on the total retarding brake force
  ``brake_force_kn`` = Σ(T_p + T_e)/Rw: t_a from t0 to 10 %, t_b from 10 % to 90 % of its first
  plateau (plateau band 3 % and departure 10 % of the peak force).
* ``max_jerk_m_s3``: largest |slope| of the lead-car deceleration over a 0.5 s window (= the
  derivative of its 0.5 s centred moving average, the filter), from t0 until the speed falls
  below 0.5 m/s (the stopping jolt is excluded).
* ``bc_delay_time_s_b`` / ``bc_build_up_time_s_b``: t_a, t_b of each bogie's BC pressure.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hilbench.physics.train_layout import N_BOGIES
from hilbench.report.metrics import (
    BC_BAND_KPA,
    BC_DEPART_KPA,
    FORCE_BAND_FRACTION,
    FORCE_DEPART_FRACTION,
    JERK_END_SPEED_M_S,
    equivalent_response_time_s,
    peak_jerk_m_s3,
    response_times,
)
from hilbench.report.signal_ops import crossing_time
from hilbench.sim.recording import SimRecording

__all__ = ["summarize"]


def _num(v: float | None) -> float | None:
    return None if v is None or not math.isfinite(v) else float(v)


def summarize(rec: SimRecording) -> dict[str, Any]:
    """The stop figures (NaN-free: unavailable values are ``None``)."""
    t0, v0, s = rec.t_init_s, rec.v0_m_s, rec.stopping_distance_m
    out: dict[str, Any] = {
        "initial_speed_m_s": _num(v0),
        "stopping_distance_m": _num(s),
        "stopping_time_s": _num(rec.t_stop_s - t0),
        "mean_deceleration_m_s2": _num(v0 * v0 / (2.0 * s)) if s > 0 else None,
        "equivalent_response_time_s": None,
        "max_jerk_m_s3": None,
        "brake_initiation_time_s": _num(t0),
        "stopped": rec.stopped,
    }
    for b in range(1, N_BOGIES + 1):
        out[f"bc_delay_time_s_{b}"] = None
        out[f"bc_build_up_time_s_{b}"] = None
    if rec.n_rows < 3 or not rec.initiated:
        return out
    t = rec.column("time_s")
    t_end = rec.t_stop_s if rec.stopped else float(t[-1])
    force = rec.column("brake_force_kn")
    win = (t >= t0) & (t <= t_end)
    peak = float(np.max(force[win])) if np.any(win) else 0.0
    if peak > 0.0:
        rt = response_times(
            t, force, t0, band=FORCE_BAND_FRACTION * peak, depart=FORCE_DEPART_FRACTION * peak, t_to_s=t_end
        )
        if rt is not None:
            out["equivalent_response_time_s"] = _num(equivalent_response_time_s(rt.delay_s, rt.build_up_s))
    t_jerk = crossing_time(t, rec.column("speed_m_s"), JERK_END_SPEED_M_S, t0, rising=False)
    t_jerk = t_end if math.isnan(t_jerk) else min(t_jerk, t_end)
    out["max_jerk_m_s3"] = _num(peak_jerk_m_s3(t, -rec.column("accel_m_s2"), t0, t_jerk))
    for b in range(1, N_BOGIES + 1):
        name = f"bc_pressure_kpa_{b}"
        if name not in rec.names:
            continue
        rt = response_times(t, rec.column(name), t0, band=BC_BAND_KPA, depart=BC_DEPART_KPA, t_to_s=t_end)
        if rt is not None:
            out[f"bc_delay_time_s_{b}"] = _num(rt.delay_s)
            out[f"bc_build_up_time_s_{b}"] = _num(rt.build_up_s)
    return out
