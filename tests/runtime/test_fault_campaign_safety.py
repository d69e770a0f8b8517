"""Fault campaign, safety part (issue 12 items 5–8, 11): lock-step, deterministic.

Each test asserts the observed outcome — alarm, its latency in cycles, the safe state's
deceleration, what the BCUs obeyed, exit codes — and each would fail on the code before
the fix (noted per test).
"""

from __future__ import annotations

import math
import subprocess
import sys
import threading
from dataclasses import replace

import can
import numpy as np
import pytest

from hilbench.control.pack import P_FADE_START_M_S
from hilbench.paths import DEFAULT_CONFIG
from hilbench.protocol.codec import TxFrame
from hilbench.runtime.bench import load_bench
from hilbench.runtime.session import RunSpec, Session

CYCLE_S = 0.01
DECEL_TOL_M_S2 = 0.05
"""Stated tolerance: after the alarm the deceleration never drops more than this below its value at the alarm."""


@pytest.fixture(scope="module")
def bench():
    return load_bench(DEFAULT_CONFIG)


def with_bus(bench, **kw):
    return replace(bench, setup=replace(bench.setup, config=replace(bench.setup.config, **kw)))


def service(t_init=0.2, decel=1.0, blended=1.0):
    def command(t):
        return (1.0, decel, blended) if t >= t_init - 1e-9 else (0.0, 0.0, blended)

    return command


def spec(time_limit_s, v0=8.0, **kw):
    return RunSpec(
        name="campaign",
        initial_speed_m_s=v0,
        brake_initiation_time_s=0.2,
        time_limit_s=time_limit_s,
        command=service(),
        **kw,
    )


def silence_at(onset, bcu="BCU3"):
    def plan(k, emulators):
        if k == onset:
            emulators[bcu].silence()

    return plan


def columns(session):
    names, data = session.samples.columns()
    return {n: data[:, i] for i, n in enumerate(names)}


# --- item 5: the safe state never brakes less --------------------------------------------------

# onsets over a blended 8 m/s stop at 1.0 m/s² (≈ 10.8 s to standstill): build-up, steady
# electric, mid stop, just before the electric fade (10 km/h), inside the fade / pre-fill
PHASES = {"build-up": 30, "steady electric": 200, "mid stop": 500, "before fade": 650, "in fade": 750}
STOP_S = 12.0  # every session runs to standstill: a fault early in the stop is judged through its fade too


def decel_after_alarm(session, summary):
    c = columns(session)
    decel = -c["accel_m_s2"]
    alarm = summary["supervision"]["alarms"][0]
    k = alarm["cycle"]
    moving = c["speed_m_s"][k:] > 0.3  # the deceleration of a stopped train is 0
    return decel[k], decel[k:][moving]


@pytest.fixture(scope="module")
def fault_free(bench, tmp_path_factory):
    """The same stop without a fault: what the service brake delivers at every moment."""
    s = Session(bench, spec(STOP_S), lockstep=True, out_dir=tmp_path_factory.mktemp("free"))
    assert s.run()["supervision"]["alarms"] == []
    c = columns(s)
    return -c["accel_m_s2"], c["speed_m_s"]


def free_decel_at(fault_free, k, speed_m_s):
    """The fault-free stop's deceleration at the given speeds (interpolated over its braking from
    cycle ``k`` on, where its speed only falls)."""
    decel, speed = fault_free[0][k:], fault_free[1][k:]
    assert np.all(np.diff(speed) <= 0.0)
    return np.interp(speed_m_s, speed[::-1], decel[::-1])


