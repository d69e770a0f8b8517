"""The bench over real SocketCAN: ``hilbench emulate`` processes + ``hilbench run --lockstep``.

One rig of emulator processes serves two sessions: BCU4 in a process of its own (the second
session kills it), BCU1-3, 5 and 6 in another (``hilbench emulate --in-process``), the PC in a
third.  The first is the EP compound stop
(from 15 km/h) while ``candump -L`` records vcan0 and ``cansend`` injects foreign and
malformed frames mid-session; it must give the same result as the in-process session on
python-can's virtual bus (within 1 %), candump's recording must match hilbench's own trace
frame for frame, and the injected frames must be counted without harm.  In the second,
BCU4's process is killed mid-session: supervision must alarm within 3 cycle times and
the PC must command the safe state (emergency) on the wire.
"""

from __future__ import annotations

import json
import shutil
import subprocess
from collections import defaultdict
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import can
import cantools
import numpy as np
import pytest
import yaml

from hilbench.paths import DEFAULT_DBC
from hilbench.protocol.dbc import load_bench_dbc
from hilbench.protocol.e2e import frame_crc
from hilbench.transport.bus import open_bus
from hilbench.transport.config import BusConfig

from .conftest import CHANNEL
from .peers import Candump, cansend, require_can_utils, wire_key
from .session_rig import (
    SESSION_TIMEOUT_S,
    Emulators,
    SessionProc,
    SessionResult,
    host_reference,
    reference_session,
    vcan_bus,
    write_bus_config,
    write_scenario,
)

pytestmark = [pytest.mark.socketcan, pytest.mark.slow]

TRAIN_CMD = cantools.database.load_file(DEFAULT_DBC).get_message_by_name("PC_TrainCmd")  # the PC's cycle trigger

INJECT_AFTER_CYCLES = 150
KILL_AFTER_CYCLES = 150
AFTER_ALARM_CYCLES = 30  # the kill session is interrupted (Ctrl-C) this many cycles after the safe state
KILLED_BCU = 4
MODE_EMERGENCY = 2  # DBC: VAL_ 256 Mode ... 2 "Emergency"
REL_TOL = 0.01


def _injected() -> list[tuple[can.Message, str]]:
    """Frames cansend puts on the bus mid-session, with what hilbench must count them as."""
    status3 = cantools.database.load_file(DEFAULT_DBC).get_message_by_name("BCU3_Status")
    good_len = bytes(status3.length)
    payload = bytearray(status3.length)
    payload[0] = frame_crc(load_bench_dbc(DEFAULT_DBC).message("BCU3_Status").data_id, payload) ^ 0xFF
    bad_crc = bytes(payload)  # the CRC byte inverted
    return [
        (can.Message(arbitration_id=0x7AB, data=b"\xde\xad", is_extended_id=False), "unknown 7AB"),
        (can.Message(arbitration_id=0x1ABCDEF0, data=b"\x01" * 8, is_extended_id=True), "unknown 1ABCDEF0x"),
        (can.Message(arbitration_id=status3.frame_id, data=good_len[:3], is_extended_id=False), "wrong DLC"),
        (can.Message(arbitration_id=status3.frame_id, data=bad_crc, is_extended_id=False), "CRC error"),
        (
            can.Message(
                arbitration_id=status3.frame_id, is_remote_frame=True, dlc=status3.length, is_extended_id=False
            ),
            "remote",
        ),
    ]


@dataclass
class Rig:
    dir: Path
    scenario: Path
    vehicle: Path
    emulators: Emulators


@pytest.fixture(scope="module")
def workdir(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, Path]:
    d = tmp_path_factory.mktemp("vcan_bench")
    scenario = write_scenario(d)
    return d, scenario, Path(yaml.safe_load(scenario.read_text())["config"])


@pytest.fixture(scope="module")
def reference(workdir: tuple[Path, Path, Path]) -> dict[str, Any]:
    """The same scenario and vehicle on python-can's in-process virtual bus, emulators in process.

    Lock-step on the virtual bus is deterministic, so scripts/test runs it on the host before
    the VM boots (``HILBENCH_TIER_REFERENCE``; taken only when made by these sources): under
    tcg it cost 159 s of the tier.  Here a 0.2 s session then only loads every kernel into
    this process, which the forked emulator and session processes inherit.  Without a host
    reference the whole session runs here."""
    d, _, _ = workdir
    out = host_reference()
    if out is None:
        out = reference_session(d)
    else:
        print(f"\nreference session from the host: {out}")
        reference_session(d, name="kernels", time_limit_s=0.2, brake_initiation_time_s=0.1)  # 20 cycles
    return {"summary": SessionResult(out, 0, "").summary, "signals": _signals(out)}


