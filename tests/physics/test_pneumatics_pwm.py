"""PWM valve test (physics.md §2.3): staircase shape and the §2.3 reference figures."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from hilbench.paths import SCENARIO_DIR
from hilbench.sim.valve_test import ValveTestResult, load_valve_test_scenario, run_valve_test


@pytest.fixture(scope="module")
def pwm() -> ValveTestResult:
    sc, prm, _ = load_valve_test_scenario(SCENARIO_DIR / "pwm_valve_test.yaml")
    return run_valve_test(sc, prm)


def col(r: ValveTestResult, name: str) -> np.ndarray:
    return r.data[:, r.columns.index(name)]


def periods(r: ValveTestResult) -> list[tuple[np.ndarray, np.ndarray]]:
    """(charging mask, holding mask) of every complete period, from the inlet command."""
    t, cmd = col(r, "time_s"), col(r, "inlet_valve_1")
    on = np.nonzero(np.diff(cmd) > 0.5)[0] + 1  # first row with the command set
    out = []
    for a, b in zip(on[:-1], on[1:], strict=True):
        seg = np.zeros_like(t, dtype=bool)
        seg[a:b] = True
        out.append((seg & (cmd > 0.5), seg & (cmd < 0.5)))
    return out


def test_staircase_v1_above_v2_when_charging_and_sag_in_every_hold(pwm: ValveTestResult) -> None:
    t, v1, v2 = col(pwm, "time_s"), col(pwm, "output_chamber_pressure_kpa_1"), col(pwm, "bc_pressure_kpa_1")
    dead = 0.010 + 0.005  # dead time + one ramp constant of the default inlet valve
    ends = []
    ps = periods(pwm)
    assert len(ps) >= 8
    for charging, holding in ps:
        late = charging & (t > t[charging][0] + dead)
        assert np.all(v1[late] > v2[late])  # the sensor leads the cylinder
        hold_v2 = v2[holding]
        peak = int(np.argmax(hold_v2))
        assert peak < len(hold_v2) // 4  # V2 peaks just after the inlet closes
        assert np.all(np.diff(hold_v2[peak:]) < 0.0)  # ... then sags for the whole hold
        ends.append(hold_v2[-1])
    assert np.all(np.diff(ends) > 0.0)  # monotone staircase


def test_figures_resemble_physics_md_2_3(pwm: ValveTestResult) -> None:
    """V1 ≈ 600 kPa(g) within ≈ 0.2 s while V2 is at 30–80; ≈ 90 kPa per pulse; 8–12 kPa sag."""
    s = pwm.summary
    first = s["pulses"][0]
    assert 540.0 <= first["v1_at_0_2_s_kpa"] <= 660.0
    assert 30.0 <= first["v2_at_0_2_s_kpa"] <= 80.0
    for q in s["pulses"][:3]:
        assert 90.0 * 0.85 <= q["v2_step_kpa"] <= 90.0 * 1.15
    for q in s["pulses"]:
        assert 8.0 * 0.95 <= q["hold_decay_kpa"] <= 12.0 * 1.05
    assert s["reached_stop_fraction"]
    assert s["final_bc_pressure_kpa"] >= 0.9 * s["supply_pressure_kpa"]


def test_sub_step_count_converges(pwm: ValveTestResult) -> None:
    """The default sub-steps agree with 20 sub-steps (0.05 ms): V2 to 0.5 kPa; V1 to 10 kPa
    (1.5 % of its jump; during the ~10 MPa/s rise the coarse step lags by a fraction of a ms)."""
    sc, prm, _ = load_valve_test_scenario(SCENARIO_DIR / "pwm_valve_test.yaml")
    fine = run_valve_test(replace(sc, max_duration_s=8.0), replace(prm, substeps=20))
    n = fine.data.shape[0]
    for name, tol_kpa in (("bc_pressure_kpa_1", 0.5), ("output_chamber_pressure_kpa_1", 10.0)):
        assert np.max(np.abs(col(pwm, name)[:n] - col(fine, name))) < tol_kpa
