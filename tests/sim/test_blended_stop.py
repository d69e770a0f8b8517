"""The blended service stop on the closed-loop virtual prototype against the blending criteria.

Criteria from the issue and physics.md §3.4–3.5, not from this code's output: the physical
total brake force Σ(T_p + T_e)/Rw (``brake_force_kn``, from the train model) within 5 % of the
summed bogie demands from the end of the build-up through the fade-out down to 3 km/h, the
jerk limit j_max = 0.75 m/s³ ([S12]) on the measured deceleration, and valve control that does
not overshoot the ramping cylinder targets of the fade (~15 kPa, about twice the ε band).
The BCUs here know their train exactly (sheet = plant, hilbench.system.plant_chain).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from hilbench.control.bcu import bcu_init
from hilbench.control.blending import blend_init
from hilbench.control.pack import pack_control
from hilbench.sim.closed_loop import ClosedLoopRun
from hilbench.sim.scenario import load_scenario
from hilbench.sim.summary import summarize
from hilbench.system import plant_chain

SCENARIO = Path(__file__).resolve().parents[2] / "configs" / "scenarios" / "ep_compound_45kmh.yaml"


@pytest.fixture(scope="module")
def stop() -> tuple[dict, dict]:
    """The blended stop with BCUs that know their train exactly (sheet = plant): only then must
    the physical total meet the demand.  With the calibrated sheet the air under-delivers by the
    plant/sheet gain ratio (tests/sim/test_bcu_sheet.py, test_closed_loop.py)."""
    sc = load_scenario(SCENARIO)
    # a level whose after-fade pressures stay well below the 450 kPa(g) cap on the calibrated
    # plant (B7 with an exact sheet needs ≈ 440 kPa(g) on the motor bogies, where the cylinders
    # fill too slowly near the cap to follow the fade ramp)
    steps = (dataclasses.replace(sc.brake.steps[0], service_step=None, demand_m_s2=0.76),)
    sc = dataclasses.replace(sc, brake=dataclasses.replace(sc.brake, steps=steps))
    run = ClosedLoopRun(sc)
    run.pc[:] = pack_control(run.system.control, plant_chain(run.system.train))
    run.st.s[:] = np.stack([bcu_init(run.pc, b) for b in range(6)])
    run.st.bs[:] = blend_init(run.pc)
    run.run()
    rec = run.recording()
    summary = summarize(rec)
    return summary, {name: rec.column(name) for name in rec.names}


def test_physical_total_meets_the_demand_from_build_up_through_fade_out(stop):
    summary, sig = stop
    demand = sum(sig[f"force_demand_kn_{b}"] for b in range(1, 7))
    total = sig["brake_force_kn"]
    t, v_kmh = sig["time_s"], sig["speed_m_s"] * 3.6
    plateau = demand.max()
    # the end of the initial build-up: the demand at its plateau and the total within 5 % of it
    built = np.flatnonzero((demand >= 0.995 * plateau) & (total >= 0.95 * demand))[0]
    assert t[built] - summary["brake_initiation_time_s"] < 3.0  # (command delay + ramp + response)
    win = (t >= t[built]) & (v_kmh >= 3.0)
    ratio = total[win] / demand[win]
    assert win.sum() > 1000 and v_kmh[win].max() > 40.0
    assert np.all(np.abs(ratio - 1.0) <= 0.05), (ratio.min(), ratio.max())


def test_jerk_limit_holds_over_the_blended_stop(stop):
    summary, _ = stop
    assert summary["max_jerk_m_s3"] <= 0.75


def test_cylinders_do_not_overshoot_their_targets(stop):
    summary, sig = stop
    braking = (sig["time_s"] >= summary["brake_initiation_time_s"]) & (sig["speed_m_s"] > 0.3)
    for b in range(1, 7):
        over = sig[f"bc_pressure_kpa_{b}"][braking] - sig[f"bc_target_kpa_{b}"][braking]
        assert over.max() <= 15.0, b
