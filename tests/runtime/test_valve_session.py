"""The bench PWM valve test over CAN (``hilbench run --scenario pwm_valve_test.yaml``) against the
offline ``hilbench valve-test``: the same EP unit behind a BCU in Mode ValveTest, in lock-step over
python-can's virtual bus, must give the same pulses within 1 %.

Independent of each other: the session's figures come from ``BCUn_Status`` frames (0.25 kPa
resolution, one row per 10 ms cycle) decoded by the PC, the PWM timed by the BCU's own cycle
counter after its command delay; the offline run drives the unit's inlet directly at 1 ms.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import hilbench.cli.main as cli
from hilbench.calibrate.records import RecordOptions, check_record
from hilbench.paths import DEFAULT_CONFIG, SCENARIO_DIR
from hilbench.sim import valve_test as vt
from hilbench.system import load_system

SCENARIO = SCENARIO_DIR / "pwm_valve_test.yaml"
# a 21 s lock-step session with six emulated BCUs: ≈ 2 min of CPU, far more wall time on a shared
# machine (it reached 600 s at a load average above 4); never a timing assertion, only a guard
pytestmark = pytest.mark.timeout(1800)
DBC_STEP_KPA = 0.25
#: the BCUs start a valve test their command delay after the command
COMMAND_DELAY_S = load_system(DEFAULT_CONFIG).control.demand.command_delay_s


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    out = tmp_path_factory.mktemp("vts") / "session"
    assert cli.main(["run", "--scenario", str(SCENARIO), "--out", str(out), "--no-live"]) == 0
    return out


@pytest.fixture(scope="module")
def offline():
    sc, ep, _ = vt.load_valve_test_scenario(SCENARIO)
    return vt.run_valve_test(sc, ep)


@pytest.mark.slow
def test_session_over_can_agrees_with_offline_valve_test_within_1_percent(session, offline):
    s = json.loads((session / "summary.json").read_text())
    assert s["verdict"] == "pass" and s["complete"] and s["mode"] == "valve_test"
    on_bus = s["valve_test"]["per_bogie"]["1"]
    ref = offline.summary
    # the BCU starts charging its command delay after the command (control.demand.command_delay_s)
    assert on_bus["first_charge_s"] == pytest.approx(0.1 + COMMAND_DELAY_S, abs=1e-6)
    n = ref["n_pulses"]
    assert on_bus["n_pulses"] >= n  # the session's stop level uses the configured supply (not on the bus)
    for a, b in zip(ref["pulses"], on_bus["pulses"][:n]):
        assert b["v2_step_kpa"] == pytest.approx(a["v2_step_kpa"], rel=0.01)
        assert b["v2_end_kpa"] == pytest.approx(a["v2_end_kpa"], rel=0.01, abs=DBC_STEP_KPA)
        assert b["v1_peak_kpa"] == pytest.approx(a["v1_peak_kpa"], rel=0.01)
        assert b["hold_decay_kpa"] == pytest.approx(a["hold_decay_kpa"], rel=0.01, abs=DBC_STEP_KPA)
    assert on_bus["time_to_90pct_supply_s"] == pytest.approx(ref["time_to_90pct_supply_s"], rel=0.01)
    # the whole V2 trace, on the BCU's time base shifted to the offline first pulse
    sig = np.genfromtxt(session / "signals.csv", delimiter=",", names=True)
    t = sig["time_s"] - 0.01 - COMMAND_DELAY_S
    d = offline.data
    v2_off = np.interp(t, d[:, 0], d[:, 2])
    inside = (t >= 0) & (t <= d[-1, 0])
    supply = ref["supply_pressure_kpa"]
    assert np.max(np.abs(sig["bc_pressure_kpa_1"][inside] - v2_off[inside])) < 0.01 * supply
    # the other bogies were not tested: vented
    assert np.max(np.abs(sig["bc_pressure_kpa_4"])) <= DBC_STEP_KPA
    assert (session / "report.html").is_file() and (session / "trace.log").is_file()


@pytest.mark.slow
@pytest.mark.parametrize("which", ["folder", "trace"])
def test_session_folder_and_its_trace_are_calibration_records_as_they_stand(session, offline, which):
    """Matched against the offline valve test at the true values: only the DBC quantisation is left."""
    from hilbench.calibrate.fitparams import parse_fit
    from hilbench.calibrate.model import ValveTestModel
    from hilbench.calibrate.residuals import layout, residuals

    model = ValveTestModel(SCENARIO, None, [parse_fit("ep_brake.tube.diameter_m")])
    path = session if which == "folder" else session / "trace.log"
    rec = check_record(path, RecordOptions(), model.signal_names(), model.span_s(), valve_test=True, summary_keys=[])
    assert {c.signal for c in rec.channels} == {"bc_pressure_kpa_1", "output_chamber_pressure_kpa_1"}
    model.set_duration(max(float(c.t.max()) for c in rec.channels))
    lay = layout([rec])
    r = residuals(model.simulate(np.array([model.params[0].start])), lay)
    for c, sl in zip(rec.channels, lay.slices[0]):
        rms = float(np.sqrt(np.mean((r[sl] * c.sigma) ** 2)))
        assert rms < 1.0, (which, c.label, rms)  # kPa; V1 moves 600 kPa within a few cycles