@pytest.mark.parametrize("phase", PHASES)
def test_safe_state_never_brakes_less(bench, tmp_path, fault_free, phase):
    """The transition to the safe state never reduces the braking effort at any moment:

    * against the same stop without the fault (``fault_free``) at the same speed, until the
      train is below 0.3 m/s: the safe state brakes at least what the service brake it replaced
      would have.  Compared at the same speed, not the same time: the electric brake's fade is a
      function of speed, and a safe state that brakes harder reaches the fade earlier — compared at
      the same time it would be held against a service stop still at speed with its electric brake
      (at equal speed the remaining stopping distance is then never longer);
    * against the value at the alarm, wherever the electric brake is still available (speed
      above the BCU's fade start): only the electric fade, which every stop goes through, may
      lower the deceleration.

    Before the hand-over the five remaining BCUs dropped the electric brake at once (0.92 →
    0.54 m/s², see the ``drop`` test); with the hand-over holding only the electric brake of the
    alarm, a fault in the build-up (nothing to hold yet) braked 0.10 m/s² less than the service
    stop at 7.4 m/s (emergency air alone, 0.74 against 0.84): the service shadow fixed it.  Before
    this test ran each stop to standstill a mid-stop fault was never followed into the fade."""
    onset = PHASES[phase]
    s = Session(bench, spec(STOP_S), lockstep=True, out_dir=tmp_path, fault_plan=silence_at(onset))
    summary = s.run()
    (a,) = summary["supervision"]["alarms"]
    assert (a["node"], a["reason"], a["kind"]) == ("BCU3", "timeout", "timeout")
    assert a["cycle"] - (onset - 1) == 3  # last status in cycle onset-1; alarm 3 cycles later
    assert summary["supervision"]["safe_state_applied"]
    k = a["cycle"]
    c = columns(s)
    decel, speed = -c["accel_m_s2"][k:], c["speed_m_s"][k:]
    moving = speed > 0.3  # a stopped train decelerates 0
    assert moving.sum() > 100
    electric = moving & (speed > bench.control_p[P_FADE_START_M_S])
    if electric.any():
        assert decel[electric].min() >= decel[0] - DECEL_TOL_M_S2, (phase, decel[0], decel[electric].min())
    free = free_decel_at(fault_free, k, speed[moving])
    worst = np.argmin(decel[moving] - free)
    assert decel[moving][worst] >= free[worst] - DECEL_TOL_M_S2, (
        phase,
        speed[moving][worst],
        decel[moving][worst],
        free[worst],
    )


def test_drop_concept_brakes_less_the_check_can_fail(bench, tmp_path):
    """The old behaviour, still selectable (``safe_state_electric: drop``), fails the check above."""
    onset = PHASES["mid stop"]
    s = Session(
        with_bus(bench, safe_state_electric="drop"),
        spec(onset * CYCLE_S + 2.5),
        lockstep=True,
        out_dir=tmp_path,
        fault_plan=silence_at(onset),
    )
    summary = s.run()
    at_alarm, after = decel_after_alarm(s, summary)
    assert after.min() < at_alarm - 0.2


# --- item 6: the failed BCU's cylinder follows the EP unit's fail-safe state ---------------------


@pytest.mark.parametrize("load_case", ["AW0", "AW3"])
def test_silent_bcu_cylinder_goes_to_the_relay_fallback(bench, tmp_path, load_case):
    """Before the fix bogie 3's cylinder was held at its last value for the rest of the session."""
    onset = 200
    s = Session(
        bench,
        spec(onset * CYCLE_S + 3.0, load_case=load_case),
        lockstep=True,
        out_dir=tmp_path,
        fault_plan=silence_at(onset),
    )
    summary = s.run()
    (a,) = summary["supervision"]["alarms"]
    fs = bench.ep.fail_safe
    p_fb = fs.pressure_aw0_kpa_g if load_case == "AW0" else fs.pressure_aw3_kpa_g
    c = columns(s)
    t, bc = c["time_s"], c["bc_pressure_kpa_3"]
    t0 = a["last_valid_t_s"]
    k = a["cycle"]
    p0 = bc[k - 1]  # the last value the PC had from BCU3
    # independent closed form: dead time, then first order towards p_fb
    tau, td = fs.time_constant_s, fs.dead_time_s
    later = slice(k + 1, None)
    dt = np.maximum(t[later] - t0 - td, 0.0)
    expected = p_fb + (p0 - p_fb) * np.exp(-dt / tau)
    np.testing.assert_allclose(bc[later], expected, atol=3.0)  # kPa: air-spring (load) dynamics during the stop
    assert abs(bc[-1] - p_fb) < 3.0
    assert bc[-1] - p0 > 50.0  # it did not hold


