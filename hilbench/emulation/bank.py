"""Several emulated BCUs sharing one bus connection (one per process or per session).

The bank dispatches each received frame to the BCUs that receive that message (each
BCU keeps its own E2E and freshness state) and, on ``PC_TrainCmd``, steps its BCUs in
bogie order and sends their frames.  Frames between BCUs of the same bank (the
blending exchange) are also handed to them directly, after all BCUs of the bank have
stepped — where the bus delivers them between separate processes (after the
trigger, before the PC's next frames) — so a bank of six behaves like six nodes.

Drive it with :meth:`poll` (non-blocking, the in-process lock-step driver) or
:meth:`serve` (blocking, its own thread or process).  Nothing here raises on bad
frames: they are counted (:meth:`stats`).
"""

from __future__ import annotations

import logging
from collections import Counter
from collections.abc import Callable, Sequence
from typing import Any

import can

from hilbench.emulation.node import EmulatedBcu
from hilbench.protocol import layout as lay
from hilbench.protocol.dbc import BenchDbc
from hilbench.transport.frame_io import FrameIO

__all__ = ["EmulatorBank"]

log = logging.getLogger(__name__)


class EmulatorBank:
    def __init__(self, dbc: BenchDbc, bus: can.BusABC, bcus: Sequence[EmulatedBcu]) -> None:
        self.dbc = dbc
        self.bus = bus
        self.io = FrameIO(bus)
        self.bcus = sorted(bcus, key=lambda b: b.bogie)
        self.subscribers: dict[int, list[EmulatedBcu]] = {}
        for b in self.bcus:
            for fid in b.table.by_id:
                self.subscribers.setdefault(fid, []).append(b)
        self.trigger_id = dbc.message(lay.TRAIN_CMD).frame_id
        self.own_ids = frozenset(tx.frame_id for b in self.bcus for tx in b.tx.values())
        self.foreign: Counter[int] = Counter()
        self.unknown_ids: Counter[int] = Counter()
        self.ignored = 0
        self.send_errors = 0
        self.cycles = 0

    @property
    def frame_ids(self) -> list[int]:
        """IDs this bank listens to (for kernel filters)."""
        return sorted(self.subscribers)

    def handle(self, msg: can.Message) -> None:
        if msg.arbitration_id in self.own_ids and not msg.is_extended_id:
            # a frame with an ID one of these BCUs sends, from another node: a second sender
            self.foreign[msg.arbitration_id] += 1
            if self.foreign[msg.arbitration_id] == 1:
                log.warning(
                    "another node sends %s (ID %03X), which this emulator sends",
                    self.dbc.by_id[msg.arbitration_id].name,
                    msg.arbitration_id,
                )
        if msg.is_error_frame or msg.is_remote_frame or msg.is_extended_id:
            self.unknown_ids[msg.arbitration_id | (0x8000_0000 if msg.is_extended_id else 0)] += 1
            return
        fid = msg.arbitration_id
        subs = self.subscribers.get(fid)
        if subs is None:
            if fid in self.dbc.by_id:
                self.ignored += 1
            else:
                self.unknown_ids[fid] += 1
            return
        if fid != self.trigger_id:
            for b in subs:
                b.table.feed(fid, msg.data, b.now_ns)
            return
        local: list[tuple[int, bytes]] = []
        stepped = False
        for b in subs:
            ok = b.table.feed(fid, msg.data, b.now_ns) is not None
            if not b.admit_trigger(ok, msg.data):
                continue
            stepped = True
            for out_id, data in b.step(ok):
                self._send(out_id, data)
                local.append((out_id, data))
        # frames between BCUs of this bank: delivered after every BCU has stepped, i.e. where the
        # bus would deliver them (after this PC_TrainCmd, before the PC's next frames)
        for out_id, data in local:
            for b in self.subscribers.get(out_id, ()):
                b.table.feed(out_id, data, b.now_ns)
        self.cycles += stepped

    def _send(self, frame_id: int, data: bytes) -> None:
        try:
            self.io.send(frame_id, data, 0.0)
        except can.CanError as e:
            self.send_errors += 1
            if self.send_errors == 1:
                log.warning("emulator send failed (counted): %s", e)

    def poll(self) -> int:
        """Handle every frame already received; returns how many."""
        msgs = self.io.drain()
        for msg in msgs:
            self.handle(msg)
        return len(msgs)

    def serve(self, stop: Callable[[], bool], timeout_s: float = 0.1) -> None:
        """Blocking loop until ``stop()`` is true."""
        recv = self.bus.recv
        while not stop():
            msg = recv(timeout_s)
            if msg is not None:
                self.handle(msg)
                self.poll()  # what arrived meanwhile, in one operation

    def stats(self) -> dict[str, Any]:
        return {
            "cycles": self.cycles,
            "send_errors": self.send_errors,
            "foreign_senders": {f"{self.dbc.by_id[k].name}": v for k, v in sorted(self.foreign.items())},
            "ignored_triggers": {b.name: b.source.ignored for b in self.bcus if b.source.ignored},
            "conflicting_command_source": {b.name: b.conflict_cycle for b in self.bcus if b.conflict_cycle >= 0},
            "unknown_ids": {f"{k:03X}": v for k, v in sorted(self.unknown_ids.items())},
            "bcus": {b.name: b.table.stats() for b in self.bcus},
        }