@pytest.fixture(scope="module")
def rig(workdir: tuple[Path, Path, Path], reference: dict[str, Any]) -> Iterator[Rig]:
    require_can_utils()
    d, scenario, vehicle = workdir
    emus = Emulators(write_bus_config(d, "emulators", vehicle, **vcan_bus(60.0)), d, alone=(KILLED_BCU,))
    try:
        print(
            f"\nemulator processes (BCU{'+'.join(''.join(map(str, g)) for g in emus.procs)}) ready after "
            f"{emus.wait_ready():.1f} s"
        )
        yield Rig(d, scenario, vehicle, emus)
    finally:
        emus.stop()


@dataclass
class Recorded:
    session: SessionResult
    candump: list[can.Message]


@pytest.fixture(scope="module")
def vcan_session(rig: Rig) -> Recorded:
    config = write_bus_config(rig.dir, "session", rig.vehicle, **vcan_bus(60.0))
    probe_bus = open_bus(BusConfig(interface="socketcan", channel=CHANNEL))
    try:
        with Candump(probe_bus, CHANNEL, rig.dir / "candump.log") as dump:
            run = SessionProc(config, rig.scenario, rig.dir / "session")
            run.wait_until(
                f"{INJECT_AFTER_CYCLES} cycles",
                lambda: len(run.trace_frames(TRAIN_CMD.frame_id)) >= INJECT_AFTER_CYCLES,
            )
            for msg, _ in _injected():
                cansend(CHANNEL, msg)
            result = run.wait()
            frames = dump.stop()
    finally:
        probe_bus.shutdown()
    assert result.returncode == 0, result.output[-2000:]
    print(f"\nvcan0 session: {result.output.strip()}")
    return Recorded(result, frames)


def _signals(out: Path) -> np.ndarray:
    return np.genfromtxt(out / "signals.csv", delimiter=",", names=True)


FLOOD_ID = 0x7AB  # not in the DBC
FLOOD_FRAMES = 6000  # cangen -n: bursts of 10 frames every 1 ms (~10k frames/s, 2.7x the bitrate's load)
FLOOD_AFTER_CYCLES = 50
FLOOD_SESSION_S = 2.5  # simulated: 250 cycles


