"""Electric → air hand-over when the train command becomes emergency (issue 12 item 5).

Emergency brakes pure air: every bogie leaves the blending at once, so ``blend`` asks
for no electric force any more, while the cylinders need about a second to build up
to the emergency pressure.  Dropping the electric brake at once therefore *reduced*
the braking effort during the transition to the safe state (0.72 → 0.42 m/s² for
about a second with BCU3 silenced in a blended stop).

With the hand-over (``hold_until_air``, the default and safe emergency concept) the
blending master keeps the electric brake and releases it only as far as the air has built up
to cover it.  Two references, the larger request wins per car:

* **held**: the electric demand of the last cycle before the emergency, released as the air
  rises above its level then::

      cover(t)  = k·Σ_b max(0, F_air,b(p_b(t)) − F_air,b(p_b(t_e)))   over bogies with a known pressure
      E_h(t)    = min(E_h(t − cycle), max(0, E(t_e) − cover(t)))         (never rises again)

* **service shadow** (:func:`service_shadow`): what the service stop the emergency replaced
  would command now.  The master keeps blending on the service inputs of t_e (adhesion caps,
  electric-ok) with each bogie's demand (1+ρ)·m·a/2 for the service deceleration a continuing
  its jerk-limited ramp to the last service demand received (a fault in the build-up: the
  electric brake would still have risen), with the live speed (fade) and TCU feedback.  It asks E_s (per
  car) and A_s,b (air per bogie) and the electric brake keeps what the emergency air does not
  cover of it::

      E(t) = min(ΣE_s, max(0, ΣE_s − k·Σ_b (F_air,b(p_b(t)) − A_s,b)))   over bogies with a known pressure

  The service stop brakes E_s + ρ·ΣA_s, the emergency E + ρ·ΣF_air with ρ the real blocks'
  share of the sheet's force; for every ρ ≥ k the emergency brakes at least as much.

F_air,b(p) = G_b·[(p − p_a)·A_p,b − F_rs,b]₊ (physics.md §1.6, the BCU's own rigging data);
k = ``bcu_sheet.air_credit_fraction``, the low end of the blocks' μ band relative to the
sheet's nominal μ, because the real blocks may deliver less than the sheet says; p_b the
bogie's measured BC pressure (its ``BCUn_Status``; NaN when stale: that bogie's air is not
credited, so the electric brake is held longer, never shorter) and t_e the last cycle before
the emergency.  The held E is shared over the motor cars as it was at t_e, the shadow's as the
shadow blending shares it.  The TCU still limits the achieved force to what it has available
(fade-out), so the hold never brakes more than the electric brake can.  ``drop`` is the old
behaviour (emergency is pure air from its first cycle) for trains whose emergency concept
forbids the electric brake in emergency.

State ``hs`` (float64, :func:`handover_init`); no clock, no I/O: per cycle
:func:`service_shadow` before ``blend`` (whose inputs it gives in emergency), then
:func:`handover_step` after it.
"""

from __future__ import annotations

import numpy as np

from hilbench.control.bcu import rotating_mass_factor
from hilbench.control.pack import (
    P_AIR_CREDIT,
    P_CYCLE_S,
    P_G,
    P_JERK_MAX,
    P_MU_DESIGN,
    P_N_CARS,
    P_P_ATM,
    PB_AREA_M2,
    PB_GAIN,
    PB_SPRING_N,
    bogie_base,
)
from hilbench.jit import njit

__all__ = [
    "CONCEPTS",
    "HS_ACTIVE",
    "HS_E_NOW",
    "HS_E0",
    "handover_init",
    "handover_step",
    "service_shadow",
    "air_force_n",
]

CONCEPTS = ("hold_until_air", "drop")
"""Emergency concepts: keep the electric brake until the air covers it (default), or drop it."""

HS_ACTIVE = 0
HS_E_NOW = 1  # electric force still held (train total, N)
HS_E0 = 2  # electric force at the start of the emergency (train total, N)
HS_CAR0 = 3  # per car: the electric demand of the last cycle before the emergency (N), N_CARS
# then per bogie: air force at t_e (N, NaN: unknown); then the service shadow (shadow_base):
SH_A = 0  # the shadow's service deceleration (m/s²): the master's command at t_e, then ramped
SH_GOAL = 1  # the service demand it ramps to (m/s²)
SH_IN = 2  # per bogie: adhesion cap (N), electric-ok at t_e: 2 × N_BOGIES


@njit(cache=True)
def shadow_base(n_cars: int) -> int:
    return HS_CAR0 + 3 * n_cars


def handover_init(p: np.ndarray) -> np.ndarray:
    n_cars = int(p[P_N_CARS])
    return np.zeros(shadow_base(n_cars) + SH_IN + 2 * 2 * n_cars)


