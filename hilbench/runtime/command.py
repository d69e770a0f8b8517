"""Brake command of a CAN session from a scenario's ``driver_demand`` time profile.

Same semantics as ``hilbench sim`` (:mod:`hilbench.sim.closed_loop`): before
``brake_initiation_time_s`` the command is release; afterwards each step holds from
its ``time_s`` (counted from initiation) until the next; a service step's demand is
``demand_m_s2`` or ``service_step``/N × a_max,service; emergency carries the emergency
deceleration for information (the BCUs apply emergency without jerk limit).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hilbench.control import ControlParams, service_step_decel
from hilbench.errors import ConfigError
from hilbench.runtime.session import RunSpec
from hilbench.sim.driver_demand import MODE_CODES, DriverDemand
from hilbench.sim.scenario import Scenario, load_scenario
from hilbench.units import kmh_to_m_s

__all__ = ["ProfileCommand", "run_spec", "load_run_spec"]


class ProfileCommand:
    """session time (s) → (mode, demand m/s², blended)."""

    def __init__(self, spec: DriverDemand, control: ControlParams, t_init_s: float) -> None:
        self.t_init_s = t_init_s
        self.blended = 1.0 if spec.blending == "ep_compound" else 0.0
        self.t = np.array([s.time_s for s in spec.steps])
        self.mode = [float(MODE_CODES[s.mode]) for s in spec.steps]
        a_em = control.demand.emergency_decel_m_s2
        self.demand = [
            (s.demand_m_s2 if s.demand_m_s2 is not None else service_step_decel(int(s.service_step or 0), control))
            if s.mode == "service"
            else (a_em if s.mode == "emergency" else 0.0)
            for s in spec.steps
        ]

    def __call__(self, t_s: float) -> tuple[float, float, float]:
        t_rel = t_s - self.t_init_s
        if t_rel < -1e-9:
            return 0.0, 0.0, self.blended
        i = int(np.searchsorted(self.t, t_rel + 1e-9, side="right")) - 1
        if i < 0:
            return 0.0, 0.0, self.blended
        return self.mode[i], self.demand[i], self.blended


def run_spec(scenario: Scenario, control: ControlParams, *, scenario_file: str = "") -> RunSpec:
    """:raises ConfigError: the scenario's brake kind is not a closed-loop driver command."""
    spec = scenario.brake
    if not isinstance(spec, DriverDemand):
        raise ConfigError(
            f"{scenario_file or scenario.name}: brake.kind: hilbench run needs a closed-loop "
            f"driver command (kind: driver_demand), got {type(spec).KIND!r}"
        )
    return RunSpec(
        name=scenario.name,
        initial_speed_m_s=kmh_to_m_s(scenario.initial_speed_kmh),
        load_case=scenario.load_case,
        track=scenario.track,
        time_limit_s=scenario.time_limit_s,
        brake_initiation_time_s=scenario.brake_initiation_time_s,
        command=ProfileCommand(spec, control, scenario.brake_initiation_time_s),
        mode=spec.mode_label,
        scenario_file=scenario_file,
    )


def load_run_spec(path: str | Path, control: ControlParams) -> RunSpec:
    return run_spec(load_scenario(path), control, scenario_file=str(path))
