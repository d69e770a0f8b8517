"""Rule-based wheel-slide protection of one bogie (physics.md §3.8).

Detection (``wsp_detect``, run in bcu_demand) per axle j, with the slope-limited
reference speed v_ref = max(train reference, axle speeds):

* Δv criterion: v_ref − v_j > Δv_abs + Δv_rel·v_ref;
* slip criterion: (v_ref − v_j)/v_ref > slip_max;
* wheel-deceleration criterion: −dv_j/dt > decel_max (first-order filtered).

State machine (per bogie; "sliding" = Δv or slip criterion on either axle; the worst
axle is the one with the larger Δv):

====== ================================================== ==========================
state  leaves when                                        to
====== ================================================== ==========================
IDLE   sliding / only the decel criterion                 DUMP / HOLD
HOLD   sliding and the worst axle not re-accelerating     DUMP
       no criterion and every axle within Δv_reapply      REAPPLY
DUMP   worst axle re-accelerates > reaccel, or every      HOLD
       axle within Δv_reapply
REAPPLY sliding / decel criterion                         DUMP / HOLD
       the normal controller has reached its target       IDLE (in bcu_control)
any    HOLD+DUMP continuously longer than the safety      TIMEOUT
       timer (reset on REAPPLY/IDLE)
TIMEOUT no criterion on any axle                          IDLE
====== ================================================== ==========================

TIMEOUT gives authority back: the bogie is braked normally and FAULT_WSP_TIMEOUT is
set.  Below ``min_speed`` or without a brake demand WSP is IDLE.  Actions
(``wsp_valves``, run in bcu_control): HOLD blocks the inlet; DUMP opens the exhaust;
REAPPLY pulses the inlet (``reapply_pulse`` every ``reapply_period``).
"""

from __future__ import annotations

import numpy as np

from hilbench.control.layout import (
    FAULT_SPEED_SIGNAL,
    S_AXLE_PREV0,
    S_DECEL0,
    S_INIT,
    S_VREF,
    S_WSP_CRITERIA,
    S_WSP_PULSE_K,
    S_WSP_STATE,
    S_WSP_T,
    U_AXLE_SPEED0_M_S,
    U_REF_SPEED_M_S,
    WSP_DUMP,
    WSP_HOLD,
    WSP_IDLE,
    WSP_REAPPLY,
    WSP_TIMEOUT,
)
from hilbench.control.pack import (
    P_WSP_DECEL_FILTER_S,
    P_WSP_DECEL_MAX,
    P_WSP_DV_ABS_M_S,
    P_WSP_DV_REL,
    P_WSP_MIN_SPEED_M_S,
    P_WSP_PERIOD_K,
    P_WSP_PULSE_K,
    P_WSP_REACCEL,
    P_WSP_REAPPLY_DV_M_S,
    P_WSP_REF_ACCEL,
    P_WSP_REF_DECEL,
    P_WSP_SLIP_MAX,
    P_WSP_TIMER_S,
)
from hilbench.jit import njit

__all__ = ["wsp_reference", "wsp_detect", "wsp_valves", "CRIT_DV", "CRIT_SLIP", "CRIT_DECEL"]

CRIT_DV = 1
CRIT_SLIP = 2
CRIT_DECEL = 4


@njit(cache=True, inline="always")
def wsp_reference(s: np.ndarray, p: np.ndarray, u: np.ndarray, dt_s: float) -> int:
    """Reference speed and filtered wheel decelerations (call once per cycle, first).

    A non-finite speed input is not used (the reference counts as 0, an axle as the
    reference) and FAULT_SPEED_SIGNAL is returned; the axle speeds used are kept in
    S_AXLE_PREV0/1 for ``wsp_detect``.
    """
    ref = u[U_REF_SPEED_M_S]
    v0, v1 = u[U_AXLE_SPEED0_M_S], u[U_AXLE_SPEED0_M_S + 1]
    faults = 0 if (np.isfinite(ref) and np.isfinite(v0) and np.isfinite(v1)) else FAULT_SPEED_SIGNAL
    ref = ref if np.isfinite(ref) else 0.0
    v0 = v0 if np.isfinite(v0) else ref
    v1 = v1 if np.isfinite(v1) else ref
    cand = max(ref, max(v0, v1))
    if s[S_INIT] == 0.0:
        s[S_VREF] = cand
        s[S_AXLE_PREV0], s[S_AXLE_PREV0 + 1] = v0, v1
        s[S_DECEL0], s[S_DECEL0 + 1] = 0.0, 0.0
        return faults
    lo = s[S_VREF] - p[P_WSP_REF_DECEL] * dt_s
    hi = s[S_VREF] + p[P_WSP_REF_ACCEL] * dt_s
    s[S_VREF] = max(0.0, min(max(cand, lo), hi))
    k = dt_s / (p[P_WSP_DECEL_FILTER_S] + dt_s)
    for j, v in ((0, v0), (1, v1)):
        raw = (s[S_AXLE_PREV0 + j] - v) / dt_s
        s[S_DECEL0 + j] += k * (raw - s[S_DECEL0 + j])
        s[S_AXLE_PREV0 + j] = v
    return faults


