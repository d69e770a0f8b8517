"""Train-level electric-priority blending, trailer first, with fade-out (physics.md §3.3–3.4).

Only cars whose two bogies both have their ``electric_ok`` flag set (service, blended,
valid command) take part; every other bogie (pure air, emergency, fallback, and the partner
of such a bogie: its car brakes no electric force, so it has nothing to blend with) gets its
own demand as air at once, so pure-air and emergency braking never request electric force and
never wait for the blending's shaped build-up.  For the blended set:

* capacity of motor car k (both bogies blended): cap_k = min(F_avail,k, adhesion_k),
  adhesion_k = Σ bogie adhesion caps (μ_design·m·g);
* electric wanted W = Σ_motor F_dem + cover·Σ_trailer F_dem, times the BCU fade ramp
  φ(v) (1 above v_f1, linear to 0 at v_f0), within Σ cap_k;
* the blending knows the TCU's response (dead time τ_d, lag T_e:
  :mod:`~hilbench.control.response_model`) and shapes what it asks for.  W is *shaped*:
  a rise passes a first-order lag T_b (``build_up_lag``), a fall passes at once.  The
  request leads the shaped W_s so that the achieved force follows it: F_e,req = W_s +
  T_e·dW_s/dt on a rise (achieved ≈ W_s(t − τ_d)), W + (τ_d + T_e)·dW/dt on a fall
  (achieved ≈ W(t): the electric force fades along φ(v) instead of lagging it by
  τ_d + T_e); within [0, Σ cap_k], shared in proportion to cap_k;
* the total the train should brake with is a reference R: the blended demand, shaped
  like W, after τ_d (so a build-up rises smoothly, air and electric together, and never
  faster than the jerk-limited demand); a falling demand is followed at once;
* shortfall ΔF = R − Ê, both ``air_response_time`` ahead, where Ê is the TCU model's
  prediction corrected by the measured model error (achieved − model, a Smith
  predictor).  The air covers only the predicted shortfall: it is not filled for a
  lagging electric brake that is about to arrive (and would then vent slowly), it is
  filled a response time before the electric force fades, and a TCU that delivers less
  than modelled is covered;
* ΔF to the trailer bogies first, each up to min(own demand, own adhesion cap), in
  proportion to that limit, but rising no faster than its cylinder fills (nominal fill
  rate × A_p × gain); the rest to the motor bogies in proportion to their demand (if
  there is no motor demand, to every blended bogie by demand).

In every steady state Σ air + Σ electric = Σ F_dem (the achieved electric force is
credited); in between, the total follows R within the actuators' model errors.  ``bs``
(``blend_init``) is the blending master's state: one per train, advanced by exactly one
``blend`` call per controller cycle.
"""

from __future__ import annotations

import numpy as np

from hilbench.control.layout import (
    BS_CH0,
    BS_D_F,
    BS_POS,
    BS_W_F,
    BSC_PRED,
    EB_RING_CAP,
    NBSC,
)
from hilbench.control.pack import (
    P_AIR_HORIZON_K,
    P_BUILD_UP_LAG_S,
    P_COVER_TRAILER,
    P_CYCLE_S,
    P_EB_DEAD_K,
    P_EB_LAG_S,
    P_EB_RAIL_PER_REPORTED,
    P_FADE_END_M_S,
    P_FADE_START_M_S,
    P_FILL_RATE_PA_S,
    P_N_CARS,
    PB_AREA_M2,
    PB_GAIN,
    bogie_base,
)
from hilbench.control.response_model import (
    channel_input,
    channel_predict,
    channel_record,
    channel_step,
    filtered_rate,
    lag_factor,
)
from hilbench.jit import njit

__all__ = ["blend", "blend_init", "fade_factor"]


@njit(cache=True, inline="always")
def fade_factor(p: np.ndarray, speed_m_s: float) -> float:
    """BCU-side electric ramp φ(v): 1 at v ≥ v_f1, linear to 0 at v_f0, 0 below."""
    v1, v0 = p[P_FADE_START_M_S], p[P_FADE_END_M_S]
    return min(1.0, max(0.0, (speed_m_s - v0) / (v1 - v0)))


@njit(cache=True, inline="always")
def in_blend(electric_ok: np.ndarray, bogie: int) -> bool:
    """Whether bogie ``bogie`` takes part in the blending: both bogies of its car are electric-ok."""
    first = bogie - bogie % 2
    return electric_ok[first] > 0.5 and electric_ok[first + 1] > 0.5


@njit(cache=True, inline="always")
def air_base(n_cars: int) -> int:
    """Offset of the per-bogie block (last trailer air allocation, N) in ``bs``."""
    return BS_CH0 + (n_cars + 1) * NBSC


