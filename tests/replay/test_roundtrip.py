"""Bus replay: every frame reproduced in order on the virtual bus, on schedule, filtered as asked.

Timing is checked on virtual clocks only (the runtime's ``VirtualClock``, and one
that oversleeps by a fixed amount), never against the wall clock.
"""

from __future__ import annotations

import random
from collections import Counter
from pathlib import Path

import can
import cantools
import pytest

from hilbench.replay.player import ReplayOptions, ReplayStats, replay_to_bus
from hilbench.replay.selection import Selection, parse_id_rules
from hilbench.replay.traces import open_trace
from hilbench.replay.writers import write_trace
from hilbench.runtime.clock import VirtualClock

from .helpers import BENCH_DBC, CANTOOLS_DBCS, DATA, FIXTURE_SUFFIXES, THIRD_PARTY_ABSENT, or_skip, third_party_traces


def _receive_all(bus: can.BusABC) -> list[can.Message]:
    out = []
    while (msg := bus.recv(0)) is not None:
        out.append(msg)
    return out


def _replay_on_virtual(path: Path, channel: str, **options: object) -> tuple[list[can.Message], ReplayStats]:
    """Replay ``path`` with a virtual clock; the receiver sees the replay's send-time stamps."""
    with (
        can.Bus(interface="virtual", channel=channel, preserve_timestamps=True) as tx,
        can.Bus(interface="virtual", channel=channel) as rx,
    ):
        stats = replay_to_bus(open_trace(path), tx, options=ReplayOptions(**options), clock=VirtualClock())  # type: ignore[arg-type]
        return _receive_all(rx), stats


@pytest.mark.parametrize("suffix", FIXTURE_SUFFIXES)
def test_replay_reproduces_every_frame_in_order(suffix: str) -> None:
    path = DATA / f"trace{suffix}"
    reference = list(can.LogReader(path))  # python-can's reader, independent of ours
    got, stats = _replay_on_virtual(path, f"rt{suffix}", speed=2.0, send_error_frames=True)
    assert stats.sent == len(reference) == len(got)
    t0 = reference[0].timestamp
    for m, r in zip(got, reference, strict=True):
        if not r.is_error_frame:  # python-can's candump reader drops the error class bits we keep
            assert (m.arbitration_id, m.is_extended_id) == (r.arbitration_id, r.is_extended_id)
        # python-can's CSV has no FD flag; hilbench marks its > 8-byte frames as FD
        fd = r.is_fd or (".csv" in suffix and len(r.data) > 8)
        assert (m.is_remote_frame, m.is_error_frame, m.is_fd) == (r.is_remote_frame, r.is_error_frame, fd)
        assert (m.bitrate_switch, m.error_state_indicator) == (r.bitrate_switch, r.error_state_indicator)
        if r.is_remote_frame:
            assert m.dlc == r.dlc
        elif not r.is_error_frame:
            assert bytes(m.data) == bytes(r.data)
        # sent at (t_i - t_0) / speed on the replay clock (1 ns rounding)
        assert m.timestamp == pytest.approx((r.timestamp - t0) / 2.0, abs=2e-9)
    assert stats.lateness.max_ns == 0


def test_session_trace_replays_frame_for_frame(recorded_session: Path) -> None:
    """A ``hilbench run`` trace (31 000 frames of seven nodes) onto the virtual bus, at speed 100."""
    reference = list(can.LogReader(recorded_session / "trace.log"))
    got, stats = _replay_on_virtual(recorded_session / "trace.log", "rt-session", speed=100.0)
    assert stats.sent == len(reference) == len(got) > 10_000
    t0 = reference[0].timestamp
    assert [(m.arbitration_id, bytes(m.data)) for m in got] == [(r.arbitration_id, bytes(r.data)) for r in reference]
    assert [m.timestamp for m in got] == pytest.approx([(r.timestamp - t0) / 100.0 for r in reference], abs=2e-9)