# --- item 7: supervision aged against the PC's own schedule --------------------------------------


def test_pc_stall_is_the_pcs_overrun_not_a_bcu_timeout(bench):
    """Before the fix a 50 ms PC stall timed out every BCU at once (wall-time ageing only)."""
    from hilbench.protocol.codec import RxFrame, RxTable
    from hilbench.protocol.supervision import Supervisor

    dbc = bench.dbc
    names = [f"BCU{b}_Status" for b in range(1, 7)]
    tx = [TxFrame(dbc, n) for n in names]
    rx = [RxFrame(dbc, n, stale_after_cycles=3) for n in names]
    table = RxTable(dbc, rx)
    sup = Supervisor({f"BCU{b + 1}": [rx[b]] for b in range(6)}, cycle_ns=10_000_000)
    sup.arm(0)
    cyc = 10_000_000
    alarms = []
    # cycles 0..19 on time; the PC stalls for 5 cycles after cycle 19: cycles 20..24 start late
    # (no PC_TrainCmd went out, so no BCU answered); then on time again. BCU5 dies at cycle 40.
    for k in range(60):
        late = 20 <= k < 25
        now = k * cyc + (5 * cyc - (k - 20) * cyc if late else 0)
        if not late:
            for b in range(6):
                if not (b == 4 and k >= 40):
                    table.feed(rx[b].frame_id, tx[b].encode([1, 1, 1, 0, 0, 0, 0, k % 256]), now)
        prev_late = 20 <= k - 1 < 25
        alarms += sup.check(now, k, on_time=not late and not prev_late, lateness_ns=now - k * cyc)
    assert [(a.node, a.kind) for a in alarms] == [("BCU5", "timeout")]
    assert alarms[0].cycle == 39 + 3  # 3 on-time cycles after its last status
    assert sup.overrun_misses >= 6 and {e["kind"] for e in sup.overrun_events} == {"pc_overrun"}
    ev = sup.overrun_events[0]
    assert set(ev) == {"cycle", "message", "age_s", "lateness_s", "kind"} and ev["lateness_s"] > 0


def test_freshness_per_message_from_the_config(bench, tmp_path):
    """``bus.freshness_cycles``: BCU3_Status allowed 6 cycle times → alarm 6 cycles after its last status."""
    onset = 40
    b = with_bus(bench, freshness_cycles={"BCU3_Status": 6, "BCU3_Demand": 6})
    summary = Session(b, spec(0.8), lockstep=True, out_dir=tmp_path, fault_plan=silence_at(onset)).run()
    (a,) = summary["supervision"]["alarms"]
    assert a["cycle"] - (onset - 1) == 6
    import json

    timing = json.loads((tmp_path / "timing.json").read_text())
    assert timing["supervision"]["freshness_limits_s"]["BCU3_Status"] == pytest.approx(0.06)
    assert timing["supervision"]["events"][0]["kind"] == "timeout"


