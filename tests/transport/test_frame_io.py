"""FrameIO's virtual-bus path against python-can's own ``VirtualBus.send``/``recv`` (issue 12 item 9).

A peer bus on the same channel must not be able to tell the fast path from python-can's:
the same messages (ID, data, DLC, flags, channel, direction, time of sending), each
receiver with its own data copy, own messages only with ``receive_own_messages``; a drain
returns what a ``recv(0)`` loop returns, in order.  The generic path (every other
interface) goes through ``bus.send``/``bus.recv``.
"""

from __future__ import annotations

import itertools
import time

import can
import pytest
from can.interfaces.virtual import VirtualBus

from hilbench.transport.frame_io import FrameIO

_names = itertools.count()

FIELDS = (
    "arbitration_id",
    "is_extended_id",
    "is_remote_frame",
    "is_error_frame",
    "is_fd",
    "bitrate_switch",
    "error_state_indicator",
    "dlc",
    "channel",
    "is_rx",
)


@pytest.fixture
def buses():
    ch = f"frame-io-{next(_names)}"
    opened: list[can.BusABC] = []

    def open_(**kw: object) -> can.BusABC:
        b = can.Bus(interface="virtual", channel=ch, ignore_config=True, **kw)
        opened.append(b)
        return b

    yield open_
    for b in opened:
        b.shutdown()


def recv_all(bus: can.BusABC) -> list[can.Message]:
    out = []
    while (m := bus.recv(0.0)) is not None:
        out.append(m)
    return out


def key(m: can.Message) -> tuple[object, ...]:
    return (*(getattr(m, f) for f in FIELDS), bytes(m.data))


def test_fast_path_is_taken_on_the_virtual_bus_only(buses):
    assert FrameIO(buses()).fast

    class Wrapped(VirtualBus):  # any other bus class: the generic path
        pass

    w = Wrapped(channel="frame-io-wrapped")
    try:
        assert not FrameIO(w).fast
    finally:
        w.shutdown()


def test_send_delivers_what_virtualbus_send_delivers(buses):
    sender, peer_a, peer_b = buses(), buses(), buses()
    io = FrameIO(sender, channel="ignored on the fast path")
    payloads = [bytearray([1, 2, 3]), bytearray(range(8)), bytearray()]
    for i, data in enumerate(payloads):
        sender.send(can.Message(arbitration_id=0x100 + i, data=data, is_extended_id=False, is_rx=False))
    t0 = time.time()
    for i, data in enumerate(payloads):
        io.send(0x100 + i, data, 12.5)
    t1 = time.time()
    for peer in (peer_a, peer_b):
        got = recv_all(peer)
        assert len(got) == 2 * len(payloads)
        ref, fast = got[: len(payloads)], got[len(payloads) :]
        assert [key(m) for m in fast] == [key(m) for m in ref]
        # python-can stamps the receivers' copies with the send time (preserve_timestamps=False)
        assert all(t0 <= m.timestamp <= t1 for m in fast)
    assert recv_all(sender) == []  # no own messages without receive_own_messages


def test_each_receiver_gets_its_own_data_copy(buses):
    sender, peer_a, peer_b = buses(), buses(), buses()
    data = bytearray(b"\x01\x02")
    FrameIO(sender).send(0x10, data, 0.0)
    data[0] = 0xFF  # the sender reuses its buffer
    (a,) = recv_all(peer_a)
    (b,) = recv_all(peer_b)
    a.data[1] = 0xEE  # one receiver changes its copy
    assert bytes(b.data) == b"\x01\x02" and bytes(a.data) == b"\x01\xee"


def test_own_messages_and_preserved_timestamps_as_virtualbus(buses):
    sender = buses(receive_own_messages=True, preserve_timestamps=True)
    FrameIO(sender).send(0x7FF, b"\x00", 42.0)
    sender.send(can.Message(arbitration_id=0x7FF, data=b"\x00", is_extended_id=False, is_rx=False, timestamp=42.0))
    own_fast, own_ref = recv_all(sender)
    assert key(own_fast) == key(own_ref) and own_fast.is_rx is False
    assert own_fast.timestamp == own_ref.timestamp == 42.0


