"""Electric → air hand-over when the train command becomes emergency (issue 12 item 5).

Emergency brakes pure air: every bogie leaves the blending at once, so ``blend`` asks
for no electric force any more, while the cylinders need about a second to build up
to the emergency pressure.  Dropping the electric brake at once therefore *reduced*
the braking effort during the transition to the safe state (0.72 → 0.42 m/s² for
about a second with BCU3 silenced in a blended stop).

With the hand-over (``hold_until_air``, the default and safe emergency concept) the
blending master keeps the electric demand it had in the last cycle before the
emergency and releases it only as far as the air has built up to cover it:

    cover(t)  = Σ_b max(0, F_air,b(p_b(t)) − F_air,b(p_b(t_e)))   over bogies with a known pressure
    E(t)      = min(E(t − cycle), max(0, E(t_e) − cover(t)))        (never rises again)

with F_air,b(p) = k·G_b·[(p − p_a)·A_p,b − F_rs,b]₊ (physics.md §1.6, the BCU's own rigging
data; k = ``bcu_sheet.air_credit_fraction``, the low end of the blocks' μ band relative to the
sheet's nominal μ, because the real blocks may deliver less than the sheet says), p_b the bogie's measured BC pressure (its ``BCUn_Status``; NaN when stale: that
bogie's air is not credited, so the electric brake is held longer, never shorter) and
t_e the last cycle before the emergency.  E is shared over the motor cars as it was at
t_e.  The TCU still limits the achieved force to what it has available (fade-out),
so the hold never brakes more than the electric brake can.  ``drop`` is the old
behaviour (emergency is pure air from its first cycle) for trains whose emergency
concept forbids the electric brake in emergency.

State ``hs`` (float64, :func:`handover_init`); no clock, no I/O: one call per cycle
after ``blend``.
"""

from __future__ import annotations

import numpy as np

from hilbench.control.pack import P_AIR_CREDIT, P_N_CARS, P_P_ATM, PB_AREA_M2, PB_GAIN, PB_SPRING_N, bogie_base
from hilbench.jit import njit

__all__ = ["CONCEPTS", "HS_ACTIVE", "HS_E_NOW", "HS_E0", "handover_init", "handover_step", "air_force_n"]

CONCEPTS = ("hold_until_air", "drop")
"""Emergency concepts: keep the electric brake until the air covers it (default), or drop it."""

HS_ACTIVE = 0
HS_E_NOW = 1  # electric force still held (train total, N)
HS_E0 = 2  # electric force at the start of the emergency (train total, N)
HS_CAR0 = 3  # per car: the electric demand of the last cycle before the emergency (N), N_CARS


def handover_init(p: np.ndarray) -> np.ndarray:
    n_cars = int(p[P_N_CARS])
    return np.zeros(HS_CAR0 + n_cars + 2 * n_cars)


@njit(cache=True)
def air_force_n(p: np.ndarray, bogie: int, bc_pa: float) -> float:
    """Rail force of bogie ``bogie`` (0-based) at BC pressure ``bc_pa`` (Pa abs), §1.6."""
    b = bogie_base(p, bogie)
    return p[b + PB_GAIN] * max(0.0, (bc_pa - p[P_P_ATM]) * p[b + PB_AREA_M2] - p[b + PB_SPRING_N])


@njit(cache=True)
def handover_step(
    hs: np.ndarray, p: np.ndarray, emergency: bool, hold: bool, bc_pa: np.ndarray, ebrake_demand_n: np.ndarray
) -> None:
    """Adjust ``ebrake_demand_n`` (per car, N, in/out: ``blend``'s result) for the hand-over.

    ``bc_pa``: measured BC pressure per bogie (Pa abs, NaN = unknown).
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
    e0 = hs[HS_E0]
    if e0 <= 0.0:
        return
    cover = 0.0
    for b in range(n_bogies):
        pb = bc_pa[b]
        if np.isfinite(pb) and np.isfinite(hs[a0 + b]):
            cover += max(0.0, air_force_n(p, b, pb) - hs[a0 + b])
    cover *= p[P_AIR_CREDIT]  # the sheet's μ may be above the real blocks': count only the band's low end
    e = min(hs[HS_E_NOW], max(0.0, e0 - cover))
    hs[HS_E_NOW] = e
    share = e / e0
    for k in range(n_cars):
        ebrake_demand_n[k] = max(ebrake_demand_n[k], hs[HS_CAR0 + k] * share)