def test_check_prints_the_freshness_limits():
    out = subprocess.run([sys.executable, "-m", "hilbench", "check"], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    line = next(x for x in out.stdout.splitlines() if x.startswith("freshness"))
    assert "BCU3_Status 30 ms" in line and "BCU3_Demand 60 ms" in line


# --- item 8: E2E and spoofing -------------------------------------------------------------------


class Node:
    """Another node on the session's virtual bus, driven from the fault plan (deterministic)."""

    def __init__(self, bench):
        self.bus = can.Bus(interface="virtual", channel=bench.bus.channel, ignore_config=True)

    def send(self, fid, data):
        self.bus.send(can.Message(arbitration_id=fid, data=bytes(data), is_extended_id=False))

    def close(self):
        self.bus.shutdown()


def test_second_sender_on_a_bcu_status_is_alarmed(bench, tmp_path):
    """Before the fix a spoofer with a good counter sequence passed, the real BCU3 was refused silently."""
    onset = 40
    node = Node(bench)
    spoof = TxFrame(bench.dbc, "BCU3_Status", first_counter=9)

    def plan(k, emulators):
        if k >= onset:  # a clever spoofer: own counter sequence, the cycle echo the PC expects
            node.send(spoof.frame_id, spoof.encode([600.0, 0.0, 0.0, 0, 0, 0, 0, (k - 1) % 256]))

    try:
        summary = Session(bench, spec(0.8), lockstep=True, out_dir=tmp_path, fault_plan=plan).run()
    finally:
        node.close()
    (a,) = summary["supervision"]["alarms"]
    assert (a["node"], a["reason"], a["kind"]) == ("BCU3", "two senders on BCU3_Status", "two_senders")
    assert a["cycle"] - onset <= 3
    assert summary["supervision"]["safe_state_applied"]


def test_bad_crc_on_the_sync_id_never_steps_an_emulator(bench, tmp_path):
    """Before the fix one garbage PC_TrainCmd per cycle stepped every BCU twice per PC cycle."""
    node = Node(bench)

    def plan(k, emulators):
        node.send(0x100, b"\x55" * 5)

    try:
        s = Session(bench, spec(0.8), lockstep=True, out_dir=tmp_path, fault_plan=plan)
        summary = s.run()
    finally:
        node.close()
    assert summary["verdict"] == "pass"
    assert summary["bus"]["emulator_frames"]["cycles"] == s.cycles
    assert all(b.n == s.cycles for b in s.emulators.values())
    assert summary["bus"]["emulator_frames"]["ignored_triggers"] == {f"BCU{b}": s.cycles for b in range(1, 7)}


def test_foreign_valid_release_command_is_never_obeyed(bench, tmp_path):
    """Before the fix all BCUs kept obeying a foreign "Release" for 2.1 s."""
    onset = 60
    node = Node(bench)
    foreign = TxFrame(bench.dbc, "PC_TrainCmd", first_counter=7)

    def plan(k, emulators):
        if k >= onset:
            node.send(foreign.frame_id, foreign.encode((0.0, 0.0, 0.0, (k + 100) % 256, 0.0)))  # Release

    try:
        s = Session(bench, spec(1.5), lockstep=True, out_dir=tmp_path, fault_plan=plan)
        summary = s.run()
    finally:
        node.close()
    (a,) = summary["supervision"]["alarms"]
    assert (a["node"], a["kind"], a["cycle"]) == ("PC", "foreign_sender", onset)
    assert a["reason"].startswith("two senders on PC_TrainCmd")
    emu = summary["bus"]["emulator_frames"]
    assert emu["cycles"] == s.cycles  # no foreign frame stepped a BCU
    conflict = emu["conflicting_command_source"]
    assert set(conflict) == {f"BCU{b}" for b in range(1, 7)}
    assert all(onset <= c <= onset + 2 for c in conflict.values())
    # own safe reaction: every BCU brakes in emergency from then on, whatever the commands say
    from hilbench.control.layout import MODE_EMERGENCY, Y_MODE

    assert all(b.ctrl.y[Y_MODE] == MODE_EMERGENCY for b in s.emulators.values())
    c = columns(s)
    for b in range(1, 7):
        assert c[f"bc_target_kpa_{b}"][-1] > c[f"bc_target_kpa_{b}"][onset] + 20.0


@pytest.mark.parametrize("lost,alarm", [(2, False), (3, True)])
def test_counter_jump_up_to_max_delta_is_lost_frames(bench, tmp_path, lost, alarm):
    """Two consecutive corrupted frames are lost frames (AUTOSAR MaxDeltaCounter 3), three a timeout.
    Before the fix (max delta 1) two corrupted frames made the third unusable too: a safe-state trip."""
    onset = 40

    def plan(k, emulators):
        if k == onset:
            emulators["BCU3"].disturb("BCU3_Status", "corrupt_crc", count=lost)

    summary = Session(bench, spec(0.8), lockstep=True, out_dir=tmp_path, fault_plan=plan).run()
    st = summary["bus"]["frames"]["messages"]["BCU3_Status"]
    assert st["CRC error"] == lost
    if alarm:
        (a,) = summary["supervision"]["alarms"]
        assert (a["node"], a["reason"], a["cycle"]) == ("BCU3", "CRC error", onset - 1 + 3)
    else:
        assert summary["verdict"] == "pass"
        assert st["lost (counter jump)"] == lost


# --- item 11: live bus guarded --------------------------------------------------------------------


def test_listen_before_send_refuses_a_busy_id(monkeypatch):
    from hilbench.errors import BusInUseError
    from hilbench.transport import guard

    monkeypatch.setattr(guard, "is_live", lambda interface: True)  # the virtual bus stands in for vcan0
    stop = threading.Event()
    other = can.Bus(interface="virtual", channel="guard-test", ignore_config=True)

    def babble():
        while not stop.is_set():
            other.send(can.Message(arbitration_id=0x202, data=b"\x00" * 8, is_extended_id=False))
            stop.wait(0.005)

    t = threading.Thread(target=babble)
    t.start()
    try:
        with pytest.raises(BusInUseError, match=r"another node already sends BCU3_Status \(202\)") as e:
            guard.listen_before_send("virtual", "guard-test", {0x202: "BCU3_Status"}, window_s=0.3)
        assert e.value.exit_code == 3
        assert guard.listen_before_send("virtual", "guard-test", {0x100: "PC_TrainCmd"}, window_s=0.1) == {}
        assert guard.listen_before_send("virtual", "guard-test", {0x202: "BCU3_Status"}, window_s=0.3, force=True) == {}
    finally:
        stop.set()
        t.join()
        other.shutdown()


def hilbench(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "hilbench", *args], capture_output=True, text=True, timeout=timeout)