@njit(cache=True)
def blend_init(p: np.ndarray) -> np.ndarray:
    """Fresh blending state for the train of ``p``: nothing requested, everything at rest."""
    n_cars = int(p[P_N_CARS])
    return np.zeros(air_base(n_cars) + 2 * n_cars)


@njit(cache=True, inline="always")
def air_force_rate_n_s(p: np.ndarray, bogie: int) -> float:
    """Rise of the bogie's air force with the inlet open [N/s]: nominal fill rate × A_p × gain."""
    b = bogie_base(p, bogie)
    return p[P_FILL_RATE_PA_S] * p[b + PB_AREA_M2] * p[b + PB_GAIN]


@njit(cache=True, inline="always")
def _shape(bs: np.ndarray, p: np.ndarray, i: int, x: float, alpha_up: float) -> float:
    """Shaped value of ``x`` in bs[i]: a first-order lag while rising, ``x`` itself when falling;
    returns its filtered rate [N/s] (kept in bs[i + 1])."""
    prev = bs[i]
    f = prev + alpha_up * (x - prev) if x > prev else x
    bs[i + 1] = filtered_rate(p, bs[i + 1], prev, f)
    bs[i] = f
    return bs[i + 1]


@njit(cache=True, inline="always")
def _covered(
    bs: np.ndarray,
    p: np.ndarray,
    wanted_n: float,
    demand_n: float,
    cap_sum: float,
    ebrake_available_n: np.ndarray,
    ebrake_achieved_n: np.ndarray,
    k_rail: float,
    out_ebrake_demand_n: np.ndarray,
) -> tuple[float, float]:
    """Requests per car (replacing the capacities cap_k that ``out_ebrake_demand_n`` holds on
    entry); returns (reference, predicted electric force) ``air_response_time`` ahead [N].
    The TCU figures are in its reported units: ``k_rail`` × them is the rail force."""
    dt = p[P_CYCLE_S]
    d = int(p[P_EB_DEAD_K])
    alpha_up = lag_factor(p, p[P_BUILD_UP_LAG_S])
    w_rate = _shape(bs, p, BS_W_F, wanted_n, alpha_up)
    d_rate = _shape(bs, p, BS_D_F, demand_n, alpha_up)
    # lead: the TCU lag on a rise (the achieved force then follows the shaped W after the dead
    # time), dead time + lag on a fall (it then follows W itself)
    lead_s = p[P_EB_LAG_S] + (d * dt if w_rate < 0.0 else 0.0)
    request = min(max(bs[BS_W_F] + lead_s * w_rate, 0.0), cap_sum)
    alpha = lag_factor(p, p[P_EB_LAG_S])
    n_cars = out_ebrake_demand_n.shape[0]
    predicted = 0.0
    for k in range(n_cars):
        cap_k = out_ebrake_demand_n[k]
        share = cap_k / cap_sum if cap_sum > 0.0 else 0.0
        model_now = channel_step(bs, p, k, ebrake_available_n[k] * k_rail, alpha)
        out_ebrake_demand_n[k] = request * share
        channel_record(bs, k, out_ebrake_demand_n[k])
        ahead = channel_predict(bs, p, k, alpha, w_rate * share, cap_k)
        corrected = max(ahead + ebrake_achieved_n[k] * k_rail - model_now, 0.0)  # Smith predictor
        bs[BS_CH0 + k * NBSC + BSC_PRED] = corrected
        if cap_k > 0.0:  # cars out of the blend: their bogies brake their own demand in air
            predicted += corrected
    # reference: the shaped demand after the TCU dead time, at the same horizon; a falling
    # demand is followed at once (extended over the horizon)
    channel_record(bs, n_cars, bs[BS_D_F])
    ahead_k = int(p[P_AIR_HORIZON_K]) - d
    if ahead_k <= 0:
        reference = channel_input(bs, n_cars, ahead_k)
    else:
        reference = bs[BS_D_F] + d_rate * ahead_k * dt
    reference = min(reference, demand_n + min(d_rate, 0.0) * p[P_AIR_HORIZON_K] * dt)
    bs[BS_CH0 + n_cars * NBSC + BSC_PRED] = reference
    bs[BS_POS] = (int(bs[BS_POS]) + 1) % EB_RING_CAP
    return max(reference, 0.0), predicted


