"""DBC-driven frame codec for the loop: cached message objects, fixed signal order.

* :class:`TxFrame` encodes one message from a sequence of physical values in
  :attr:`MessageInfo.signals` order: values are clamped to the DBC range (validated
  once at load, so nothing is range-checked per frame), then counter and CRC are
  written by the shared :class:`~hilbench.protocol.e2e.E2eSender`.  Messages of
  little-endian integer signals (every bench message) use an :class:`IntelLayout`
  compiled from the cantools message at load time (~4× faster than
  ``encode(strict=False)``, bit-identical, tested); any other message uses cantools
  ``encode(strict=False)``/``decode``.
* :class:`RxFrame` checks E2E, decodes usable frames into a fixed float64 array
  ``values`` (same order) and keeps ``last_valid_ns`` for freshness/supervision.  A
  frame with a bad CRC, frozen/skipped counter, wrong DLC or rejected by the
  message's validator never reaches ``values``.
* :class:`RxTable` dispatches raw frames by ID and counts what it cannot use
  (unknown IDs, wrong DLC, undecodable, error/remote frames) by ID; it never raises.

No bus objects here: frames are ``(frame_id, data, t_ns)``.
"""

from __future__ import annotations

import logging
import math
from collections import Counter
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any, cast

import numpy as np

from hilbench.protocol.dbc import COUNTER_SIGNAL, CRC_SIGNAL, BenchDbc, MessageInfo
from hilbench.protocol.e2e import E2eChecker, E2eSender, E2eStatus
from hilbench.protocol.freshness import Freshness

__all__ = ["TxFrame", "RxFrame", "RxTable", "FAULT_TEXT"]

log = logging.getLogger(__name__)

_OK, _INITIAL = E2eStatus.OK, E2eStatus.INITIAL

FAULT_TEXT = {
    E2eStatus.CRC_ERROR: "CRC error",
    E2eStatus.FROZEN: "counter frozen",
    E2eStatus.SKIPPED: "counter skipped",
    E2eStatus.WRONG_LENGTH: "wrong DLC",
}


class IntelLayout:
    """Precompiled packing of a message whose signals are all little-endian integers.

    Built once from the cantools message; packs/unpacks the whole payload as one
    little-endian integer (bit-identical to ``cantools`` ``encode(strict=False)`` /
    ``decode(scaling=True)`` for values inside the DBC ranges — tested against it).
    ``None`` from :meth:`build` when a message needs cantools (big-endian, float,
    multiplexed signals).
    """

    __slots__ = ("dlc", "fields", "e2e_fields", "_masks", "_rx")

    def __init__(
        self, dlc: int, fields: tuple[tuple[int, int, float, float, int], ...], e2e_fields: tuple[tuple[int, int], ...]
    ) -> None:
        self.dlc = dlc
        self.fields = fields
        self.e2e_fields = e2e_fields
        # per field, computed once: (start, mask, scale, offset) and, to unpack, the sign bit and 2**length
        self._masks = tuple((start, (1 << n) - 1, scale, offset) for start, n, scale, offset, _ in fields)
        self._rx = tuple(
            (start, (1 << n) - 1, scale, offset, (1 << (n - 1)) if signed else 0, 1 << n)
            for start, n, scale, offset, signed in fields
        )

    @classmethod
    def build(cls, msg: Any, signals: Sequence[str]) -> IntelLayout | None:
        if msg.is_multiplexed() or msg.is_container:
            return None
        fields = []
        for name in signals:
            sig = msg.get_signal_by_name(name)
            if sig.byte_order != "little_endian" or sig.is_float:
                return None
            fields.append((sig.start, sig.length, float(sig.scale), float(sig.offset), 1 if sig.is_signed else 0))
        e2e = tuple((s.start, s.length) for s in msg.signals if s.name in (CRC_SIGNAL, COUNTER_SIGNAL))
        return cls(msg.length, tuple(fields), e2e)

    def pack(self, values: Sequence[float]) -> bytearray:
        word = 0
        for (start, mask, scale, offset), v in zip(self._masks, values):
            word |= (round((v - offset) / scale) & mask) << start
        return bytearray(word.to_bytes(self.dlc, "little"))

    def clamp_pack(self, values: Sequence[float], bounds: Sequence[tuple[float, float]]) -> bytearray:
        """:meth:`pack` of ``values`` clamped to ``bounds`` (NaN → the lower bound)."""
        word = 0
        for (start, mask, scale, offset), (lo, hi), v in zip(self._masks, bounds, values):
            v = float(v)  # numpy scalars make round() 5× slower
            v = lo if not v >= lo else (hi if v > hi else v)
            word |= (round((v - offset) / scale) & mask) << start
        return bytearray(word.to_bytes(self.dlc, "little"))

    def unpack(self, data: bytes | bytearray, out: np.ndarray) -> None:
        word = int.from_bytes(data, "little")
        i = 0
        for start, mask, scale, offset, sign, wrap in self._rx:
            raw = (word >> start) & mask
            if raw & sign:  # sign is 0 for unsigned fields
                raw -= wrap
            out[i] = raw * scale + offset
            i += 1


