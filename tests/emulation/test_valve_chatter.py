"""No valve toggles faster than the controller's minimum on/off time, in sim and over CAN.

Defect (issue 11.3): in the default blended session over CAN the blending master's bogie 1
had ``bc_target_kpa_1`` flipping between p_0 (≈ 31 kPa) and 0 every 10 ms from 1.7 to 3.0 s
and its inlet valve toggled every cycle, while ``hilbench sim`` kept it at 0.  Cause: the
master blended every 10 ms cycle on inputs that arrive every 20 ms (``BCUn_Demand``,
``PC_EBrake_Cn``) in alternating cycles, so its rate filters and Smith correction alternated
(:func:`hilbench.emulation.node.blend_params`).

The bound is the controller's own: a valve pulse lasts at least ``valves.min_pulse_s``; a
valve that closes stays closed for at least one pulse's length as well (the controller laps
``settle_s`` ≥ ``min_pulse_s`` after each pulse).  WSP has authority over a bogie's valves
while active, with its own timing, so runs touching WSP activity are left out.  Signals are
sampled once per controller cycle in both paths.
"""

from __future__ import annotations

import numpy as np
import pytest

from hilbench.paths import SCENARIO_DIR
from hilbench.runtime.bench import load_bench
from hilbench.runtime.command import load_run_spec
from hilbench.runtime.session import Session
from hilbench.sim.driver_demand import DriverDemand
from hilbench.sim.scenario import load_scenario
from hilbench.sim.session import run_scenario


def _closed_loop() -> list[str]:
    """Every shipped train scenario with a driver command (the valve test has no brake: section)."""
    import yaml

    return sorted(
        p.stem
        for p in SCENARIO_DIR.glob("*.yaml")
        if "brake" in (yaml.safe_load(p.read_text()) or {}) and isinstance(load_scenario(p).brake, DriverDemand)
    )


CLOSED_LOOP = _closed_loop()


def runs(x: np.ndarray) -> list[tuple[bool, int, int]]:
    """(state, first sample, length in samples) of the runs of a 0/1 signal, first and last run
    dropped (the recording's ends cut them)."""
    on = x > 0.5
    edges = np.flatnonzero(np.diff(on.astype(np.int8))) + 1
    bounds = np.concatenate([[0], edges, [on.size]])
    out = [(bool(on[a]), int(a), int(b - a)) for a, b in zip(bounds[:-1], bounds[1:])]
    return out[1:-1]


def test_runs_helper():
    assert runs(np.array([0, 1, 1, 0, 0, 0, 1, 0, 1, 1])) == [(True, 1, 2), (False, 3, 3), (True, 6, 1), (False, 7, 1)]


def short_runs(sig, min_cycles: int) -> dict[str, int]:
    """Valve runs shorter than ``min_cycles`` outside WSP authority, per valve column.

    While a bogie's WSP is active it drives that bogie's valves with its own timing (dump until
    the axle recovers, re-apply pulses), so runs touching a WSP-active sample (±1) are not the
    valve controller's and are left out."""
    out = {}
    for name in sig.dtype.names:
        if not name.startswith(("inlet_valve_", "exhaust_valve_")):
            continue
        b = name.rsplit("_", 1)[1]
        wsp = sig[f"wsp_active_{b}"] > 0.5 if f"wsp_active_{b}" in sig.dtype.names else np.zeros(sig.size, bool)
        n = sum(1 for _, a, k in runs(sig[name]) if k < min_cycles and not wsp[max(0, a - 1) : a + k + 1].any())
        if n:
            out[name] = n
    return out


def _signals(path):
    return np.genfromtxt(path / "signals.csv", delimiter=",", names=True)


def _min_cycles(bench) -> int:
    c = bench.control
    return max(1, round(c.valves.min_pulse_s / c.cycle_s))


def test_shipped_closed_loop_scenarios_exist():
    assert {"ep_compound_45kmh", "pure_air_43kmh", "emergency_80kmh"} <= set(CLOSED_LOOP)


@pytest.mark.slow
@pytest.mark.parametrize("scenario", CLOSED_LOOP)
def test_no_valve_chatter_in_sim(scenario, tmp_path):
    path = SCENARIO_DIR / f"{scenario}.yaml"
    run_scenario(path, tmp_path)
    bench = load_bench(load_scenario(path).config_path)
    sig = _signals(tmp_path)
    assert sum(n.startswith(("inlet_valve_", "exhaust_valve_")) for n in sig.dtype.names) == 12
    assert short_runs(sig, _min_cycles(bench)) == {}


@pytest.mark.slow
@pytest.mark.parametrize("scenario", CLOSED_LOOP)
def test_no_valve_chatter_in_a_lockstep_session(scenario, tmp_path):
    path = SCENARIO_DIR / f"{scenario}.yaml"
    bench = load_bench(load_scenario(path).config_path)
    s = Session(bench, load_run_spec(path, bench.control), lockstep=True, out_dir=tmp_path).run()
    assert s["verdict"] == "pass"
    sig = _signals(tmp_path)
    assert sum(n.startswith(("inlet_valve_", "exhaust_valve_")) for n in sig.dtype.names) == 12
    assert short_runs(sig, _min_cycles(bench)) == {}
    if scenario == "ep_compound_45kmh":  # the reported symptom, in the terms of the report
        window = (sig["time_s"] > 1.7) & (sig["time_s"] < 3.0)
        assert np.all(sig["bc_target_kpa_1"][window] == 0.0)