def test_replay_to_a_live_bus_needs_a_node_choice_and_dry_run_sends_nothing(repo_root):
    trace = repo_root / "tests" / "data" / "traces" / "trace.log"
    out = hilbench("replay", str(trace), "--to", "vcan0", "--interface", "socketcan")
    assert out.returncode == 2 and "--exclude-node NODE" in out.stderr and "--all-nodes" in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1
    out = hilbench("replay", str(trace), "--to", "vcan0", "--interface", "socketcan", "--all-nodes", "--dry-run")
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("dry run: would send ")


@pytest.mark.parametrize(
    "interface,words", [("udp_multicast", "allow_network_interface"), ("telnet", "expected a bench CAN interface")]
)
def test_bus_interface_checked(tmp_path, interface, words):
    cfg = tmp_path / "c.yaml"
    cfg.write_text(f"extends: {DEFAULT_CONFIG}\nbus:\n  interface: {interface}\n")
    out = hilbench("check", str(cfg))
    assert out.returncode == 2 and words in out.stderr, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1
    assert "Traceback" not in out.stderr


def test_network_interface_with_opt_in_is_accepted():
    from hilbench.transport.config import BusConfig

    assert BusConfig(interface="udp_multicast", allow_network_interface=True).interface == "udp_multicast"
    assert math.isfinite(BusConfig().guard_window_s)


# --- item 10: babbling node, bus load -------------------------------------------------------------


@pytest.mark.parametrize(
    "per_cycle,fid,dlc,kind", [(2, 0x7AB, 2, "babbling"), (40, 0x0F0, 8, "bus_load")]
)  # DRV_BrakeCtrl: a DBC ID
def test_babbling_node_and_bus_load_are_alarmed(bench, tmp_path, per_cycle, fid, dlc, kind):
    """Before the fix a flood showed only as ``unknown_ids`` in summary.json (no alarm)."""
    onset = 40
    node = Node(bench)

    def plan(k, emulators):
        if k >= onset:
            for _ in range(per_cycle):
                node.send(fid, b"\x00" * dlc)

    try:
        summary = Session(bench, spec(0.8), lockstep=True, out_dir=tmp_path, fault_plan=plan).run()
    finally:
        node.close()
    (a,) = summary["supervision"]["alarms"]
    assert (a["node"], a["kind"]) == ("BUS", kind)
    assert onset <= a["cycle"] <= onset + 20  # two 100 ms monitor windows at most
    assert summary["supervision"]["safe_state_applied"]
