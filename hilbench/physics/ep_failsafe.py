"""Fail-safe state of an EP brake unit whose BCU went silent (issue 12 item 6).

A BCU that dies (or loses its supply) de-energises every magnet valve of its EP unit:
the inlet and exhaust solenoids (physics.md §2 topology) close, and the emergency
magnet valve — energised to *release* in the usual "de-energise to brake" design —
drops out and lets the relay valve fill the brake cylinder from the supply with the
load-weighed emergency pressure of the variable-load valve.  The cylinder therefore
does not hold its last pressure: after the relay valve's dead time it moves to the
fallback pressure p_fb (up or down: a relay valve also exhausts to its pilot
pressure) with the relay's first-order time constant:

    p(t) = p_fb + (p_0 − p_fb)·exp(−(t − t_0 − t_d)/τ)   for t > t_0 + t_d, else p_0
    p_fb = p_a + p_fb,AW0 + x·(p_fb,AW3 − p_fb,AW0),   x = (p_as − p_as,AW0)/(p_as,AW3 − p_as,AW0) ∈ [0, 1]

with t_0 the time of the unit's last known pressure p_0 (the BCU's last usable
status), p_as the car's air-spring pressure and its AW0/AW3 calibration points (the
same load signal the BCU weighs with).  Closed form, no state: the PC evaluates it at
the end of every cycle for each bogie whose BCU is in fault.  Parameters in
``ep_brake.fail_safe`` (configs/placeholders.yaml, all [G]).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from hilbench.config.loader import param
from hilbench.units import P_ATM_PA

__all__ = ["FailSafeParams", "fallback_target_pa", "fallback_bc_pa"]


@dataclass(frozen=True, slots=True, kw_only=True)
class FailSafeParams:
    """The emergency/relay path of an EP unit with its magnets de-energised."""

    pressure_aw0_kpa_g: float = param(
        unit="kPa(g)", ge=0.0, le=1000.0, doc="relay-valve output (variable-load valve) at AW0"
    )
    pressure_aw3_kpa_g: float = param(unit="kPa(g)", ge=0.0, le=1000.0, doc="... at AW3")
    dead_time_s: float = param(unit="s", ge=0.0, le=5.0, doc="magnet drop-out + relay valve dead time")
    time_constant_s: float = param(unit="s", gt=0.0, le=10.0, doc="relay valve first-order fill/vent time constant")

    def __post_init__(self) -> None:
        if self.pressure_aw3_kpa_g < self.pressure_aw0_kpa_g:
            raise ValueError(
                f"pressure_aw3_kpa_g: expected >= pressure_aw0_kpa_g ({self.pressure_aw0_kpa_g}), "
                f"got {self.pressure_aw3_kpa_g}"
            )


def fallback_target_pa(fs: FailSafeParams, air_spring_pa: float, aw0_pa: float, aw3_pa: float) -> float:
    """p_fb (Pa abs) for the car's air-spring pressure (non-finite: AW3, the higher one)."""
    x = (air_spring_pa - aw0_pa) / (aw3_pa - aw0_pa) if math.isfinite(air_spring_pa) else 1.0
    x = min(1.0, max(0.0, x))
    return P_ATM_PA + 1e3 * (fs.pressure_aw0_kpa_g + x * (fs.pressure_aw3_kpa_g - fs.pressure_aw0_kpa_g))


def fallback_bc_pa(fs: FailSafeParams, p0_pa: float, target_pa: float, t_since_s: float) -> float:
    """BC pressure (Pa abs) ``t_since_s`` after the last known pressure ``p0_pa``."""
    t = t_since_s - fs.dead_time_s
    if t <= 0.0:
        return p0_pa
    return target_pa + (p0_pa - target_pa) * math.exp(-t / fs.time_constant_s)
