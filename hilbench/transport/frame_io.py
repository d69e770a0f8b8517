"""Send and drain frames per loop cycle through python-can, cheaply on its virtual bus.

:class:`FrameIO` is the loop's interface to an open bus: :meth:`FrameIO.drain` returns every
frame already received, :meth:`FrameIO.send` sends one classic data frame from
``(arbitration_id, data)``.  On every interface except python-can's in-process
``virtual`` bus both go through ``bus.recv(0)`` / ``bus.send`` (on SocketCAN each is a
syscall; nothing is bypassed on a real bus).

On the ``virtual`` bus (``can.interfaces.virtual.VirtualBus``, python-can 4.6; the members
used are checked by tests/transport/test_frame_io.py) those calls cost most of the PC's
cycle: ``VirtualBus.send`` copies the message per receiver with ``copy.deepcopy`` (≈ 15 µs
per frame, the bytearray through ``__reduce_ex__``) and every ``recv(0)`` is a
``Queue.get`` with its lock, condition and, at the end, a raised ``Empty`` (≈ 15 µs per
frame on this machine, measured 2026-12-23 at load average 5).  The fast path does what
those calls do, with the same result for every receiver:

* send: per receiving queue of the channel (not the sender's own unless
  ``receive_own_messages``) a new ``can.Message`` with its own ``bytearray`` copy of the
  data, the send time (or the given timestamp with ``preserve_timestamps``), the channel id
  and ``is_rx`` set as ``VirtualBus.send`` sets them, put with ``Queue.put`` (a full queue
  → ``CanOperationError``, as there);
* :meth:`FrameIO.send_all` (a cycle's frames): the same messages, put into each receiving
  queue in one locked operation (``deque.extend``, the task count and one ``notify`` per
  frame as ``Queue.put`` does them), when every queue is unbounded (python-can's are);
  the messages are built without ``can.Message.__init__``'s argument checks (≈ 8 → 1.5 µs:
  every slot is set, to the values ``__init__`` gives a classic data frame; tested
  field by field against python-can's own delivery);
* drain: everything queued, taken under the queue's lock in one operation (the receiver's
  messages are already its private copies), then python-can's software receive filter
  (``BusABC._matches_filters``) on each — where a ``recv(0)`` loop would stop at the first
  filtered frame and leave the rest queued.  With python-can's receive logging enabled
  (level 9 on ``can.bus``) the ``recv(0)`` loop, so the log stays complete.
"""

from __future__ import annotations

import logging
import queue
import time
from collections.abc import Sequence
from typing import Any

import can
from can.interfaces.virtual import VirtualBus

__all__ = ["FrameIO"]

_RECV_LOG = logging.getLogger("can.bus")
_Message = can.Message
_new_message = can.Message.__new__


def _data_frame(ts: float, arbitration_id: int, data: bytes | bytearray, channel: Any, is_rx: bool) -> can.Message:
    """``can.Message(timestamp=ts, arbitration_id=…, is_extended_id=False, channel=…, dlc=len(data),
    data=bytearray(data), is_rx=…)`` without the argument checks (every slot set)."""
    m = _new_message(_Message)
    m.timestamp = ts
    m.arbitration_id = arbitration_id
    m.is_extended_id = False
    m.is_remote_frame = False
    m.is_error_frame = False
    m.channel = channel
    m.dlc = len(data)
    m.data = bytearray(data)
    m.is_fd = False
    m.is_rx = is_rx
    m.bitrate_switch = False
    m.error_state_indicator = False
    return m


class FrameIO:
    """The loop's frame I/O on one open bus (``fast``: the virtual-bus path is used)."""

    __slots__ = ("bus", "channel", "_vbus")

    def __init__(self, bus: can.BusABC, *, channel: Any = None) -> None:
        self.bus = bus
        self.channel = channel
        """``Message.channel`` of the frames sent through the generic path (as before: the config's)."""
        fast = type(bus) is VirtualBus and isinstance(getattr(bus, "channel_id", None), str | int)
        self._vbus: VirtualBus | None = bus if fast else None  # type: ignore[assignment]  # checked just above

    @property
    def fast(self) -> bool:
        """The virtual-bus path is used."""
        return self._vbus is not None

    def drain(self) -> list[can.Message]:
        """Every frame received so far (possibly none), oldest first."""
        bus = self._vbus
        if bus is not None and not _RECV_LOG.isEnabledFor(bus.RECV_LOGGING_LEVEL):
            if not bus._open:  # VirtualBus internals, python-can 4.6 (tested)
                raise can.CanOperationError("Cannot operate on a closed bus")
            q = bus.queue
            with q.mutex:
                if not q.queue:
                    return []
                msgs = list(q.queue)
                q.queue.clear()
                if q.maxsize > 0:
                    q.not_full.notify_all()
            if bus.filters is not None:  # python-can's software filter, applied to every frame
                match = bus._matches_filters
                msgs = [m for m in msgs if match(m)]
            return msgs
        out = []
        recv = self.bus.recv
        while (msg := recv(0.0)) is not None:
            out.append(msg)
        return out

    @property
    def batched(self) -> bool:
        """:meth:`send_all` is available: the virtual-bus path, every receiving queue unbounded."""
        bus = self._vbus
        return bus is not None and all(q.maxsize <= 0 for q in bus.channel)

    def send_all(self, frames: Sequence[tuple[int, bytes | bytearray]], timestamp: float) -> None:
        """Send classic 11-bit data frames as :meth:`send` does one by one, in one operation per
        receiving queue (requires :attr:`batched`); ``timestamp`` is the sender's stamp of them all.

        :raises can.CanOperationError: the bus is closed (nothing sent).
        """
        bus = self._vbus
        if bus is None or not self.batched:
            raise can.CanOperationError("send_all: only on the virtual bus with unbounded queues")
        if not bus._open:
            raise can.CanOperationError("Cannot operate on a closed bus")
        own = bus.queue
        ts = timestamp if bus.preserve_timestamps else time.time()
        ch = bus.channel_id
        n = len(frames)
        for q in bus.channel:
            if q is own and not bus.receive_own_messages:
                continue
            rx = q is not own
            msgs = [_data_frame(ts, fid, data, ch, rx) for fid, data in frames]
            with q.not_full:  # what n × Queue.put does on an unbounded queue, under one lock
                q.queue.extend(msgs)
                q.unfinished_tasks += n
                q.not_empty.notify(n)

    def send(self, arbitration_id: int, data: bytes | bytearray, timestamp: float) -> None:
        """Send one classic 11-bit data frame; ``timestamp`` is the sender's stamp of it.

        :raises can.CanError: as ``bus.send``.
        """
        bus = self._vbus
        if bus is None:
            self.bus.send(
                can.Message(
                    arbitration_id=arbitration_id,
                    data=data,
                    is_extended_id=False,
                    timestamp=timestamp,
                    is_rx=False,
                    channel=self.channel,
                )
            )
            return
        if not bus._open:  # the VirtualBus members below: python-can 4.6 (tested)
            raise can.CanOperationError("Cannot operate on a closed bus")
        own = bus.queue
        ts = timestamp if bus.preserve_timestamps else time.time()
        ch = bus.channel_id
        all_sent = True
        for q in bus.channel:  # the channel's receive queues
            if q is own and not bus.receive_own_messages:
                continue
            msg = _data_frame(ts, arbitration_id, data, ch, q is not own)
            try:
                q.put(msg, block=True, timeout=None)
            except queue.Full:  # as VirtualBus.send (a blocking put without timeout never raises it)
                all_sent = False
        if not all_sent:
            raise can.CanOperationError("Could not send message to one or more recipients")