@njit(cache=True)
def service_shadow(
    hs: np.ndarray,
    p: np.ndarray,
    emergency: bool,
    decel_cmd_m_s2: float,
    service_goal_m_s2: float,
    adhesion_cap_n: np.ndarray,
    electric_ok: np.ndarray,
    out_demand_n: np.ndarray,
    out_cap_n: np.ndarray,
    out_ok: np.ndarray,
) -> None:
    """The blending inputs of the service stop an emergency replaced; one call per controller cycle.

    Not in emergency: remembers the master's jerk-limited deceleration command, the service
    demand it ramps to (the latest service command received: a fault just after the brake
    command, inside the command delay, still replaces that stop) and each bogie's adhesion cap
    and electric-ok.  In emergency: the deceleration continues its ramp at the jerk limit and each
    bogie's demand is (1+ρ)·m·a/2 with m from its adhesion cap μ_design·m·g/2 (what the bogie's
    ``BCUn_Demand`` says).
    """
    n_bogies = adhesion_cap_n.shape[0]
    sb = shadow_base(int(p[P_N_CARS]))
    i = sb + SH_IN
    if not emergency:
        hs[sb + SH_A] = decel_cmd_m_s2
        hs[sb + SH_GOAL] = service_goal_m_s2
        for b in range(n_bogies):
            hs[i + b] = adhesion_cap_n[b]
            hs[i + n_bogies + b] = electric_ok[b]
        return
    step = p[P_JERK_MAX] * p[P_CYCLE_S]
    a = hs[sb + SH_A]
    a = min(max(hs[sb + SH_GOAL], a - step), a + step)
    hs[sb + SH_A] = a
    for b in range(n_bogies):
        cap = hs[i + b]
        out_demand_n[b] = (1.0 + rotating_mass_factor(p, b // 2)) * a * cap / (p[P_MU_DESIGN] * p[P_G])
        out_cap_n[b] = cap
        out_ok[b] = hs[i + n_bogies + b]


@njit(cache=True)
def air_force_n(p: np.ndarray, bogie: int, bc_pa: float) -> float:
    """Rail force of bogie ``bogie`` (0-based) at BC pressure ``bc_pa`` (Pa abs), §1.6."""
    b = bogie_base(p, bogie)
    return p[b + PB_GAIN] * max(0.0, (bc_pa - p[P_P_ATM]) * p[b + PB_AREA_M2] - p[b + PB_SPRING_N])


@njit(cache=True)
def handover_step(
    hs: np.ndarray,
    p: np.ndarray,
    emergency: bool,
    hold: bool,
    bc_pa: np.ndarray,
    ebrake_demand_n: np.ndarray,
    shadow_air_n: np.ndarray,
) -> None:
    """Adjust ``ebrake_demand_n`` (per car, N, in/out: ``blend``'s result) for the hand-over.

    ``bc_pa``: measured BC pressure per bogie (Pa abs, NaN = unknown).  In emergency with
    ``hold``, ``blend`` ran on :func:`service_shadow`'s inputs: ``ebrake_demand_n`` is then the
    shadow's electric request E_s and ``shadow_air_n`` its air per bogie A_s (N).
    """
    n_cars = int(p[P_N_CARS])
    n_bogies = 2 * n_cars
    a0 = HS_CAR0 + n_cars  # per bogie: air force at t_e (NaN: unknown)
    if not emergency:
        hs[HS_ACTIVE] = 0.0
        for k in range(n_cars):
            hs[HS_CAR0 + k] = ebrake_demand_n[k]
        for b in range(n_bogies):
            pb = bc_pa[b]
            hs[a0 + b] = air_force_n(p, b, pb) if np.isfinite(pb) else np.nan
        return
    if not hold:
        return
    if hs[HS_ACTIVE] == 0.0:
        hs[HS_ACTIVE] = 1.0
        e0 = 0.0
        for k in range(n_cars):
            e0 += hs[HS_CAR0 + k]
        hs[HS_E0] = e0
        hs[HS_E_NOW] = e0
    credit = p[P_AIR_CREDIT]  # the sheet's μ may be above the real blocks': count only the band's low end
    cover = 0.0  # credited air above its level at t_e
    above_shadow = 0.0  # air above the service shadow's
    for b in range(n_bogies):
        pb = bc_pa[b]
        if np.isfinite(pb):
            f = air_force_n(p, b, pb)
            above_shadow += f - shadow_air_n[b]
            if np.isfinite(hs[a0 + b]):
                cover += max(0.0, f - hs[a0 + b])
    e0 = hs[HS_E0]
    held = 0.0
    if e0 > 0.0:
        held = min(hs[HS_E_NOW], max(0.0, e0 - credit * cover))
        hs[HS_E_NOW] = held
    e_s = 0.0
    for k in range(n_cars):
        e_s += ebrake_demand_n[k]
    kept = min(e_s, max(0.0, e_s - credit * above_shadow))
    for k in range(n_cars):
        from_shadow = ebrake_demand_n[k] * kept / e_s if e_s > 0.0 else 0.0
        from_held = hs[HS_CAR0 + k] * held / e0 if e0 > 0.0 else 0.0
        ebrake_demand_n[k] = max(from_shadow, from_held)