@njit(cache=True, inline="always")
def wsp_detect(s: np.ndarray, p: np.ndarray, dt_s: float, braking: bool) -> None:
    """Criteria and state transitions; ``braking`` = a brake demand is being applied."""
    vref = s[S_VREF]
    crit = 0
    worst, worst_dv = 0, -1e300
    all_close = True
    for j in range(2):
        dv = vref - s[S_AXLE_PREV0 + j]  # this cycle's axle speed (set by wsp_reference)
        if dv > p[P_WSP_DV_ABS_M_S] + p[P_WSP_DV_REL] * vref:
            crit |= CRIT_DV
        if vref > 0.0 and dv / vref > p[P_WSP_SLIP_MAX]:
            crit |= CRIT_SLIP
        if s[S_DECEL0 + j] > p[P_WSP_DECEL_MAX]:
            crit |= CRIT_DECEL
        if dv >= p[P_WSP_REAPPLY_DV_M_S]:
            all_close = False
        if dv > worst_dv:
            worst, worst_dv = j, dv
    s[S_WSP_CRITERIA] = crit
    st = int(s[S_WSP_STATE])
    if not braking or vref < p[P_WSP_MIN_SPEED_M_S]:
        s[S_WSP_STATE] = WSP_IDLE
        s[S_WSP_T] = 0.0
        return
    sliding = (crit & (CRIT_DV | CRIT_SLIP)) != 0
    accel_worst = -s[S_DECEL0 + worst]
    if st == WSP_IDLE:
        if sliding:
            st = WSP_DUMP
        elif crit & CRIT_DECEL:
            st = WSP_HOLD
        s[S_WSP_T] = 0.0
    elif st == WSP_HOLD:
        s[S_WSP_T] += dt_s
        if sliding and accel_worst <= 0.0:
            st = WSP_DUMP
        elif crit == 0 and all_close:
            st = WSP_REAPPLY
    elif st == WSP_DUMP:
        s[S_WSP_T] += dt_s
        if accel_worst > p[P_WSP_REACCEL] or all_close:
            st = WSP_HOLD
    elif st == WSP_REAPPLY:
        s[S_WSP_T] = 0.0
        if sliding:
            st = WSP_DUMP
        elif crit & CRIT_DECEL:
            st = WSP_HOLD
    elif st == WSP_TIMEOUT:
        if crit == 0:
            st = WSP_IDLE
            s[S_WSP_T] = 0.0
    if (st == WSP_HOLD or st == WSP_DUMP) and s[S_WSP_T] > p[P_WSP_TIMER_S]:
        st = WSP_TIMEOUT
    if st == WSP_REAPPLY and int(s[S_WSP_STATE]) != WSP_REAPPLY:
        s[S_WSP_PULSE_K] = 0.0
    s[S_WSP_STATE] = st


@njit(cache=True, inline="always")
def wsp_valves(s: np.ndarray, p: np.ndarray, inlet: bool, exhaust: bool, need_more: bool) -> tuple[bool, bool, bool]:
    """Overlay WSP on the normal valve commands → (inlet, exhaust, overriding).

    ``need_more`` = the normal controller is still short of its target by more than ε.
    REAPPLY pulses the inlet at the start of each re-apply period and ends (back to IDLE)
    at a period start where ``need_more`` is false, i.e. on a V1 reading taken after the
    off-part of the period (V1 overshoots the cylinder during a pulse).
    """
    st = int(s[S_WSP_STATE])
    if st == WSP_HOLD:
        return False, exhaust, True
    if st == WSP_DUMP:
        return False, True, True
    if st == WSP_REAPPLY:
        k = int(s[S_WSP_PULSE_K])
        if k == 0 and not need_more:  # judged at a period start: V1 has settled after the last pulse
            s[S_WSP_STATE] = WSP_IDLE
            return inlet, exhaust, False
        s[S_WSP_PULSE_K] = (k + 1) % int(p[P_WSP_PERIOD_K])
        return k < int(p[P_WSP_PULSE_K]), False, True
    return inlet, exhaust, False
