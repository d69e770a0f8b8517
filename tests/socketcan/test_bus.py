"""python-can's socketcan interface, opened through hilbench's transport, on a real kernel bus."""

from __future__ import annotations

import random

import can
import pytest

from hilbench.errors import TransportError
from hilbench.transport.bus import frame_filters, open_bus
from hilbench.transport.config import BusConfig

from .conftest import OpenVcan
from .peers import PROBE_ID, frame_key, recv_n

pytestmark = pytest.mark.socketcan


def mixed_frames(seed: int, n: int) -> list[can.Message]:
    """Standard and extended IDs, every DLC 0..8, a few remote frames; no probe ID."""
    rng = random.Random(seed)
    out = []
    for i in range(n):
        ext = i % 3 == 0
        ident = rng.randrange(0x800, 0x2000_0000) if ext else rng.choice([x for x in range(0x7FF) if x != PROBE_ID])
        dlc = i % 9
        if i % 17 == 5:
            out.append(can.Message(arbitration_id=ident, is_extended_id=ext, is_remote_frame=True, dlc=dlc))
        else:
            out.append(can.Message(arbitration_id=ident, is_extended_id=ext, data=rng.randbytes(dlc)))
    return out


def test_frames_cross_the_kernel_bus_unchanged_and_in_order(open_vcan: OpenVcan) -> None:
    tx, rx = open_vcan(), open_vcan()
    sent = mixed_frames(seed=1, n=120)
    for m in sent:
        tx.send(m)
    got = recv_n(rx, len(sent))
    assert [frame_key(m) for m in got] == [frame_key(m) for m in sent]
    assert all(m.channel == "vcan0" and not m.is_error_frame for m in got)
    # kernel receive timestamps: non-decreasing in arrival order
    assert all(b.timestamp >= a.timestamp for a, b in zip(got, got[1:]))
    assert tx.recv(timeout=0.2) is None  # the sender does not hear itself by default


def test_own_messages_are_echoed_only_when_asked(open_vcan: OpenVcan) -> None:
    tx = open_vcan(receive_own_messages=True)
    msg = can.Message(arbitration_id=0x321, data=b"\x01\x02", is_extended_id=False)
    tx.send(msg)
    (echo,) = recv_n(tx, 1)
    assert frame_key(echo) == frame_key(msg)


def test_kernel_side_filters_pass_exactly_the_configured_ids(open_vcan: OpenVcan) -> None:
    wanted = [0x200, 0x2A5]
    rx = open_vcan(can_filters=frame_filters(wanted))
    tx = open_vcan()
    ids = [0x201, 0x200, 0x5FF, 0x2A5, 0x2A4, 0x200]
    for i in ids:
        tx.send(can.Message(arbitration_id=i, data=bytes([i & 0xFF]), is_extended_id=False))
    # an extended frame with a wanted ID value must not pass a standard-ID filter
    tx.send(can.Message(arbitration_id=0x200, data=b"x", is_extended_id=True))
    got = recv_n(rx, 3)
    assert [(m.arbitration_id, m.is_extended_id) for m in got] == [(0x200, False), (0x2A5, False), (0x200, False)]
    assert rx.recv(timeout=0.5) is None


def test_missing_channel_is_one_transport_error_line() -> None:
    with pytest.raises(TransportError) as err:
        open_bus(BusConfig(interface="socketcan", channel="vcan9"))
    text = str(err.value)
    assert "\n" not in text
    assert text.startswith("cannot open CAN channel 'vcan9' with interface 'socketcan'")
