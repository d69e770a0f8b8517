"""Thin Python wrapper around one bogie's kernels, for emulators and tests (one call per cycle)."""

from __future__ import annotations

import numpy as np

from hilbench.control.bcu import bcu_control, bcu_demand, bcu_init
from hilbench.control.layout import (
    BCU_U,
    N_U,
    N_Y,
    U_AIR_FORCE_N,
    U_BLEND_VALID,
    U_INPUTS_VALID,
    U_NAMES,
    Y_FORCE_DEMAND_N,
    bcu_output_view,
)
from hilbench.control.pack import P_CYCLE_S

__all__ = ["Bcu"]


class Bcu:
    """One BCU: parameter vector ``p``, state ``s``, inputs ``u`` and outputs ``y`` (float64).

    >>> bcu = Bcu(p, bogie_index=0)            # doctest: +SKIP
    >>> bcu.set_inputs(mode=1, demand_m_s2=0.8, air_spring_pa=..., v1_pressure_pa=...)
    >>> bcu.step()                              # demand + control with pure air
    >>> bcu.y[Y_INLET], bcu.y[Y_EXHAUST]
    """

    __slots__ = ("p", "s", "u", "y", "bogie_index", "dt_s")

    def __init__(self, p: np.ndarray, bogie_index: int) -> None:
        self.p = p
        self.bogie_index = bogie_index
        self.dt_s = float(p[P_CYCLE_S])
        self.s = bcu_init(p, bogie_index)
        self.u = np.zeros(N_U)
        self.u[U_INPUTS_VALID] = 1.0
        self.y = np.zeros(N_Y)

    def set_inputs(self, **values: float) -> None:
        """Set inputs by their U_NAMES name (e.g. ``mode=1, demand_m_s2=0.8``); nothing is set
        when a name is unknown."""
        unknown = [name for name in values if name not in U_NAMES]
        if unknown:
            raise KeyError(f"unknown BCU input {unknown[0]!r} (expected one of: {', '.join(U_NAMES)})")
        BCU_U.write(self.u, 0, **values)

    def demand(self) -> float:
        """Stage 1; returns this bogie's force demand [N] (what goes to the blending master)."""
        bcu_demand(self.s, self.p, self.u, self.y, self.dt_s)
        return float(self.y[Y_FORCE_DEMAND_N])

    def control(self, air_force_n: float | None) -> None:
        """Stage 3 with the blending master's allocation, or ``None`` when none is available
        (the bogie then brakes its own demand with air and flags FAULT_BLEND_STALE if blended)."""
        self.u[U_BLEND_VALID] = 0.0 if air_force_n is None else 1.0
        self.u[U_AIR_FORCE_N] = 0.0 if air_force_n is None else air_force_n
        bcu_control(self.s, self.p, self.u, self.y, self.dt_s)

    def step(self, air_force_n: float | None = None) -> None:
        """Both stages in one cycle; without an allocation the bogie brakes its own demand."""
        demand = self.demand()
        self.control(demand if air_force_n is None else air_force_n)

    def outputs(self) -> dict[str, float]:
        """Outputs by Y_NAMES name (for logging; index ``y`` directly on the hot path)."""
        return {name: float(v) for name, v in bcu_output_view(self.y)._asdict().items()}