def test_a_babbling_node_is_alarmed_and_the_real_time_session_survives_it(
    workdir: tuple[Path, Path, Path], reference: dict[str, Any]
) -> None:
    """Issue 12 item 10.  A real-time session (six BCUs emulated in the session's process, on
    vcan0) while ``cangen`` floods vcan0 with a foreign ID mid-session.  Runs before the rig's
    emulator processes start (they would answer this session's PC too).  Asserted: the PC's
    socket never saw a flood frame (kernel filter), the monitor counted cangen's frames from
    the interface counters and raised the bus alarm (load or unknown-ID rate), no BCU alarm,
    and the session folder is complete.  The loop's timing is printed, never asserted (in the
    tcg VM a 10 ms cycle cannot be kept anyway; supervision counts those as PC overruns)."""
    require_can_utils()
    if shutil.which("cangen") is None:
        pytest.fail("cangen not found: install the Debian package can-utils", pytrace=False)
    d, _, vehicle = workdir
    scenario = write_scenario(d, time_limit_s=FLOOD_SESSION_S, name="flood_scenario")
    # the tcg VM runs the loop 15-50x slower than the host (every cycle overruns, the emulator
    # thread answers several cycles late): freshness and echo limits sized for that, so that an
    # alarm here can only come from the flood
    config = write_bus_config(
        d, "flood", vehicle, interface="socketcan", channel=CHANNEL, stale_after_cycles=30, max_echo_lag_cycles=50
    )
    run = SessionProc(config, scenario, d / "flood_session", lockstep=False)
    run.wait_until(
        f"{FLOOD_AFTER_CYCLES} cycles", lambda: len(run.trace_frames(TRAIN_CMD.frame_id)) >= FLOOD_AFTER_CYCLES
    )
    # -p 10: poll and retry on ENOBUFS (no frame silently dropped); -D i: 8 bytes, incrementing
    flood = subprocess.run(
        ["cangen", CHANNEL, "-I", f"{FLOOD_ID:03X}", "-L", "8", "-D", "i", "-g", "1", "-c", "10", "-p", "10"]
        + ["-n", str(FLOOD_FRAMES)],
        capture_output=True,
        text=True,
        timeout=SESSION_TIMEOUT_S,
    )
    assert flood.returncode == 0, flood.stderr
    result = run.wait()
    s = result.summary
    timing = json.loads((result.out / "timing.json").read_text())
    mon = timing["bus_monitor"]
    print(
        f"\nflood session: {timing['cycles']} cycles, {timing['overruns']} overruns, PC overrun misses "
        f"{s['supervision']['pc_overrun_misses']}, lateness p99 {timing['lateness_us'].get('p99', 0):.0f} us, "
        f"PC CPU/cycle p99 {timing['pc_cpu_per_cycle_us'].get('p99', 0):.0f} us, peak load "
        f"{mon['peak_load']:.2f}, peak unknown {mon['peak_unknown_frames_per_s']:.0f}/s, "
        f"kernel-filtered {mon['kernel_filtered_frames']} of {FLOOD_FRAMES}; alarms "
        f"{[a['reason'] for a in s['supervision']['alarms']]}"
    )
    assert s["session"] == "realtime" and s["bus"]["emulated"] == [f"BCU{i}" for i in range(1, 7)]
    alarms = s["supervision"]["alarms"]
    assert [a["node"] for a in alarms] == ["BUS"], alarms  # no BCU alarm: the flood is the bus's
    assert alarms[0]["kind"] in ("bus_load", "babbling"), alarms[0]
    assert alarms[0]["cycle"] >= FLOOD_AFTER_CYCLES  # not before the flood
    assert s["verdict"].startswith("fault: BUS") and s["supervision"]["safe_state_applied"]
    assert result.returncode == 4, result.output[-2000:]  # SessionFault: a fault, not an error or a signal
    # none of the flood reached Python (kernel filter); every flood frame counted from the
    # interface counters (a known frame in flight at the last window end at most: one cycle's)
    assert s["bus"]["frames"]["unknown_ids"] == {}
    assert abs(mon["kernel_filtered_frames"] - FLOOD_FRAMES) <= 40
    # the folder is complete: one signals row per cycle, the whole trace readable
    assert s["complete"] and not s["interrupted"] and s["error"] is None
    assert len(_signals(result.out)) == timing["cycles"]
    trace = list(can.LogReader(result.out / "trace.log"))
    assert len(trace) == s["trace_frames"] and not any(m.arbitration_id == FLOOD_ID for m in trace)


def test_vcan_session_equals_the_virtual_bus_session_within_1_percent(
    vcan_session: Recorded, reference: dict[str, Any]
) -> None:
    """Stopping result and speed/distance profiles within 1 %.  Not bit for bit: across
    processes on an SMP kernel, frames of different sockets are not strictly ordered, so now
    and then the blending master works with an exchange one cycle older (a few kPa on one
    bogie for a while)."""
    s, r = vcan_session.session.summary, reference["summary"]
    assert s["verdict"] == "pass" and s["session"] == "lockstep"
    assert (s["bus"]["interface"], s["bus"]["channel"], s["bus"]["emulated"]) == ("socketcan", "vcan0", [])
    assert r["bus"]["interface"] == "virtual" and len(r["bus"]["emulated"]) == 6
    assert s["initial_speed_m_s"] == r["initial_speed_m_s"]
    for key in ("stopping_distance_m", "stopping_time_s", "mean_deceleration_m_s2"):
        assert s[key] == pytest.approx(r[key], rel=REL_TOL), key
    a, b = _signals(vcan_session.session.out), reference["signals"]
    n = min(len(a), len(b))
    assert abs(len(a) - len(b)) <= REL_TOL * len(b)
    assert np.max(np.abs(a["speed_m_s"][:n] - b["speed_m_s"][:n])) <= REL_TOL * r["initial_speed_m_s"]
    assert np.max(np.abs(a["distance_m"][:n] - b["distance_m"][:n])) <= REL_TOL * r["stopping_distance_m"]


def _by_id(frames: list[can.Message]) -> dict[tuple[int, bool], list[tuple[object, ...]]]:
    seqs: dict[tuple[int, bool], list[tuple[object, ...]]] = defaultdict(list)
    for m in frames:
        seqs[(m.arbitration_id, m.is_extended_id)].append(wire_key(m))
    return dict(seqs)