class TxFrame:
    """Encoder for one DBC message (hot path: :meth:`encode`)."""

    __slots__ = ("info", "frame_id", "_encode", "_items", "_data", "e2e", "sent", "_layout", "_bounds")

    def __init__(self, dbc: BenchDbc, name: str, *, first_counter: int = 0, use_cantools: bool = False) -> None:
        info = dbc.message(name)
        self.info: MessageInfo = info
        self.frame_id = info.frame_id
        msg = dbc.cantools_message(name)
        self._encode = msg.encode
        self._layout = None if use_cantools else IntelLayout.build(msg, info.signals)
        self._bounds = tuple(zip(info.minimum, info.maximum))
        self._items = tuple(zip(info.signals, info.minimum, info.maximum))
        self._data: dict[str, float] = {s: 0.0 for s in info.signals}
        if info.protected:
            self._data[CRC_SIGNAL] = 0
            self._data[COUNTER_SIGNAL] = 0
        self.e2e: E2eSender | None = E2eSender(info.data_id, first_counter) if info.protected else None
        self.sent = 0

    def encode(self, values: Sequence[float]) -> bytearray:
        """Frame bytes for ``values`` (physical, in ``info.signals`` order), E2E applied."""
        layout = self._layout
        if layout is not None:
            data = layout.clamp_pack(values, self._bounds)
        else:
            d = self._data
            for (name, lo, hi), v in zip(self._items, values):
                d[name] = lo if not v >= lo else (hi if v > hi else v)
            data = bytearray(self._encode(d, scaling=True, padding=False, strict=False))
        if self.e2e is not None:
            self.e2e.protect(data)
        self.sent += 1
        return data


Validator = Callable[[np.ndarray], "str | None"]


