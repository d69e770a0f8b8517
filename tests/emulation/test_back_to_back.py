"""Emulated BCUs against the PC side on the virtual bus (lock-step), and against `hilbench sim`."""

from __future__ import annotations

import json
import threading
import time
from dataclasses import replace

import can
import numpy as np
import pytest
from can.interfaces import virtual

from hilbench.cli import emulate
from hilbench.paths import SCENARIO_DIR
from hilbench.runtime.bench import load_bench
from hilbench.runtime.command import load_run_spec
from hilbench.runtime.session import Session
from hilbench.sim.scenario import load_scenario
from hilbench.sim.session import run_scenario
from hilbench.units import P_ATM_PA


@pytest.mark.parametrize("scenario", ["ep_compound_45kmh", "pure_air_43kmh"])
def test_lockstep_session_matches_sim_within_one_percent(tmp_path, scenario):
    path = SCENARIO_DIR / f"{scenario}.yaml"
    sim = run_scenario(path, tmp_path / "sim")
    bench = load_bench(load_scenario(path).config_path)  # as `hilbench run --scenario` does
    run = Session(bench, load_run_spec(path, bench.control), lockstep=True, out_dir=tmp_path / "run").run()
    assert run["verdict"] == "pass" and sim["stopped"] and run["stopped"]
    assert run["stopping_distance_m"] == pytest.approx(sim["stopping_distance_m"], rel=0.01)
    assert run["initial_speed_m_s"] == pytest.approx(sim["initial_speed_m_s"], rel=1e-6)
    assert run["config_hash"] == sim["config_hash"]


def pure_air_service(t):
    """Service brake 1.0 m/s² from 0.2 s in pure air: every bogie fills its cylinder (in a blended
    stop the motor bogies stay released at speed while their electric brake builds up)."""
    return (1.0, 1.0, 0.0) if t >= 0.2 - 1e-9 else (0.0, 0.0, 0.0)


def test_every_bcu_answers_every_cycle_and_pressures_arrive(bench, short_spec, tmp_path):
    s = Session(bench, replace(short_spec(), command=pure_air_service), lockstep=True, out_dir=tmp_path)
    summary = s.run()
    assert summary["verdict"] == "pass"
    frames = summary["bus"]["frames"]
    assert frames["unusable_by_message"] == {} and frames["unknown_ids"] == {}
    cycles = s.cycles
    for b in range(1, 7):
        assert frames["messages"][f"BCU{b}_Status"]["usable"] == cycles
        assert frames["messages"][f"BCU{b}_Demand"]["usable"] == (cycles + 1) // 2  # 20 ms
        emu = s.emulators[f"BCU{b}"]
        bc_kpa = s.pc.rx_status[b - 1].values[1]
        assert bc_kpa == pytest.approx((emu.bc_pa - P_ATM_PA) / 1e3, abs=0.125)  # 0.25 kPa resolution
        assert bc_kpa > 50.0  # braking
    # the emulators counted no bad frame either
    for name, st in summary["bus"]["emulator_frames"]["bcus"].items():
        assert st["unusable_by_message"] == {}, name


def test_message_cycle_times_in_lockstep_equal_the_dbc(bench, short_spec, tmp_path):
    Session(bench, short_spec(), lockstep=True, out_dir=tmp_path).run()
    timing = json.loads((tmp_path / "timing.json").read_text())
    mct = timing["message_cycle_times"]
    for name, st in mct.items():
        assert st["mean_ms"] == pytest.approx(st["dbc_cycle_ms"]), name
        assert st["violations"] == 0, name
    assert {"PC_TrainCmd", "PC_Load_C1", "BCU6_Demand", "BCU_AirForce_B", "BCU_EBrakeDemand_C3"} <= set(mct)
    assert "PC_EBrake_C2" not in mct  # trailer: no electric brake frames
    assert timing["overruns"] == 0 and timing["lateness_us"]["max"] == 0.0


@pytest.mark.timeout(120)
def test_external_emulator_gives_the_same_session(bench, short_spec, tmp_path):
    """BCU3 as an external node (what `hilbench emulate --bcu 3` serves, in another thread) == in process."""
    spec = short_spec()
    ref = Session(bench, spec, lockstep=True, out_dir=tmp_path / "ref")
    ref.run()
    cfg = replace(bench.setup.config, nodes={**bench.setup.config.nodes, "BCU3": "external"})
    ext_bench = replace(bench, setup=replace(bench.setup, config=cfg))
    n_before = len(virtual.channels.get(cfg.channel, []))
    rc = {}
    t = threading.Thread(target=lambda: rc.setdefault("rc", emulate.serve(bench, ["BCU3"], ref.cycles)))
    t.start()
    deadline = time.monotonic() + 60
    while len(virtual.channels.get(cfg.channel, [])) == n_before and time.monotonic() < deadline:
        time.sleep(0.01)  # the emulator's bus is open before the first PC frame
    ext = Session(ext_bench, spec, lockstep=True, out_dir=tmp_path / "ext")
    summary = ext.run()
    t.join(timeout=30)
    assert rc.get("rc") == 0
    assert summary["verdict"] == "pass" and summary["bus"]["emulated"] == ["BCU1", "BCU2", "BCU4", "BCU5", "BCU6"]
    a, b = ref.samples.columns()[1], ext.samples.columns()[1]
    assert a.shape == b.shape and np.array_equal(a, b)


def test_garbage_frames_are_counted_and_ignored(bench, short_spec, tmp_path):
    cfg = bench.bus
    noise = can.Bus(interface="virtual", channel=cfg.channel, ignore_config=True)
    garbage = [
        can.Message(arbitration_id=0x7AB, data=b"\x01\x02\x03", is_extended_id=False),  # unknown ID
        can.Message(arbitration_id=0x201, data=b"\x00" * 3, is_extended_id=False),  # BCU2_Status, DLC 3
        can.Message(arbitration_id=0x100, data=b"\x55" * 5, is_extended_id=False),  # TrainCmd, bad CRC
        can.Message(arbitration_id=0x18FF1234, data=b"\x00" * 8, is_extended_id=True),  # foreign J1939
        can.Message(arbitration_id=0x202, is_remote_frame=True, is_extended_id=False),  # RTR
    ]

    def plan(k, emulators):
        if 30 <= k < 33:
            for m in garbage:
                noise.send(m)

    try:
        s = Session(bench, short_spec(), lockstep=True, out_dir=tmp_path, fault_plan=plan)
        summary = s.run()
    finally:
        noise.shutdown()
    assert summary["verdict"] == "pass"  # three bad frames in a row of one message do not hide the good ones
    fr = summary["bus"]["frames"]
    assert fr["unknown_ids"] == {"7AB": 3, "18FF1234x": 3}
    assert fr["remote_frames"] == 3
    assert fr["messages"]["BCU2_Status"]["wrong DLC"] == 3
    emu = summary["bus"]["emulator_frames"]
    assert emu["unknown_ids"]["7AB"] == 3
    for b in range(1, 7):  # every BCU refused the forged train command and kept running
        assert emu["bcus"][f"BCU{b}"]["messages"]["PC_TrainCmd"]["CRC error"] == 3
