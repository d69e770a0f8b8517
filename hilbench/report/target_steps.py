"""Brake-cylinder pressure against its target: setpoint accuracy and step overshoot.

The BC target ``bc_target_kpa_b`` of a bogie is not one step per stop: in a blended
stop a motor bogie goes release → pre-fill → full air as the electric brake fades, a
trailer first carries the whole demand and then hands part of it to the electric
brake, and WSP dumps and re-applies whatever the target says.  The BC can only be
compared with the target where the target has been held long enough for the
pressure to follow, and overshoot is only defined for a step of the target.

Definitions (all on the target and BC of one bogie, gauge kPa):

* **Held level**: a steady run of the target (:func:`~hilbench.report.signal_ops.steady_runs`,
  spread ≤ ``TARGET_BAND_KPA``) over samples where the bogie's WSP is inactive, lasting at
  least a hold time.  Its level is the median target over the run.
* **Setpoint error**: for every held level ≥ ``SETPOINT_MIN_TARGET_KPA`` held for
  ≥ ``SETPOINT_SETTLE_S``, mean(BC − target) over its last ``SETPOINT_EVAL_S`` (the BC has
  had at least settle − eval seconds to follow).  The bogie's value is the window with the
  largest magnitude (sign kept).
* **Target step** L0 → L1: two consecutive held levels (each held ≥ ``STEP_HOLD_S``) with
  |L1 − L0| ≥ ``STEP_MIN_KPA``, WSP inactive between them, and the target in between
  inside [min(L0, L1) − band, max(L0, L1) + band].  A transition in which the target itself
  goes past L1 (the blending hand-over: trailer to full air, then back as the electric
  brake builds up) is not a step.
* **Overshoot** of a step: 100 · max(0, max s·(BC − L1)) / |L1 − L0| over the transient,
  s = sign(L1 − L0): the excursion beyond the new target as a percentage of the step.  The
  transient runs from the end of the L0 hold to ``SETPOINT_SETTLE_S`` after the L1 hold
  began (or the end of that hold if sooner); later excursions are holding-band ripple,
  judged by the setpoint and ripple metrics.  A BC leading a ramp while still short of L1
  is not overshoot.  A step whose BC never comes within ``REACH_BAND_KPA`` of L1 in the
  transient (WSP took over, or the record ends first) is not judged.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hilbench.report.signal_ops import Array, Mask, steady_runs

__all__ = [
    "TARGET_BAND_KPA",
    "SETPOINT_SETTLE_S",
    "SETPOINT_EVAL_S",
    "SETPOINT_MIN_TARGET_KPA",
    "STEP_HOLD_S",
    "STEP_MIN_KPA",
    "REACH_BAND_KPA",
    "HeldLevel",
    "Setpoint",
    "Step",
    "held_levels",
    "setpoint_error",
    "target_steps",
    "step_overshoot_pct",
]

#: A target change within this band is no new setpoint: the lower end of the valve
#: controller's hysteresis ε = 5–10 kPa [G] (physics.md §3.7).
TARGET_BAND_KPA = 5.0
#: Setpoint windows: target held ≥ 2 s, error averaged over its last 1 s [G].
SETPOINT_SETTLE_S = 2.0
SETPOINT_EVAL_S = 1.0
#: Below this target the brake is released (BC at the exhaust); not a setpoint [G]
#: (the 20 kPa application threshold of the response times).
SETPOINT_MIN_TARGET_KPA = 20.0
#: Both levels of a step must be held ≥ 0.5 s (the plateau window of the response times) [G].
STEP_HOLD_S = 0.5
#: Smallest step judged for overshoot [G]: the controller may hold anywhere within ±ε ≤ 10 kPa
#: of the target, so a 10 % overshoot limit is distinguishable from the holding band only
#: for steps ≥ 10 kPa / 10 % = 100 kPa.
STEP_MIN_KPA = 100.0
#: The BC has reached a new target when within the hysteresis ε ≤ 10 kPa of it [G].
REACH_BAND_KPA = 10.0


class HeldLevel(NamedTuple):
    """A held target level: samples [i_start, i_end) and the median target over them."""

    i_start: int
    i_end: int
    level: float


class Setpoint(NamedTuple):
    """The worst setpoint window of a bogie."""

    error_kpa: float  # mean(BC − target) over the window
    t_from_s: float
    t_to_s: float
    level_kpa: float  # the held target level


class Step(NamedTuple):
    """A target step: L0 held until sample ``i_from``, L1 held from ``i_to``; the transient
    (overshoot search) is [i_from, i_end)."""

    i_from: int
    i_to: int
    i_end: int
    l0: float
    l1: float


def _n_samples(t_s: Array, duration_s: float) -> int:
    dt = float(np.median(np.diff(t_s)))
    return max(1, int(round(duration_s / dt)))


def held_levels(
    t_s: Array, target: Array, *, hold_s: float, band: float = TARGET_BAND_KPA, valid: Array | Mask | None = None
) -> list[HeldLevel]:
    """Steady runs of ``target`` (within ``band``, ``valid`` samples only) lasting ≥ ``hold_s``."""
    if len(t_s) < 2:
        return []
    n_hold = _n_samples(t_s, hold_s)
    return [
        HeldLevel(i, j, float(np.median(target[i:j]))) for i, j in steady_runs(target, band, valid) if j - i >= n_hold
    ]


def setpoint_error(
    t_s: Array,
    bc: Array,
    target: Array,
    *,
    valid: Array | Mask | None = None,
    settle_s: float = SETPOINT_SETTLE_S,
    eval_s: float = SETPOINT_EVAL_S,
    min_target_kpa: float = SETPOINT_MIN_TARGET_KPA,
) -> Setpoint | None:
    """Worst mean(BC − target) over the last ``eval_s`` of each target level held ≥ ``settle_s``.

    ``None`` when no level ≥ ``min_target_kpa`` is held that long (with ``valid`` true).
    """
    if len(t_s) < 2:
        return None
    n_eval = _n_samples(t_s, eval_s)
    worst: Setpoint | None = None
    for h in held_levels(t_s, target, hold_s=settle_s, valid=valid):
        if h.level < min_target_kpa:
            continue
        i = max(h.i_start, h.i_end - n_eval)
        err = float(np.mean(bc[i : h.i_end] - target[i : h.i_end]))
        if worst is None or abs(err) > abs(worst.error_kpa):
            worst = Setpoint(err, float(t_s[i]), float(t_s[h.i_end - 1]), h.level)
    return worst


def target_steps(
    t_s: Array,
    target: Array,
    *,
    valid: Array | Mask | None = None,
    hold_s: float = STEP_HOLD_S,
    min_step_kpa: float = STEP_MIN_KPA,
    band: float = TARGET_BAND_KPA,
    settle_s: float = SETPOINT_SETTLE_S,
) -> tuple[list[Step], dict[str, int]]:
    """Qualifying target steps, and the count of rejected candidate steps by reason.

    Candidates are consecutive held levels at least ``min_step_kpa`` apart; a candidate is
    rejected when WSP is active between them ("WSP active") or the target leaves the band
    spanned by the two levels ("target not monotone").
    """
    ok = np.ones(len(target), dtype=bool) if valid is None else np.asarray(valid, dtype=bool)
    levels = held_levels(t_s, target, hold_s=hold_s, band=band, valid=ok)
    n_settle = _n_samples(t_s, settle_s) if len(t_s) >= 2 else 1
    steps: list[Step] = []
    rejected: dict[str, int] = {}
    for p, r in zip(levels, levels[1:]):
        if abs(r.level - p.level) < min_step_kpa:
            continue
        gap = slice(p.i_end, r.i_start)
        lo, hi = min(p.level, r.level) - band, max(p.level, r.level) + band
        if not np.all(ok[gap]):
            why = "WSP active"
        elif r.i_start > p.i_end and (float(np.min(target[gap])) < lo or float(np.max(target[gap])) > hi):
            why = "target not monotone"
        else:
            steps.append(Step(p.i_end, r.i_start, min(r.i_end, r.i_start + n_settle), p.level, r.level))
            continue
        rejected[why] = rejected.get(why, 0) + 1
    return steps, rejected


def step_overshoot_pct(bc: Array, step: Step, reach_band_kpa: float = REACH_BAND_KPA) -> float | None:
    """100 · max(0, max s·(BC − L1)) / |L1 − L0| over the step's transient, %.

    None if the BC does not come within ``reach_band_kpa`` of L1 in the transient.
    """
    d = step.l1 - step.l0
    s = 1.0 if d > 0 else -1.0
    seg = bc[step.i_from : step.i_end]
    if seg.size == 0:
        return None
    peak = float(np.max(s * (seg - step.l1)))
    if peak < -reach_band_kpa:
        return None
    return 100.0 * max(0.0, peak) / abs(d)