def test_error_frames_are_not_sent_unless_asked() -> None:
    got, stats = _replay_on_virtual(DATA / "trace.log", "rt-err")
    n_error = sum(m.is_error_frame for m in can.LogReader(DATA / "trace.log"))
    assert n_error == 1 and stats.error_frames_not_sent == 1
    assert not any(m.is_error_frame for m in got)


class OversleepingClock(VirtualClock):
    """Every real wait wakes up ``late_ns`` after the deadline, as an OS scheduler may."""

    def __init__(self, late_ns: int) -> None:
        super().__init__()
        self.late_ns = late_ns

    def sleep_until_ns(self, t_ns: int) -> None:
        if t_ns > self.now_ns():
            super().sleep_until_ns(t_ns + self.late_ns)


class RecordingBus:
    def __init__(self, clock: VirtualClock) -> None:
        self.clock = clock
        self.sent_ns: list[int] = []

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        self.sent_ns.append(self.clock.now_ns())


def test_one_hour_trace_has_no_cumulative_drift(tmp_path: Path) -> None:
    # 1 h at 100 frames/s; every wait oversleeps by 300 µs.  Deadlines on absolute
    # times keep each frame within 300 µs; summing gaps would end 360000 x 300 µs late.
    n, period_us, late_ns = 360_000, 10_000, 300_000
    path = tmp_path / "hour.log"
    with open(path, "w") as f:
        for i in range(n):
            t_us = 1_700_000_000_000_000 + i * period_us
            f.write(f"({t_us // 10**6}.{t_us % 10**6:06d}) can0 100#{i % 256:02X}\n")
    clock = OversleepingClock(late_ns)
    bus = RecordingBus(clock)
    stats = replay_to_bus(open_trace(path), bus, clock=clock)  # type: ignore[arg-type]
    assert stats.sent == n
    # frame i is due at i x 10 ms, up to the float resolution of epoch seconds
    # (half an ulp of 1.7e9 s is 119 ns); frame 0 is due at the start (no wait)
    lateness = [sent - i * period_us * 1000 for i, sent in enumerate(bus.sent_ns)]
    assert lateness[0] == 0
    assert all(abs(x - late_ns) <= 240 for x in lateness[1:])
    assert abs(stats.lateness.percentile_ns(0.5) - late_ns) <= 1000  # histogram bins are 1 µs


def test_speed_window_and_loops_follow_the_trace_times(tmp_path: Path) -> None:
    # frames at 0, 0.1, ..., 0.9 s; play 0.25..0.75 s twice at speed 4
    path = tmp_path / "ten.log"
    path.write_text("".join(f"(100.{k}00000) can0 {0x100 + k:03X}#{k:02X}\n" for k in range(10)))
    clock = VirtualClock()
    bus = RecordingBus(clock)
    stats = replay_to_bus(
        open_trace(path),
        bus,
        selection=Selection(start_s=0.25, stop_s=0.75),  # type: ignore[arg-type]
        options=ReplayOptions(speed=4.0, loops=2),
        clock=clock,
    )
    selected = [0.3, 0.4, 0.5, 0.6, 0.7]
    t0 = 100.25  # first frame of the file + start offset
    period = (0.7 - 0.25) + 0.1  # last selected frame - t0, plus the mean spacing 0.1 s
    expected = [round((k * period + t - (t0 - 100.0)) / 4.0 * 1e9) for k in range(2) for t in selected]
    assert bus.sent_ns == pytest.approx(expected, abs=2)
    assert stats.sent == 10 and stats.loops_done == 2