class RxFrame:
    """Receiver state of one DBC message: E2E check, decoded values, freshness."""

    __slots__ = (
        "info",
        "frame_id",
        "_decode",
        "_names",
        "values",
        "_stage",
        "checker",
        "freshness",
        "validator",
        "last_valid_ns",
        "last_fault",
        "frames",
        "usable",
        "faults",
        "rejected",
        "decode_errors",
        "_layout",
    )

    def __init__(
        self,
        dbc: BenchDbc,
        name: str,
        *,
        stale_after_cycles: int = 3,
        validator: Validator | None = None,
        max_delta: int = 1,
        use_cantools: bool = False,
    ) -> None:
        info = dbc.message(name)
        self.info: MessageInfo = info
        self.frame_id = info.frame_id
        msg = dbc.cantools_message(name)
        self._decode = msg.decode
        self._layout = None if use_cantools else IntelLayout.build(msg, info.signals)
        self._names = info.signals
        self.values = np.full(len(info.signals), math.nan)
        self._stage = np.zeros(len(info.signals))
        self.checker = E2eChecker(info.data_id, info.dlc, max_delta) if info.protected else None
        self.freshness = Freshness(info.cycle_s, stale_after_cycles) if info.cycle_s > 0 else None
        self.validator = validator
        self.last_valid_ns = -1
        self.last_fault: str | None = None
        self.frames = 0
        self.usable = 0
        self.faults: Counter[str] = Counter()
        self.rejected = 0
        self.decode_errors = 0

    def accept(self, data: bytes | bytearray, t_ns: int) -> bool:
        """Check and decode one frame; True if it became the current data."""
        self.frames += 1
        if self.checker is not None:
            status = self.checker.check(data)
            if status is not _OK and status is not _INITIAL:  # not status.usable, without the property
                text = FAULT_TEXT[status]
                self.faults[text] += 1
                self.last_fault = text
                return False
        elif len(data) != self.info.dlc:
            self.faults["wrong DLC"] += 1
            self.last_fault = "wrong DLC"
            return False
        if self._layout is not None and self.validator is None:
            self._layout.unpack(data, self.values)
            self.last_valid_ns = t_ns
            self.last_fault = None
            self.usable += 1
            return True
        stage = self._stage
        if self._layout is not None:
            self._layout.unpack(data, stage)
        else:
            try:
                d = cast("Mapping[str, float]", self._decode(bytes(data), decode_choices=False, scaling=True))
            except Exception:  # cantools DecodeError and friends: count, never raise in the loop
                self.decode_errors += 1
                self.last_fault = "undecodable"
                return False
            for i, n in enumerate(self._names):
                stage[i] = d[n]
        if self.validator is not None:
            reason = self.validator(stage)
            if reason is not None:
                self.rejected += 1
                self.faults[reason] += 1
                self.last_fault = reason
                return False
        self.values[:] = stage
        self.last_valid_ns = t_ns
        self.last_fault = None
        self.usable += 1
        return True

    def fresh(self, now_ns: int) -> bool:
        f = self.freshness
        return self.last_valid_ns >= 0 if f is None else f.is_fresh(self.last_valid_ns, now_ns)

    def stats(self) -> dict[str, Any]:
        lost = self.checker.lost if self.checker is not None else 0
        return {
            "frames": self.frames,
            "usable": self.usable,
            "rejected": self.rejected,
            "decode_errors": self.decode_errors,
            **({"lost (counter jump)": lost} if lost else {}),
            **{k: v for k, v in sorted(self.faults.items())},
        }


class RxTable:
    """Dispatches received frames to their :class:`RxFrame`; counts everything else."""

    def __init__(self, dbc: BenchDbc, frames: Iterable[RxFrame]) -> None:
        self.dbc = dbc
        self.by_id: dict[int, RxFrame] = {f.frame_id: f for f in frames}
        self.unknown_ids: Counter[int] = Counter()
        self.ignored_ids: Counter[int] = Counter()
        self.error_frames = 0
        self.remote_frames = 0

    def feed(
        self,
        frame_id: int,
        data: bytes | bytearray,
        t_ns: int,
        *,
        extended: bool = False,
        remote: bool = False,
        error: bool = False,
    ) -> RxFrame | None:
        """Hand one frame to its receiver; returns it when the frame became its data."""
        if error:
            self.error_frames += 1
            return None
        if remote:
            self.remote_frames += 1
            return None
        rx = None if extended else self.by_id.get(frame_id)
        if rx is None:
            key = frame_id | (0x8000_0000 if extended else 0)
            if not extended and frame_id in self.dbc.by_id:
                self.ignored_ids[key] += 1
            else:
                self.unknown_ids[key] += 1
                if self.unknown_ids[key] == 1:
                    log.warning("frame with unknown ID %s ignored (counted)", _fmt_id(key))
            return None
        return rx if rx.accept(data, t_ns) else None

    def stats(self) -> dict[str, Any]:
        """Counts for summary.json: per message, and what was not usable by ID."""
        bad = {rx.info.name: rx.stats() for rx in self.by_id.values() if rx.frames != rx.usable}
        return {
            "messages": {rx.info.name: rx.stats() for rx in self.by_id.values()},
            "unusable_by_message": bad,
            "unknown_ids": {_fmt_id(k): v for k, v in sorted(self.unknown_ids.items())},
            "error_frames": self.error_frames,
            "remote_frames": self.remote_frames,
        }


def _fmt_id(key: int) -> str:
    return f"{key & 0x1FFF_FFFF:08X}x" if key & 0x8000_0000 else f"{key:03X}"
