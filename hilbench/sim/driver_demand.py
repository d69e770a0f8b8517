"""``brake: {kind: driver_demand}``: the closed-loop virtual prototype's driver command.

The driver's brake controller (or ATO) commands a mode and a demand; the six BCUs, the
train-level blending and the EP brake pneumatics do the rest (:mod:`hilbench.sim.closed_loop`).
``steps`` is a time profile from brake initiation, each step held until the next::

    brake:
      kind: driver_demand
      blending: ep_compound        # or pure_air
      steps:
        - {time_s: 0.0, mode: service, demand_m_s2: 0.8}
        - {time_s: 30.0, mode: release}

A service step may give ``service_step`` (1..7, B1–B7 of the master controller, mapped to
step/7 × a_max,service) instead of ``demand_m_s2``.  Emergency is pure air and not jerk-limited
whatever ``blending`` says (physics.md §3.1, §3.9).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Literal

from hilbench.config.loader import param

__all__ = ["DemandStep", "DriverDemand", "MODE_CODES"]

MODE_CODES: dict[str, int] = {"release": 0, "service": 1, "emergency": 2}
"""Driver modes → the controller's U_MODE codes: ``Mode[name.upper()]`` of hilbench.control.layout
(written out, not imported: importing hilbench.control loads the numba kernels, and scenario
parsing stays light; tests/control/test_int_enums.py checks the two agree)."""


@dataclass(frozen=True, slots=True, kw_only=True)
class DemandStep:
    """One step of the driver's command, held from ``time_s`` (after brake initiation)."""

    time_s: float = param(unit="s", ge=0, le=3600, doc="from brake initiation")
    mode: Literal["release", "service", "emergency"]
    demand_m_s2: float | None = param(None, unit="m/s²", ge=0, le=1.5, doc="service demand (deceleration)")
    service_step: int | None = param(None, unit="1", ge=0, le=7, doc="B0..B7 instead of demand_m_s2")

    def __post_init__(self) -> None:
        if self.mode == "service":
            if (self.demand_m_s2 is None) == (self.service_step is None):
                raise ValueError("service: expected exactly one of demand_m_s2 or service_step")
        elif self.demand_m_s2 is not None or self.service_step is not None:
            raise ValueError(f"mode {self.mode}: takes no demand_m_s2/service_step (only service does)")


@dataclass(frozen=True, slots=True, kw_only=True)
class DriverDemand:
    """Closed loop: the driver's command drives six BCUs + EP brakes + the train model."""

    KIND: ClassVar[str] = "driver_demand"
    RUNNER: ClassVar[str] = "hilbench.sim.closed_loop:ClosedLoopRun"
    blending: Literal["pure_air", "ep_compound"] = "pure_air"
    steps: tuple[DemandStep, ...]

    def __post_init__(self) -> None:
        if not self.steps:
            raise ValueError("steps: expected at least one step")
        times = [s.time_s for s in self.steps]
        if any(b <= a for a, b in zip(times, times[1:])):
            raise ValueError("steps: expected strictly increasing time_s")

    @property
    def uses_electric_brake(self) -> bool:
        return self.blending == "ep_compound" and any(s.mode == "service" for s in self.steps)

    @property
    def main_mode(self) -> str:
        """emergency if any step is, else service if any step is, else release."""
        modes = {s.mode for s in self.steps} - {"release"}
        return "emergency" if "emergency" in modes else ("service" if modes else "release")

    @property
    def mode_label(self) -> str:
        """What summary.json, ``sim`` and ``run`` call the brake mode: ``service, blended``,
        ``service, pure air``, ``emergency, pure air`` (emergency is never blended)."""
        main = self.main_mode
        return f"{main}, {'blended' if main == 'service' and self.blending == 'ep_compound' else 'pure air'}"
