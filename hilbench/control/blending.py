"""Train-level electric-priority blending, trailer first, with fade-out (physics.md §3.3–3.4).

Only bogies whose ``electric_ok`` flag is set (service, blended, valid command) take
part; every other bogie (pure air, emergency, fallback) gets its own demand as air,
so pure-air and emergency braking never request electric force.  For the blended set:

* capacity of motor car k (both bogies blended): cap_k = min(F_avail,k, adhesion_k),
  adhesion_k = Σ bogie adhesion caps (μ_design·m·g);
* electric wanted W = Σ_motor F_dem + cover·Σ_trailer F_dem, times the BCU fade ramp
  φ(v) (1 above v_f1, linear to 0 at v_f0): F_e,req = min(W·φ, Σ cap_k), shared in
  proportion to cap_k;
* shortfall ΔF = Σ F_dem − min(Σ F_e,achieved, F_e,req): the achieved force is
  credited, but never more than is being requested, so the air starts filling as soon
  as the request falls (it does not wait for the electric actuator's lag);
* ΔF to the trailer bogies first, each up to min(own demand, own adhesion cap), in
  proportion to that limit; the rest to the motor bogies in proportion to their
  demand (if there is no motor demand, to every blended bogie by demand).

With an ideal actuator (achieved = request) Σ air + Σ electric = Σ F_dem exactly.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from hilbench.control.pack import P_COVER_TRAILER, P_FADE_END_M_S, P_FADE_START_M_S

__all__ = ["blend", "fade_factor"]


@njit(cache=True)
def fade_factor(p: np.ndarray, speed_m_s: float) -> float:
    """BCU-side electric ramp φ(v): 1 at v ≥ v_f1, linear to 0 at v_f0, 0 below."""
    v1, v0 = p[P_FADE_START_M_S], p[P_FADE_END_M_S]
    return min(1.0, max(0.0, (speed_m_s - v0) / (v1 - v0)))


@njit(cache=True)
def blend(demand_n: np.ndarray, adhesion_cap_n: np.ndarray, electric_ok: np.ndarray,
          is_motor_car: np.ndarray, ebrake_available_n: np.ndarray, ebrake_achieved_n: np.ndarray,
          speed_m_s: float, p: np.ndarray, out_air_force_n: np.ndarray,
          out_ebrake_demand_n: np.ndarray) -> None:
    """Split the bogie demands [N] into air per bogie and electric per car (rail force, N)."""
    n_cars = is_motor_car.shape[0]
    total_dem = 0.0
    want = 0.0
    cap_sum = 0.0
    for k in range(n_cars):
        out_ebrake_demand_n[k] = 0.0
        ok = electric_ok[2 * k] > 0.5 and electric_ok[2 * k + 1] > 0.5
        dem_k = demand_n[2 * k] + demand_n[2 * k + 1]
        if is_motor_car[k] > 0.5 and ok:
            want += dem_k
            cap = min(ebrake_available_n[k], adhesion_cap_n[2 * k] + adhesion_cap_n[2 * k + 1])
            out_ebrake_demand_n[k] = max(cap, 0.0)  # capacity for now, scaled below
            cap_sum += out_ebrake_demand_n[k]
        elif ok:
            want += p[P_COVER_TRAILER] * dem_k
    phi = fade_factor(p, speed_m_s) if np.isfinite(speed_m_s) else 0.0  # no speed: no electric brake
    request = min(want * phi, cap_sum)
    achieved = 0.0
    for k in range(n_cars):
        if out_ebrake_demand_n[k] > 0.0:
            achieved += ebrake_achieved_n[k]
        out_ebrake_demand_n[k] = request * out_ebrake_demand_n[k] / cap_sum if cap_sum > 0.0 else 0.0
    # pure-air bogies first: their own demand
    trailer_lim = 0.0
    motor_dem = 0.0
    for b in range(2 * n_cars):
        out_air_force_n[b] = 0.0
        if electric_ok[b] <= 0.5:
            out_air_force_n[b] = demand_n[b]
            continue
        total_dem += demand_n[b]
        if is_motor_car[b // 2] > 0.5:
            motor_dem += demand_n[b]
        else:
            trailer_lim += min(demand_n[b], adhesion_cap_n[b])
    shortfall = max(0.0, total_dem - min(max(achieved, 0.0), request))
    to_trailers = min(shortfall, trailer_lim)
    rest = shortfall - to_trailers
    for b in range(2 * n_cars):
        if electric_ok[b] <= 0.5:
            continue
        if is_motor_car[b // 2] > 0.5:
            if motor_dem > 0.0:
                out_air_force_n[b] += rest * demand_n[b] / motor_dem
        elif trailer_lim > 0.0:
            out_air_force_n[b] += to_trailers * min(demand_n[b], adhesion_cap_n[b]) / trailer_lim
        if motor_dem <= 0.0 and total_dem > 0.0:
            out_air_force_n[b] += rest * demand_n[b] / total_dem