def test_drain_returns_what_a_recv_loop_returns_in_order(buses):
    sender, fast_rx, ref_rx = buses(), buses(), buses()
    for i in range(25):
        sender.send(can.Message(arbitration_id=i, data=bytes([i]), is_extended_id=bool(i % 3 == 0)))
    io = FrameIO(fast_rx)
    got = io.drain()
    assert [key(m) for m in got] == [key(m) for m in recv_all(ref_rx)]
    assert io.drain() == [] and fast_rx.recv(0.0) is None  # the queue is empty afterwards


def test_drain_applies_receive_filters_to_every_frame(buses):
    """python-can's filter on each frame; a recv(0) loop would stop at the first filtered frame."""
    sender, rx = buses(), buses()
    rx.set_filters([{"can_id": 0x20, "can_mask": 0x7FF, "extended": False}])
    for i in (0x10, 0x20, 0x30, 0x20):
        sender.send(can.Message(arbitration_id=i, data=b"", is_extended_id=False))
    assert [m.arbitration_id for m in FrameIO(rx).drain()] == [0x20, 0x20]
    assert rx.recv(0.0) is None


def test_closed_bus_raises_as_python_can(buses):
    b = buses()
    b.shutdown()
    io = FrameIO(b)
    with pytest.raises(can.CanOperationError):
        io.send(1, b"", 0.0)
    with pytest.raises(can.CanOperationError):
        io.drain()


def test_generic_path_sends_through_bus_send_with_stamp_and_channel():
    sent: list[can.Message] = []

    class Recording(VirtualBus):
        def send(self, msg: can.Message, timeout: float | None = None) -> None:
            sent.append(msg)

    bus = Recording(channel="frame-io-generic")
    try:
        io = FrameIO(bus, channel="can7")
        assert not io.fast
        io.send(0x123, bytearray(b"\x05\x06"), 3.25)
    finally:
        bus.shutdown()
    (m,) = sent
    assert (m.arbitration_id, bytes(m.data), m.timestamp, m.channel, m.is_rx, m.is_extended_id) == (
        0x123,
        b"\x05\x06",
        3.25,
        "can7",
        False,
        False,
    )


def test_send_all_delivers_what_virtualbus_send_delivers_frame_by_frame(buses):
    sender, peer_a, peer_b = buses(), buses(), buses()
    io = FrameIO(sender)
    assert io.batched
    payloads = [(0x100 + i, bytearray(range(i))) for i in range(9)]
    for fid, data in payloads:
        sender.send(can.Message(arbitration_id=fid, data=data, is_extended_id=False, is_rx=False))
    t0 = time.time()
    io.send_all(payloads, 7.0)
    t1 = time.time()
    for peer in (peer_a, peer_b):
        got = recv_all(peer)
        ref, fast = got[: len(payloads)], got[len(payloads) :]
        assert [key(m) for m in fast] == [key(m) for m in ref]
        assert all(t0 <= m.timestamp <= t1 for m in fast)
        for a, b in zip(fast, ref):  # every slot python-can's __init__ sets, and nothing shared
            assert all(
                getattr(a, f) == getattr(b, f) for f in can.Message.__slots__ if f != "__weakref__" and f != "timestamp"
            )
            assert type(a.data) is bytearray and a.data is not b.data
    assert recv_all(sender) == []


def test_send_all_wakes_a_blocked_receiver_and_keeps_the_task_count(buses):
    import threading

    sender, peer = buses(), buses()
    got: list[can.Message] = []
    t = threading.Thread(target=lambda: got.append(peer.recv(5.0)))
    t.start()
    time.sleep(0.05)
    FrameIO(sender).send_all([(0x1, b"\x01"), (0x2, b"\x02")], 0.0)
    t.join(2.0)
    assert [m.arbitration_id for m in got] == [0x1] and peer.recv(0.0).arbitration_id == 0x2
    assert peer.queue.unfinished_tasks == 2  # as after two Queue.put calls (nobody called task_done)


def test_send_all_refuses_bounded_queues_and_closed_buses(buses):
    sender, peer = buses(), buses()
    peer.queue.maxsize = 4  # a bounded receiver: Queue.put's blocking/Full semantics, frame by frame
    io = FrameIO(sender)
    assert not io.batched
    with pytest.raises(can.CanOperationError):
        io.send_all([(1, b"")], 0.0)
    peer.queue.maxsize = 0
    sender.shutdown()
    with pytest.raises(can.CanOperationError):
        FrameIO(sender).send_all([(1, b"")], 0.0)
