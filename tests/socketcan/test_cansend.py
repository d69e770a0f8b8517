"""``cansend`` (can-utils) injects valid, malformed and foreign frames; hilbench counts and survives them.

Frames of one protected message (PC_TrainCmd: counter + CRC-8) are built by hilbench's
encoder, then damaged by hand (CRC byte flipped, truncated, repeated counter) and sent by
cansend together with foreign traffic (unknown standard/extended IDs, a remote frame).
hilbench's receive table must put each one in the right counter and keep decoding the
valid frames that follow.
"""

from __future__ import annotations

import can
import pytest

from hilbench.paths import DEFAULT_DBC
from hilbench.protocol.codec import RxFrame, RxTable, TxFrame
from hilbench.protocol.dbc import load_bench_dbc

from .conftest import CHANNEL, OpenVcan
from .peers import cansend, frame_key, recv_n

pytestmark = pytest.mark.socketcan

NAME = "PC_TrainCmd"


def test_cansend_frames_arrive_exactly_as_written(open_vcan: OpenVcan, can_utils: None) -> None:
    rx = open_vcan()
    frames = [
        can.Message(arbitration_id=0x123, data=bytes.fromhex("DEADBEEF"), is_extended_id=False),
        can.Message(arbitration_id=0x000, data=b"", is_extended_id=False),
        can.Message(arbitration_id=0x1F334455, data=bytes(range(8)), is_extended_id=True),
        can.Message(arbitration_id=0x5A1, is_remote_frame=True, dlc=3, is_extended_id=False),
    ]
    for m in frames:
        cansend(CHANNEL, m)
    assert [frame_key(m) for m in recv_n(rx, len(frames))] == [frame_key(m) for m in frames]


def test_malformed_and_foreign_frames_are_counted_and_survived(open_vcan: OpenVcan, can_utils: None) -> None:
    dbc = load_bench_dbc(DEFAULT_DBC)
    tx = TxFrame(dbc, NAME)
    info = tx.info
    values = [lo for lo in info.minimum]

    def valid() -> bytes:
        return bytes(tx.encode(values))

    good1 = valid()  # counter 0
    bad_crc = bytearray(valid())  # counter 1, CRC inverted
    bad_crc[0] ^= 0xFF
    good2 = valid()  # counter 2
    plan: list[tuple[can.Message, str]] = [
        (can.Message(arbitration_id=info.frame_id, data=good1, is_extended_id=False), "usable"),
        (can.Message(arbitration_id=0x7AB, data=b"\x01\x02", is_extended_id=False), "unknown"),
        (can.Message(arbitration_id=info.frame_id, data=bytes(bad_crc), is_extended_id=False), "CRC error"),
        (can.Message(arbitration_id=info.frame_id, data=good2[:3], is_extended_id=False), "wrong DLC"),
        (can.Message(arbitration_id=0x0ABCDEF0, data=b"\xff" * 8, is_extended_id=True), "unknown"),
        (can.Message(arbitration_id=info.frame_id, is_remote_frame=True, dlc=info.dlc, is_extended_id=False), "remote"),
        (can.Message(arbitration_id=info.frame_id, data=good1, is_extended_id=False), "counter frozen"),
        (can.Message(arbitration_id=info.frame_id, data=good2, is_extended_id=False), "counter skipped"),
        (can.Message(arbitration_id=info.frame_id, data=valid(), is_extended_id=False), "usable"),  # counter 3
    ]
    rx = open_vcan()
    for m, _ in plan:
        cansend(CHANNEL, m)
    got = recv_n(rx, len(plan))
    assert [frame_key(m) for m in got] == [frame_key(m) for m, _ in plan]

    receiver = RxFrame(dbc, NAME)
    table = RxTable(dbc, [receiver])
    outcome = []
    for m in got:
        unknown, remote = sum(table.unknown_ids.values()), table.remote_frames
        r = table.feed(
            m.arbitration_id,
            m.data,
            int(m.timestamp * 1e9),
            extended=m.is_extended_id,
            remote=m.is_remote_frame,
            error=m.is_error_frame,
        )
        if r is not None:
            outcome.append("usable")
        elif sum(table.unknown_ids.values()) > unknown:
            outcome.append("unknown")
        elif table.remote_frames > remote:
            outcome.append("remote")
        else:
            outcome.append(receiver.last_fault)
    assert outcome == [e for _, e in plan]
    assert (receiver.frames, receiver.usable) == (6, 2)
    assert table.stats()["unknown_ids"] == {"7AB": 1, "0ABCDEF0x": 1}
    assert receiver.values[0] == pytest.approx(info.minimum[0])  # still decoding after the garbage
