"""``candump -L`` (can-utils) as an independent recorder of what hilbench and python-can put on vcan0.

The same frames are recorded twice: by candump, and by hilbench's own
:class:`~hilbench.runtime.recorder.TraceRecorder` (the project's candump formatter) fed
from a python-can receiver.  Both files are read back with python-can's log reader and must
agree frame for frame; both sockets see the kernel's one receive timestamp per frame.
"""

from __future__ import annotations

from pathlib import Path

import can
import pytest

from hilbench.runtime.recorder import TraceRecorder

from .conftest import CHANNEL, OpenVcan
from .peers import Candump, frame_key, recv_n
from .test_bus import mixed_frames

pytestmark = pytest.mark.socketcan

CHUNK = 50
TIMESTAMP_TOL_S = 2e-6  # candump prints µs (truncated), python-can's writer rounds to µs


def test_candump_recording_matches_hilbench_trace_frame_for_frame(
    open_vcan: OpenVcan, can_utils: None, tmp_path: Path
) -> None:
    tx, rx = open_vcan(), open_vcan()
    sent = mixed_frames(seed=7, n=300)
    ours = TraceRecorder(tmp_path / "hilbench.log", "log", channel=CHANNEL)
    with Candump(tx, CHANNEL, tmp_path / "candump.log") as dump:
        for k in range(0, len(sent), CHUNK):  # chunks: no socket receive buffer overflows
            for m in sent[k : k + CHUNK]:
                tx.send(m)
            for m in recv_n(rx, len(sent[k : k + CHUNK]), drop_probes=True):  # rx hears the probes too
                ours.on_message_received(m)
        dump_frames = dump.stop()
    ours.stop()
    trace = list(can.LogReader(tmp_path / "hilbench.log"))

    assert len(dump_frames) == len(sent)
    assert [frame_key(m) for m in dump_frames] == [frame_key(m) for m in sent]
    assert [frame_key(m) for m in trace] == [frame_key(m) for m in dump_frames]
    assert all(m.channel == CHANNEL for m in dump_frames + trace)
    worst = max(abs(a.timestamp - b.timestamp) for a, b in zip(trace, dump_frames))
    assert worst <= TIMESTAMP_TOL_S, f"candump and hilbench timestamps differ by up to {worst * 1e6:.1f} µs"


def test_hilbench_trace_keeps_the_dlc_of_remote_frames(open_vcan: OpenVcan, can_utils: None, tmp_path: Path) -> None:
    tx, rx = open_vcan(), open_vcan()
    rtr = [can.Message(arbitration_id=0x1C0 + n, is_extended_id=False, is_remote_frame=True, dlc=n) for n in range(9)]
    ours = TraceRecorder(tmp_path / "hilbench.log", "log", channel=CHANNEL)
    with Candump(tx, CHANNEL, tmp_path / "candump.log") as dump:
        for m in rtr:
            tx.send(m)
        for m in recv_n(rx, len(rtr), drop_probes=True):
            ours.on_message_received(m)
        dump_frames = dump.stop()
    ours.stop()
    assert [frame_key(m) for m in dump_frames] == [frame_key(m) for m in rtr]  # candump keeps them
    assert [frame_key(m) for m in can.LogReader(tmp_path / "hilbench.log")] == [frame_key(m) for m in rtr]
