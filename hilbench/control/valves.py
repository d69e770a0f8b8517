"""Target BC pressure (§3.6) and the three-state inlet/exhaust controller (§3.7).

The controller acts on the V1 sensor pressure.  V1 leads the brake cylinder by
hundreds of kPa while charging (and lags it while venting), so V1 is read only when
the valves have been shut for at least ``settle`` and V1 moves slower than
``settle_rate`` (at most ``settle_max``).  From that settled error e = p* − p_V1 it sizes
one pulse of the right valve, t_on = gain·|e|/rate + lag (rate = estimated BC pressure
rate of that valve, lag = valve opening/closing asymmetry), then laps for the rest of a
period of at least max(pwm_period, t_on + settle) and decides again.  Far from the target the
pulse is ``max_pulse`` long (a continuous fill with a V1 check every max_pulse); near it
this is PWM at ``pwm_period`` with a duty ∝ |e|.  A fill that starts below the zero-force
pressure p_0 + ε also gets ``slack_fill`` for the part of that band still ahead (the
cylinders' slack stroke, where air moves the piston instead of raising the pressure).  After
each period the rate estimate moves towards the measured |Δp|/(t_on − lag) by
``rate_adapt_gain``, except for pulses that touch [.., p_0 + ε] (a stroke makes the cylinder
look slow, and a low estimate over-fills the next ramp).  A target that moves during a pulse
in the pulse's direction lengthens the pulse by gain·Δp*/rate — a feed-forward of the target
rate: on a ramp of ṙ the pulse ends after gain·e/(rate − gain·ṙ), when a cylinder filling at
rate/gain would meet the target; one that moves against it by more than ε ends the pulse.  Hysteresis: a lapped controller acts when |e| > ε; a
controller approaching the target continues until |e| <= ε_h; an overshoot within ε is
accepted.  Full release vents until V1 has read within ``release_band`` of atmosphere for
``release_tail`` (V1 reads low while venting).
"""

from __future__ import annotations

import numpy as np

from hilbench.control.layout import (
    S_BOGIE,
    S_RATE_FILL,
    S_RATE_VENT,
    S_TARGET_REF,
    S_V1_PREV,
    S_VALVE_ADAPT,
    S_VALVE_DIR,
    S_VALVE_K,
    S_VALVE_ON_K,
    S_VALVE_P_START,
    S_VALVE_PERIOD_K,
    S_VALVE_STATE,
    VS_LAP,
    VS_PULSE_FILL,
    VS_PULSE_VENT,
    VS_RELEASE_VENT,
    VS_SETTLE,
)
from hilbench.control.pack import (
    P_CYCLE_S,
    P_ERROR_BAND_PA,
    P_FILL_RATE_PA_S,
    P_LAP_BAND_PA,
    P_MAX_PULSE_K,
    P_MIN_PULSE_K,
    P_P_ATM,
    P_PULSE_GAIN,
    P_PWM_PERIOD_K,
    P_RATE_ADAPT,
    P_RELEASE_BAND_PA,
    P_RELEASE_TAIL_K,
    P_SETTLE_K,
    P_SETTLE_MAX_K,
    P_SETTLE_STEP_PA,
    P_SLACK_FILL_S,
    P_VALVE_LAG_S,
    P_VENT_RATE_PA_S,
    PB_AREA_M2,
    PB_GAIN,
    PB_MU_SLOPE,
    PB_MU_V_NOM,
    PB_SPRING_N,
    bogie_base,
)
from hilbench.jit import njit

__all__ = ["target_pressure_pa", "zero_force_pressure_pa", "valve_step", "valve_reset", "valve_state_report"]


@njit(cache=True)
def target_pressure_pa(p: np.ndarray, bogie: int, force_n: float, speed_m_s: float = -1.0) -> float:
    """Invert §1.6: p* = p_a + [F/(n·μ_s(v)·η_r·i_r·Rbr/Rw) + F_rs]/A_p  [Pa abs] for F > 0.

    μ_s(v) = μ_nom·(1 + slope·(v − v_nom)), clamped to ±30 % of μ_nom; a negative speed
    (unknown) uses μ_nom."""
    b = bogie_base(p, bogie)
    gain = p[b + PB_GAIN]
    if speed_m_s >= 0.0:
        gain *= min(1.3, max(0.7, 1.0 + p[b + PB_MU_SLOPE] * (speed_m_s - p[b + PB_MU_V_NOM])))
    return p[P_P_ATM] + (force_n / gain + p[b + PB_SPRING_N]) / p[b + PB_AREA_M2]


