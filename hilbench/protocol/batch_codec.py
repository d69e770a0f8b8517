"""Compiled encoding and decoding of a cycle's frames: all frames of a cycle in one call each way.

:class:`TxBatch` takes the :class:`~hilbench.protocol.codec.TxFrame` of each message a node
sends and precomputes, once, each message's bit layout from its
:class:`~hilbench.protocol.codec.IntelLayout` (built from the cantools message: start bit,
length, scale, offset of each signal; DBC min/max) and its E2E data (CRC seed of the data
ID, the counter).  :meth:`TxBatch.encode` then packs the frames of a cycle — the rows of a
preallocated value matrix, one per message — with :func:`encode_frames`: clamp to the DBC
range (NaN → the lower bound), ``round((v − offset) / scale)`` (half to even, as Python's
``round``), two's-complement bits in place, then alive counter and CRC-8/AUTOSAR exactly as
:meth:`~hilbench.protocol.e2e.E2eSender.protect` writes them — the bytes of
``TxFrame.encode`` (tested against it and against cantools on every bench message).

The alive counters live in the batch (taken from each frame's
:class:`~hilbench.protocol.e2e.E2eSender` when it is built; the frames are then encoded
through the batch only).  While an E2E disturbance is injected on one of the frames (fault
injection), every frame is encoded by its ``TxFrame.encode`` with the batch's counter
handed to its sender and taken back (the disturbance logic stays in one place).  Messages that need
cantools (big-endian, float or multiplexed signals, longer than 8 bytes) make
:meth:`TxBatch.build` return None: the caller keeps the per-frame path.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from hilbench.jit import njit
from hilbench.protocol.codec import FAULT_TEXT, RxTable, TxFrame
from hilbench.protocol.e2e import _TABLE, COUNTER_MODULO, CRC_XOROUT, E2eChecker, E2eStatus

__all__ = ["TxBatch", "RxBatch", "encode_frames", "decode_frames", "CRC_TABLE"]

CRC_TABLE = np.array(_TABLE, dtype=np.uint8)
"""CRC-8/AUTOSAR byte table (the one :mod:`hilbench.protocol.e2e` computes with)."""
_MAX_BITS = 62  # a raw value of up to 62 bits and its mask fit int64 without sign trouble


@njit(cache=True)
def encode_frames(
    slots: np.ndarray,
    values: np.ndarray,
    n_sig: np.ndarray,
    start: np.ndarray,
    length: np.ndarray,
    scale: np.ndarray,
    offset: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    dlc: np.ndarray,
    seed: np.ndarray,
    counter: np.ndarray,
    sent: np.ndarray,
    table: np.ndarray,
    out: np.ndarray,
) -> None:
    """Frame bytes of message ``slots[j]`` from ``values[slots[j]]`` into ``out[slots[j]]``.

    ``seed[m] < 0``: not protected; else counter and CRC as ``E2eSender.protect`` (no disturbance)."""
    for j in range(slots.shape[0]):
        m = slots[j]
        sent[m] += 1
        word = 0
        for i in range(n_sig[m]):
            v = values[m, i]
            if not v >= lo[m, i]:
                v = lo[m, i]
            elif v > hi[m, i]:
                v = hi[m, i]
            q = (v - offset[m, i]) / scale[m, i]
            r = math.floor(q)
            d = q - r
            if d > 0.5 or (d == 0.5 and r % 2.0 != 0.0):  # round half to even, as Python's round()
                r += 1.0
            mask = (1 << length[m, i]) - 1
            word |= (int(r) & mask) << start[m, i]
        for b in range(dlc[m]):
            out[m, b] = (word >> (8 * b)) & 0xFF
        if seed[m] >= 0:
            c = counter[m]
            out[m, 1] = (out[m, 1] & 0xF0) | c
            crc = seed[m]
            for b in range(1, dlc[m]):
                crc = table[crc ^ out[m, b]]
            out[m, 0] = crc ^ CRC_XOROUT
            counter[m] = (c + 1) % COUNTER_MODULO


class TxBatch:
    """The frames of ``frames`` (fixed order: slot ``m`` is ``frames[m]``) encoded together."""

    def __init__(self, frames: Sequence[TxFrame]) -> None:
        self.frames = tuple(frames)
        n = len(self.frames)
        width = max([len(tx.info.signals) for tx in self.frames] + [1])
        self.values = np.zeros((n, width))
        """Physical values, row ``m`` for ``frames[m]`` in its ``info.signals`` order (the caller fills it)."""
        self.n_sig = np.zeros(n, np.int64)
        self.start = np.zeros((n, width), np.int64)
        self.length = np.ones((n, width), np.int64)
        self.scale = np.ones((n, width))
        self.offset = np.zeros((n, width))
        self.lo = np.zeros((n, width))
        self.hi = np.zeros((n, width))
        self.dlc = np.zeros(n, np.int64)
        self.seed = np.full(n, -1, np.int64)
        self.counter = np.zeros(n, np.int64)
        self.out = np.zeros((n, 8), np.uint8)
        for m, tx in enumerate(self.frames):
            layout = tx._layout
            if layout is None:
                raise ValueError(f"{tx.info.name}: not a little-endian integer message (needs cantools)")
            self.n_sig[m] = len(layout.fields)
            self.dlc[m] = layout.dlc
            for i, (st, bits, sc, off, _signed) in enumerate(layout.fields):
                self.start[m, i], self.length[m, i], self.scale[m, i], self.offset[m, i] = st, bits, sc, off
            self.lo[m, : len(layout.fields)] = tx.info.minimum
            self.hi[m, : len(layout.fields)] = tx.info.maximum
            if tx.e2e is not None:
                self.seed[m] = tx.e2e._seed
                self.counter[m] = tx.e2e.counter
        self._ids = [tx.frame_id for tx in self.frames]
        self._dlcs = self.dlc.tolist()
        self._senders = [tx.e2e for tx in self.frames if tx.e2e is not None]
        self.sent = np.zeros(n, np.int64)
        """Frames encoded per message (``TxFrame.sent`` counts only those its own ``encode`` made)."""

    @classmethod
    def build(cls, frames: Sequence[TxFrame]) -> TxBatch | None:
        """A batch of ``frames``, or None if one of them needs cantools (then: ``TxFrame.encode``)."""
        for tx in frames:
            layout = tx._layout
            if layout is None or layout.dlc > 8 or any(bits > _MAX_BITS for _, bits, _, _, _ in layout.fields):
                return None
        return cls(frames)

    def encode(self, slots: Sequence[int]) -> list[tuple[int, bytearray]]:
        """``(frame ID, bytes)`` of the messages ``slots`` (distinct) from their rows of :attr:`values`, in
        that order (each a fresh bytearray: the sender's to keep); counters advance as in ``TxFrame.encode``."""
        if any(e._disturb is not None for e in self._senders):  # fault injection: see _encode_disturbed
            return self._encode_disturbed(slots)
        self._encode(np.array(slots, np.int64))
        raw, ids, dlcs = self.out.tobytes(), self._ids, self._dlcs
        return [(ids[m], bytearray(raw[8 * m : 8 * m + dlcs[m]])) for m in slots]

    def warm_up(self) -> None:
        """Compile/load :func:`encode_frames` (no frame encoded, no counter moved)."""
        self._encode(np.zeros(0, np.int64))

    def _encode(self, idx: np.ndarray) -> None:
        encode_frames(
            idx,
            self.values,
            self.n_sig,
            self.start,
            self.length,
            self.scale,
            self.offset,
            self.lo,
            self.hi,
            self.dlc,
            self.seed,
            self.counter,
            self.sent,
            CRC_TABLE,
            self.out,
        )

    def _encode_disturbed(self, slots: Sequence[int]) -> list[tuple[int, bytearray]]:
        """Each frame by its ``TxFrame.encode`` (its sender applies the disturbance), the counters
        handed to the senders before and taken back after."""
        out = []
        for m in slots:
            tx = self.frames[m]
            if tx.e2e is not None:
                tx.e2e.counter = int(self.counter[m])
            out.append((tx.frame_id, tx.encode(self.values[m, : self.n_sig[m]].tolist())))
            if tx.e2e is not None:
                self.counter[m] = tx.e2e.counter
            self.sent[m] += 1
        return out


# per-frame outcome of decode_frames (the E2eStatus values, then the batch's own)
RX_OK, RX_INITIAL, RX_CRC, RX_FROZEN, RX_SKIPPED, RX_WRONG_DLC = range(6)
RX_ECHO = 6
"""Refused by the cycle-echo check (the validator of the message)."""
RX_OTHER = 7
"""Not a message of the batch, or an extended/remote/error frame: the caller's per-frame path."""


@njit(cache=True)
def decode_frames(
    slot_of_id: np.ndarray,
    ids: np.ndarray,
    other: np.ndarray,
    lengths: np.ndarray,
    payload: np.ndarray,
    n_sig: np.ndarray,
    start: np.ndarray,
    length: np.ndarray,
    scale: np.ndarray,
    offset: np.ndarray,
    sign: np.ndarray,
    dlc: np.ndarray,
    seed: np.ndarray,
    max_delta: np.ndarray,
    last_counter: np.ndarray,
    lost: np.ndarray,
    table: np.ndarray,
    echo_sig: np.ndarray,
    expected_echo: int,
    max_lag: int,
    values: np.ndarray,
    stage: np.ndarray,
    sink_row: np.ndarray,
    sink: np.ndarray,
    touched: np.ndarray,
    answered: np.ndarray,
    code: np.ndarray,
) -> None:
    """E2E check and decode of every frame (``payload``: the frames' data one after the other).

    Per frame ``j`` of message ``m = slot_of_id[ids[j]]``: ``code[j]`` as ``RxFrame.accept``
    decides (DLC, CRC, counter with ``max_delta``; then the echo check where
    ``echo_sig[m] >= 0``), the decoded values in ``stage[j]`` and, when usable, in
    ``values[m]``; a usable frame of a message with ``sink_row[m] >= 0`` is also copied to
    that row of ``sink`` (``touched``; ``answered`` where it echoes ``expected_echo``)."""
    pos = 0
    for j in range(ids.shape[0]):
        n = lengths[j]
        p0 = pos
        pos += n
        fid = ids[j]
        m = slot_of_id[fid] if (other[j] == 0 and 0 <= fid < slot_of_id.shape[0]) else -1
        if m < 0:
            code[j] = RX_OTHER
            continue
        if n != dlc[m]:
            code[j] = RX_WRONG_DLC
            continue
        status = RX_OK
        if seed[m] >= 0:
            crc = seed[m]
            for b in range(1, n):
                crc = table[crc ^ payload[p0 + b]]
            if (crc ^ CRC_XOROUT) != payload[p0]:
                code[j] = RX_CRC
                continue
            counter = payload[p0 + 1] & 0x0F
            last = last_counter[m]
            last_counter[m] = counter
            if last < 0:
                status = RX_INITIAL
            else:
                delta = (counter - last) % COUNTER_MODULO
                if delta == 0:
                    code[j] = RX_FROZEN
                    continue
                if delta > max_delta[m]:
                    code[j] = RX_SKIPPED
                    continue
                lost[m] += delta - 1
        word = np.int64(0)
        for b in range(n):
            word |= np.int64(payload[p0 + b]) << (8 * b)
        for i in range(n_sig[m]):
            raw = (word >> start[m, i]) & ((1 << length[m, i]) - 1)
            if raw & sign[m, i]:
                raw -= 1 << length[m, i]
            stage[j, i] = raw * scale[m, i] + offset[m, i]
        e = echo_sig[m]
        if e >= 0 and expected_echo >= 0 and (expected_echo - int(stage[j, e])) % 256 > max_lag:
            code[j] = RX_ECHO
            continue
        for i in range(n_sig[m]):
            values[m, i] = stage[j, i]
        code[j] = status
        r = sink_row[m]
        if r >= 0:
            for i in range(n_sig[m]):
                sink[r, i] = stage[j, i]
            touched[r] = True
            if e >= 0 and int(stage[j, e]) == expected_echo:
                answered[r] = True


class RxBatch:
    """The frames a node receives in one drain, checked and decoded together (:func:`decode_frames`).

    Built on an :class:`~hilbench.protocol.codec.RxTable`: each of its
    :class:`~hilbench.protocol.codec.RxFrame` keeps its role — its ``values`` become a view
    of the batch's value matrix, and after every call its counts (``frames``, ``usable``,
    ``faults``, ``rejected``, ``last_fault``, ``last_valid_ns``) and its checker's
    ``last_counter``/``lost`` are what ``RxTable.feed`` would have left, frame for frame.
    Frames of other IDs (unknown, ignored, extended, remote, error frames) go to
    ``fallback`` one by one, in order with nothing else (they touch no message of the batch).
    A frame fed through ``RxTable.feed`` in between is fine: the checkers' counters are read
    before and written back after every call.

    ``echo``: frame ID → index of the signal a validator checks as the cycle echo (the
    message's ``validator`` must implement exactly that rule: refused when
    ``(expected − echo) % 256 > max_lag``; its text is taken from the validator).
    ``sink``: frame ID → row of :attr:`sink` receiving each usable frame's values.
    """

    def __init__(
        self,
        table: RxTable,
        *,
        echo: Mapping[int, int],
        sink: Mapping[int, int],
        sink_width: int,
    ) -> None:
        self.table = table
        self.rx = tuple(table.by_id.values())
        n = len(self.rx)
        width = max([len(rx.info.signals) for rx in self.rx] + [sink_width, 1])
        self.slot_of_id = np.full(0x800, -1, np.int64)
        self.n_sig = np.zeros(n, np.int64)
        self.start = np.zeros((n, width), np.int64)
        self.length = np.ones((n, width), np.int64)
        self.scale = np.ones((n, width))
        self.offset = np.zeros((n, width))
        self.sign = np.zeros((n, width), np.int64)
        self.dlc = np.zeros(n, np.int64)
        self.seed = np.full(n, -1, np.int64)
        self.max_delta = np.ones(n, np.int64)
        self.last_counter = np.full(n, -1, np.int64)
        self.lost = np.zeros(n, np.int64)
        self.echo_sig = np.full(n, -1, np.int64)
        self.sink_row = np.full(n, -1, np.int64)
        self.values = np.full((n, width), math.nan)
        self.sink = np.zeros((max(sink.values(), default=-1) + 1, sink_width))
        self.touched = np.zeros(self.sink.shape[0], np.bool_)
        self.answered = np.zeros(self.sink.shape[0], np.bool_)
        self._stage = np.zeros((64, width))
        self._code = np.zeros(64, np.int64)
        self._checkers: list[E2eChecker] = []
        checked: list[int] = []
        for m, rx in enumerate(self.rx):
            layout = rx._layout
            if layout is None:
                raise ValueError(f"{rx.info.name}: not a little-endian integer message (needs cantools)")
            self.slot_of_id[rx.frame_id] = m
            k = len(layout.fields)
            self.n_sig[m] = k
            self.dlc[m] = layout.dlc
            for i, (st, bits, sc, off, signed) in enumerate(layout.fields):
                self.start[m, i], self.length[m, i], self.scale[m, i], self.offset[m, i] = st, bits, sc, off
                self.sign[m, i] = 1 << (bits - 1) if signed else 0
            if rx.checker is not None:
                self.seed[m] = rx.checker._seed
                self.max_delta[m] = rx.checker.max_delta
                self.last_counter[m] = rx.checker.last_counter
                self.lost[m] = rx.checker.lost
            self.values[m, :k] = rx.values
            rx.values = self.values[m, :k]  # one array for both paths
            if rx.checker is not None:
                self._checkers.append(rx.checker)
                checked.append(m)
            if rx.frame_id in echo:
                self.echo_sig[m] = echo[rx.frame_id]
            if rx.frame_id in sink:
                self.sink_row[m] = sink[rx.frame_id]
        self._checked = np.array(checked, np.int64)
        self._slot_list = self.slot_of_id.tolist()
        self._n_sig_list = self.n_sig.tolist()

    @classmethod
    def build(
        cls, table: RxTable, *, echo: Mapping[int, int], sink: Mapping[int, int], sink_width: int
    ) -> RxBatch | None:
        """None when a message needs cantools, is extended or has a validator other than the echo check."""
        for rx in table.by_id.values():
            layout = rx._layout
            if layout is None or layout.dlc > 8 or any(bits > _MAX_BITS for _, bits, _, _, _ in layout.fields):
                return None
            if rx.frame_id >= 0x800 or (rx.validator is not None and rx.frame_id not in echo):
                return None
        return cls(table, echo=echo, sink=sink, sink_width=sink_width)

    def feed(
        self,
        msgs: Sequence[Any],
        t_ns: int,
        expected_echo: int,
        max_lag: int,
        fallback: Callable[[Any], None],
    ) -> None:
        """Every frame of ``msgs`` (python-can messages, oldest first) as ``RxTable.feed`` would take
        it, one after the other; :attr:`touched`/:attr:`answered` are reset and set for this call."""
        n = len(msgs)
        if n > self._code.shape[0]:
            self._stage = np.zeros((2 * n, self._stage.shape[1]))
            self._code = np.zeros(2 * n, np.int64)
        ids = np.array([m.arbitration_id for m in msgs], np.int64)
        other = np.array([m.is_extended_id or m.is_remote_frame or m.is_error_frame for m in msgs], np.int64)
        datas = [m.data for m in msgs]
        lengths = np.array([len(d) for d in datas], np.int64)
        payload = np.frombuffer(b"".join(datas), np.uint8)
        lc, lost = self.last_counter, self.lost
        checkers = self._checkers  # a frame fed through RxTable.feed since the last call: their state
        lc[self._checked] = [c.last_counter for c in checkers]
        lost[self._checked] = [c.lost for c in checkers]
        self.touched[:] = False
        self.answered[:] = False
        code, stage = self._code, self._stage
        self._decode(ids, other, lengths, payload, expected_echo, max_lag)
        slot_of_id, rxs = self._slot_list, self.rx
        lc_l, lost_l = lc.tolist(), lost.tolist()
        for j, c in enumerate(code[:n].tolist()):
            msg = msgs[j]
            if c == RX_OTHER:
                fallback(msg)
                continue
            m = slot_of_id[msg.arbitration_id]
            rx = rxs[m]
            rx.frames += 1
            if c <= RX_INITIAL:
                rx.usable += 1
                rx.last_valid_ns = t_ns
                rx.last_fault = None
            else:
                if c == RX_ECHO:
                    text = rx.validator(stage[j, : self._n_sig_list[m]]) if rx.validator is not None else None
                    if text is None:  # the validator and the compiled echo rule disagree: a bug, never silent
                        raise RuntimeError(f"{rx.info.name}: echo check refused a frame its validator accepts")
                    rx.rejected += 1
                else:
                    text = FAULT_TEXT[E2eStatus(c)]
                rx.faults[text] += 1
                rx.last_fault = text
            checker = rx.checker
            if checker is not None:
                checker.last_counter = lc_l[m]
                checker.lost = lost_l[m]

    def warm_up(self) -> None:
        """Compile/load :func:`decode_frames` (no frame: nothing changes)."""
        none = np.zeros(0, np.int64)
        self._decode(none, none, none, np.frombuffer(b"", np.uint8), -1, 0)  # read-only, as in feed

    def _decode(
        self,
        ids: np.ndarray,
        other: np.ndarray,
        lengths: np.ndarray,
        payload: np.ndarray,
        expected_echo: int,
        max_lag: int,
    ) -> None:
        decode_frames(
            self.slot_of_id,
            ids,
            other,
            lengths,
            payload,
            self.n_sig,
            self.start,
            self.length,
            self.scale,
            self.offset,
            self.sign,
            self.dlc,
            self.seed,
            self.max_delta,
            self.last_counter,
            self.lost,
            CRC_TABLE,
            self.echo_sig,
            expected_echo,
            max_lag,
            self.values,
            self._stage,
            self.sink_row,
            self.sink,
            self.touched,
            self.answered,
            self._code,
        )