@njit(cache=True, inline="always")
def _distribute(
    bs: np.ndarray,
    p: np.ndarray,
    shortfall: float,
    demand_n: np.ndarray,
    adhesion_cap_n: np.ndarray,
    electric_ok: np.ndarray,
    is_motor_car: np.ndarray,
    total_dem: float,
    motor_dem: float,
    trailer_lim: float,
    out_air_force_n: np.ndarray,
) -> None:
    """Shortfall to the trailer bogies first (each ∝ min(demand, adhesion cap), rising no faster
    than its cylinder fills), the rest to the motor bogies by demand (with no motor demand, to
    every blended bogie by demand); adds to ``out_air_force_n``, remembers the trailers' share."""
    n_bogies = out_air_force_n.shape[0]
    base = air_base(is_motor_car.shape[0])
    to_trailers = min(shortfall, trailer_lim)
    rest = shortfall - to_trailers
    for b in range(n_bogies):
        if in_blend(electric_ok, b) and is_motor_car[b // 2] <= 0.5 and trailer_lim > 0.0:
            share = to_trailers * min(demand_n[b], adhesion_cap_n[b]) / trailer_lim
            limit = bs[base + b] + air_force_rate_n_s(p, b) * p[P_CYCLE_S]
            if share > limit:  # the cylinder could not follow: the motors take the difference
                rest += share - limit
                share = limit
            out_air_force_n[b] += share
            bs[base + b] = share
        else:
            bs[base + b] = out_air_force_n[b]
    for b in range(n_bogies):
        if not in_blend(electric_ok, b):
            continue
        if motor_dem > 0.0:
            if is_motor_car[b // 2] > 0.5:
                out_air_force_n[b] += rest * demand_n[b] / motor_dem
        elif total_dem > 0.0:
            out_air_force_n[b] += rest * demand_n[b] / total_dem


@njit(cache=True, inline="always")
def blend(
    demand_n: np.ndarray,
    adhesion_cap_n: np.ndarray,
    electric_ok: np.ndarray,
    is_motor_car: np.ndarray,
    ebrake_available_n: np.ndarray,
    ebrake_achieved_n: np.ndarray,
    speed_m_s: float,
    p: np.ndarray,
    bs: np.ndarray,
    out_air_force_n: np.ndarray,
    out_ebrake_demand_n: np.ndarray,
) -> None:
    """Split the bogie demands [N] into air per bogie and electric per car; one call per
    controller cycle advances the blending state ``bs``.

    The TCUs' available/achieved forces and the electric request are in the TCU's own
    (reported) units; the sheet's factor ``P_EB_RAIL_PER_REPORTED`` converts them to the rail
    force the blending balances against the demand."""
    n_cars = is_motor_car.shape[0]
    k_rail = p[P_EB_RAIL_PER_REPORTED]  # applied where the TCU figures are read (x·1.0 is exact; no copies)
    want = 0.0
    cap_sum = 0.0
    for k in range(n_cars):
        out_ebrake_demand_n[k] = 0.0  # capacity cap_k for now, the request after _covered
        ok = in_blend(electric_ok, 2 * k)
        dem_k = demand_n[2 * k] + demand_n[2 * k + 1]
        if is_motor_car[k] > 0.5 and ok:
            want += dem_k
            cap = min(ebrake_available_n[k] * k_rail, adhesion_cap_n[2 * k] + adhesion_cap_n[2 * k + 1])
            out_ebrake_demand_n[k] = max(cap, 0.0)
            cap_sum += out_ebrake_demand_n[k]
        elif ok:
            want += p[P_COVER_TRAILER] * dem_k
    # pure-air bogies first: their own demand
    total_dem = 0.0
    trailer_lim = 0.0
    motor_dem = 0.0
    for b in range(2 * n_cars):
        out_air_force_n[b] = 0.0
        if not in_blend(electric_ok, b):  # its own demand, at once
            out_air_force_n[b] = demand_n[b]
            continue
        total_dem += demand_n[b]
        if is_motor_car[b // 2] > 0.5:
            motor_dem += demand_n[b]
        else:
            trailer_lim += min(demand_n[b], adhesion_cap_n[b])
    phi = fade_factor(p, speed_m_s) if np.isfinite(speed_m_s) else 0.0  # no speed: no electric brake
    reference, predicted = _covered(
        bs,
        p,
        min(want * phi, cap_sum),
        total_dem,
        cap_sum,
        ebrake_available_n,
        ebrake_achieved_n,
        k_rail,
        out_ebrake_demand_n,
    )
    _distribute(
        bs,
        p,
        max(0.0, reference - predicted),
        demand_n,
        adhesion_cap_n,
        electric_ok,
        is_motor_car,
        total_dem,
        motor_dem,
        trailer_lim,
        out_air_force_n,
    )
    if k_rail != 1.0:
        for k in range(n_cars):
            out_ebrake_demand_n[k] /= k_rail