@njit(cache=True, inline="always")
def zero_force_pressure_pa(p: np.ndarray, bogie: int) -> float:
    """Pressure at which the piston just overcomes the return spring [Pa abs]."""
    b = bogie_base(p, bogie)
    return p[P_P_ATM] + p[b + PB_SPRING_N] / p[b + PB_AREA_M2]


@njit(cache=True, inline="always")
def valve_reset(s: np.ndarray, p: np.ndarray) -> None:
    """Forget the controller's phase (after WSP or valve-test authority); keeps the rate estimates."""
    s[S_VALVE_STATE] = VS_LAP
    s[S_VALVE_K] = 0.0
    s[S_VALVE_ON_K] = 0.0
    s[S_VALVE_DIR] = 0.0
    if s[S_RATE_FILL] <= 0.0:
        s[S_RATE_FILL] = p[P_FILL_RATE_PA_S]
        s[S_RATE_VENT] = p[P_VENT_RATE_PA_S]


@njit(cache=True, inline="always")
def _pulse_cycles(s: np.ndarray, p: np.ndarray, error_pa: float, direction: float, meas_pa: float) -> float:
    """Pulse length [cycles, fractional] for |e|: gain·|e|/rate + lag (+ the slack stroke's fill
    time for the part of [p_0 − ε, p_0] still ahead of a fill: p_0 is the zero-force pressure of
    the sheet's return spring at the working stroke, where the slack stroke ends), within
    [min, max]."""
    rate = s[S_RATE_FILL] if direction > 0 else s[S_RATE_VENT]
    on_s = p[P_PULSE_GAIN] * abs(error_pa) / rate + p[P_VALVE_LAG_S]
    if direction > 0:
        band = p[P_ERROR_BAND_PA]
        ahead = (zero_force_pressure_pa(p, int(s[S_BOGIE])) - meas_pa) / band
        on_s += p[P_SLACK_FILL_S] * min(max(ahead, 0.0), 1.0)
    return min(max(on_s / p[P_CYCLE_S], p[P_MIN_PULSE_K]), p[P_MAX_PULSE_K])


@njit(cache=True, inline="always")
def _adapt(s: np.ndarray, p: np.ndarray, meas_pa: float) -> None:
    """Move the rate estimate of the last pulse's valve towards the measured |Δp|/(t_on − lag),
    for pulses of at least half a PWM period, within [1/4, 4]× the configured rate."""
    direction = s[S_VALVE_DIR]
    effective_s = s[S_VALVE_ON_K] * p[P_CYCLE_S] - p[P_VALVE_LAG_S]
    gained = (meas_pa - s[S_VALVE_P_START]) * direction
    # short pulses are skipped: V1's own charge makes them look faster than the cylinder fills;
    # so are pulses that touch the piston stroke (up to the zero-force pressure + ε): the air
    # then moves the piston instead of raising the pressure, which says nothing about the rate
    stroke = zero_force_pressure_pa(p, int(s[S_BOGIE])) + p[P_ERROR_BAND_PA]
    if (
        s[S_VALVE_ADAPT] < 0.5
        or s[S_VALVE_ON_K] < 0.5 * p[P_PWM_PERIOD_K]
        or gained <= 0.0
        or effective_s <= 0.0
        or min(meas_pa, s[S_VALVE_P_START]) < stroke
    ):
        return
    i, nominal = (S_RATE_FILL, p[P_FILL_RATE_PA_S]) if direction > 0 else (S_RATE_VENT, p[P_VENT_RATE_PA_S])
    rate = s[i] + p[P_RATE_ADAPT] * (gained / effective_s - s[i])
    s[i] = min(max(rate, 0.25 * nominal), 4.0 * nominal)


@njit(cache=True, inline="always")
def _decide(s: np.ndarray, p: np.ndarray, target_pa: float, meas_pa: float) -> None:
    """Start a pulse or lap, from the settled error (hysteresis via S_VALVE_DIR)."""
    e = target_pa - meas_pa
    ae = abs(e)
    direction = 1.0 if e > 0 else -1.0
    approaching = direction == s[S_VALVE_DIR]
    s[S_VALVE_K] = 0.0
    if ae > p[P_ERROR_BAND_PA] or (approaching and ae > p[P_LAP_BAND_PA]):
        on_k = _pulse_cycles(s, p, e, direction, meas_pa)
        s[S_VALVE_ON_K] = on_k
        s[S_VALVE_PERIOD_K] = max(p[P_PWM_PERIOD_K], np.ceil(on_k) + p[P_SETTLE_K])
        s[S_VALVE_STATE] = VS_PULSE_FILL if direction > 0 else VS_PULSE_VENT
        s[S_VALVE_DIR] = direction
        s[S_VALVE_P_START] = meas_pa
        s[S_TARGET_REF] = target_pa
        s[S_VALVE_ADAPT] = 1.0
        return
    s[S_VALVE_STATE] = VS_LAP
    s[S_VALVE_DIR] = 0.0