def test_candump_records_the_session_frame_for_frame(vcan_session: Recorded) -> None:
    """Every frame of hilbench's own trace is in candump's recording and vice versa, in the
    same order per frame ID (across IDs, the PC logs its sends before what it then drains)."""
    trace = list(can.LogReader(vcan_session.session.out / "trace.log"))
    # the PC's socket has kernel filters on the session's IDs (issue 12 item 10): the injected
    # frames with IDs outside the DBC are on the bus (candump) but not in the session's trace
    foreign = {(0x7AB, False), (0x1ABCDEF0, True)}
    dumped = [m for m in vcan_session.candump if (m.arbitration_id, m.is_extended_id) not in foreign]
    assert len(vcan_session.candump) - len(dumped) == 2
    assert len(trace) == vcan_session.session.summary["trace_frames"]
    assert len(dumped) == len(trace), f"candump has {len(dumped)} frames, the trace {len(trace)}"
    assert _by_id(dumped) == _by_id(trace)


def test_injected_frames_are_counted_and_the_session_survives(vcan_session: Recorded) -> None:
    s = vcan_session.session.summary
    frames = s["bus"]["frames"]
    assert frames["unknown_ids"] == {}  # dropped by the kernel filter of the PC's socket (item 10)
    assert frames["remote_frames"] == 1
    status3 = frames["messages"]["BCU3_Status"]
    assert (status3.get("wrong DLC"), status3.get("CRC error")) == (1, 1)
    assert status3["frames"] - status3["usable"] == 2
    assert s["supervision"]["alarms"] == [] and s["verdict"] == "pass" and s["complete"]
    injected = {wire_key(m) for m, _ in _injected()}
    assert injected <= {wire_key(m) for m in vcan_session.candump}  # they really were on the bus


def test_killing_an_emulator_raises_the_alarm_and_the_safe_state(rig: Rig, vcan_session: Recorded) -> None:
    """Runs after the first session (same emulator processes); kills BCU4's mid-session."""
    timeout_s = 3.0  # lock-step wait for a BCU's answer: the dead one costs this per cycle until the alarm
    config = write_bus_config(rig.dir, "kill", rig.vehicle, **vcan_bus(timeout_s))
    run = SessionProc(config, rig.scenario, rig.dir / "kill_session")
    run.wait_until(
        f"{KILL_AFTER_CYCLES} cycles", lambda: len(run.trace_frames(TRAIN_CMD.frame_id)) >= KILL_AFTER_CYCLES
    )
    rig.emulators.kill(KILLED_BCU)

    def modes() -> list[int]:
        return [TRAIN_CMD.decode(d, decode_choices=False)["Mode"] for d in run.trace_frames(TRAIN_CMD.frame_id)]

    run.wait_until("the safe state", lambda: modes().count(MODE_EMERGENCY) >= AFTER_ALARM_CYCLES)
    run.interrupt()  # Ctrl-C: the session ends cleanly, its folder complete
    result = run.wait()
    s = result.summary
    alarms = s["supervision"]["alarms"]
    assert alarms, f"no supervision alarm: {s['verdict']}"
    first = alarms[0]
    assert first["node"] == f"BCU{KILLED_BCU}" and first["reason"] == "timeout", first
    cycle_s = BusConfig().cycle_s
    assert first["t_s"] - first["last_valid_t_s"] <= 3 * cycle_s + 1e-9
    assert s["supervision"]["safe_state_applied"] and s["supervision"]["safe_state"] == "emergency"
    assert s["verdict"].startswith(f"fault: BCU{KILLED_BCU}") and result.returncode != 0
    assert s["interrupted"] and not s["complete"]
    # on the wire (python-can reading the trace back): every PC_TrainCmd after the alarm is emergency
    sent = [
        TRAIN_CMD.decode(m.data, decode_choices=False)["Mode"]
        for m in can.LogReader(result.out / "trace.log")
        if m.arbitration_id == TRAIN_CMD.frame_id
    ]
    after = sent[first["cycle"] + 1 :]
    assert len(after) >= AFTER_ALARM_CYCLES - 1 and set(after) == {MODE_EMERGENCY}
    assert MODE_EMERGENCY not in sent[:KILL_AFTER_CYCLES]  # a service stop until the kill