def test_id_rules_and_channel_filter(tmp_path: Path) -> None:
    ids = [0x100, 0x150, 0x1FF, 0x200, 0x7E8, 0x7EF, 0x18DAF110]
    frames = [(1.0 + i / 100, aid, aid > 0x7FF, 0x20, bytes([i]), 1, "can0", 0) for i, aid in enumerate(ids)]
    path = tmp_path / "ids.log"
    write_trace(path, frames)
    rules = parse_id_rules("0x100-0x1FF, 0x7E0/0x7F0")
    excl = parse_id_rules("0x150")
    clock = VirtualClock()
    with can.Bus(interface="virtual", channel="ids") as tx, can.Bus(interface="virtual", channel="ids") as rx:
        replay_to_bus(open_trace(path), tx, selection=Selection(include=rules, exclude=excl), clock=clock)
        assert [m.arbitration_id for m in _receive_all(rx)] == [0x100, 0x1FF, 0x7E8, 0x7EF]
        with pytest.raises(Exception, match="nothing to send: all 7 frames removed"):
            replay_to_bus(open_trace(path), tx, selection=Selection(channels=frozenset({"can1"})), clock=clock)


def _all_message_trace(db: cantools.database.can.Database, path: Path, cycles: int = 3) -> list[tuple[int, bool]]:
    rng = random.Random(7)
    frames, sent = [], []
    t = 1000.0
    for _ in range(cycles):
        for m in db.messages:
            t += 0.001
            data = bytes(rng.randrange(256) for _ in range(m.length))
            frames.append(
                (t, m.frame_id, m.is_extended_frame, 0x20 | (1 if m.is_fd else 0), data, len(data), "can0", 0)
            )
            sent.append((m.frame_id, m.is_extended_frame))
    write_trace(path, frames)
    return sent


@pytest.mark.parametrize(
    ("dbc", "node", "keep_shared"),
    [
        (BENCH_DBC, "BCU3", False),
        (BENCH_DBC, "BCU3", True),
        (BENCH_DBC, "PC", False),
        (CANTOOLS_DBCS / "abs.dbc", "ABS", False),
    ],
    ids=["bench-BCU3", "bench-BCU3-keep-shared", "bench-PC", "abs-ABS"],
)
def test_exclude_node_removes_exactly_that_nodes_frames(
    cli, tmp_path: Path, dbc: Path, node: str, keep_shared: bool
) -> None:
    if not dbc.is_file():
        pytest.skip(THIRD_PARTY_ABSENT)
    db = cantools.database.load_file(dbc)
    all_ids = _all_message_trace(db, tmp_path / "all.log")
    own = {
        (m.frame_id, m.is_extended_frame)
        for m in db.messages
        if node in m.senders and not (keep_shared and set(m.senders) != {node})
    }
    assert own and len(own) < len(db.messages)
    channel = f"excl-{node}-{keep_shared}"
    with can.Bus(interface="virtual", channel=channel) as rx:
        rc, out, err = cli(
            "replay",
            tmp_path / "all.log",
            "--to",
            channel,
            "--speed",
            "1e6",
            "--dbc",
            dbc,
            "--exclude-node",
            node,
            *(["--keep-shared"] if keep_shared else []),
        )
        got = Counter((m.arbitration_id, m.is_extended_id) for m in _receive_all(rx))
    assert rc == 0, err
    assert got == Counter(i for i in all_ids if i not in own)
    n_own = sum(1 for i in all_ids if i in own)
    assert f"{n_own} sent by {node} (--exclude-node)" in out


@pytest.mark.parametrize("path", or_skip(third_party_traces()), ids=lambda p: p.name)
def test_third_party_trace_replays_onto_the_virtual_bus(cli, path: Path) -> None:
    reference = list(can.LogReader(path))
    channel = f"tp-{path.name}"
    with can.Bus(interface="virtual", channel=channel) as rx:
        rc, out, err = cli("replay", path, "--to", channel, "--speed", "1e9", "--error-frames")
        got = _receive_all(rx)
    assert rc == 0, err
    assert len(got) == len(reference)
    assert [(m.arbitration_id, m.is_error_frame, m.is_remote_frame) for m in got] == [
        (r.arbitration_id, r.is_error_frame, r.is_remote_frame) for r in reference
    ]
    assert f"{len(reference)} frames sent" in out and "lateness: p50" in out