@njit(cache=True, inline="always")
def _follow_target(s: np.ndarray, p: np.ndarray, target_pa: float) -> None:
    """During a pulse: a target moving the pulse's way lengthens it; moving against it by > ε ends it."""
    k = s[S_VALVE_K]
    moved = (target_pa - s[S_TARGET_REF]) * s[S_VALVE_DIR]
    if k < s[S_VALVE_ON_K] and moved > 0.0:
        rate = s[S_RATE_FILL] if s[S_VALVE_DIR] > 0 else s[S_RATE_VENT]
        extra = p[P_PULSE_GAIN] * moved / rate / p[P_CYCLE_S]
        s[S_VALVE_ON_K] = min(s[S_VALVE_ON_K] + extra, p[P_MAX_PULSE_K])
        s[S_VALVE_PERIOD_K] = max(s[S_VALVE_PERIOD_K], np.ceil(s[S_VALVE_ON_K]) + p[P_SETTLE_K])
        s[S_TARGET_REF] = target_pa
    elif moved < -p[P_ERROR_BAND_PA]:
        if k < s[S_VALVE_ON_K]:
            s[S_VALVE_ON_K] = k
            s[S_VALVE_PERIOD_K] = k + p[P_SETTLE_K]
        s[S_VALVE_ADAPT] = 0.0
        s[S_TARGET_REF] = target_pa


@njit(cache=True, inline="always")
def _release_step(s: np.ndarray, p: np.ndarray, meas_pa: float) -> tuple[bool, bool]:
    """Full release: vent until V1 has been within release_band of atmosphere for
    ``release_tail`` cycles (V1 reads low while venting); a released unit re-vents above ε."""
    over = meas_pa - p[P_P_ATM]
    st = int(s[S_VALVE_STATE])
    s[S_VALVE_DIR] = 0.0
    if st != VS_RELEASE_VENT:
        s[S_VALVE_K] = 0.0
        st = VS_RELEASE_VENT if over > p[P_ERROR_BAND_PA] else VS_LAP
    elif over > p[P_RELEASE_BAND_PA]:
        s[S_VALVE_K] = 0.0
    else:
        s[S_VALVE_K] += 1.0
        if s[S_VALVE_K] > p[P_RELEASE_TAIL_K]:
            st = VS_LAP
    s[S_VALVE_STATE] = st
    return False, st == VS_RELEASE_VENT


@njit(cache=True, inline="always")
def valve_step(s: np.ndarray, p: np.ndarray, target_pa: float, meas_pa: float, release: bool) -> tuple[bool, bool]:
    """One controller cycle of the three-state valve logic → (inlet, exhaust); never both."""
    if release:
        return _release_step(s, p, meas_pa)
    st = int(s[S_VALVE_STATE])
    if st == VS_PULSE_FILL or st == VS_PULSE_VENT:
        s[S_VALVE_K] += 1.0
        k = s[S_VALVE_K]
        settled = abs(meas_pa - s[S_V1_PREV]) <= p[P_SETTLE_STEP_PA]
        waited_out = k >= np.ceil(s[S_VALVE_ON_K]) + p[P_SETTLE_MAX_K]
        if k >= s[S_VALVE_PERIOD_K] and (settled or waited_out):
            _adapt(s, p, meas_pa)
            _decide(s, p, target_pa, meas_pa)
        else:
            _follow_target(s, p, target_pa)
    else:
        _decide(s, p, target_pa, meas_pa)
    s[S_V1_PREV] = meas_pa
    st = int(s[S_VALVE_STATE])
    on = s[S_VALVE_K] < s[S_VALVE_ON_K]
    return on and st == VS_PULSE_FILL, on and st == VS_PULSE_VENT


@njit(cache=True, inline="always")
def valve_state_report(s: np.ndarray) -> int:
    """VS_* for the outputs: a pulse period in its lap part reports VS_SETTLE."""
    st = int(s[S_VALVE_STATE])
    if (st == VS_PULSE_FILL or st == VS_PULSE_VENT) and s[S_VALVE_K] >= s[S_VALVE_ON_K]:
        return VS_SETTLE
    return st
