"""Batch decoding of a plain DBC message with numpy: payloads of many frames -> one text column per signal.

The per-frame generated decoders of :mod:`hilbench.replay.fastdecode` cost a few µs per
frame in Python; here the frames of one message in a batch are decoded together: the
payloads (all ``msg.length`` bytes) are joined and viewed as one ``uint64`` per frame in
each byte order (zero-padded to 8 bytes), every signal is extracted with one shift and
mask over the whole batch, sign-extended, reinterpreted (IEEE float) and scaled with
the same operations as cantools (``raw * scale + offset``: int arithmetic where scale and
offset are ints, float64 where either is a float, as Python does), then printed with the
signal's format spec of :func:`~hilbench.replay.fastdecode.format_spec` (the cells of
the generated decoders, character for character).

:func:`batch_decoder` returns None where this does not apply (multiplexed messages,
containers, messages cantools refuses, payloads over 8 bytes, conversions other than
identity/linear, scaled signals too wide for exact float64 arithmetic): those keep the
per-frame path.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from cantools.database.can.message import Message as DbcMessage
from cantools.database.conversion import IdentityConversion, LinearConversion, LinearIntegerConversion

from hilbench.replay.fastdecode import format_spec, refusal

_EXACT_BITS = 52  # a scaled raw value of at most this many bits is exact in float64 and int64 products


@dataclass(frozen=True, slots=True)
class _Plan:
    big: bool  # extract from the big-endian view
    shift: int
    mask: int
    length: int
    signed: bool
    ieee: int  # 0, 32 or 64: IEEE float signal of that width
    scale: int | float | None  # None: identity
    offset: int | float
    spec: str  # format spec of its cells


def _plan(msg: DbcMessage) -> list[_Plan] | None:
    if msg.is_multiplexed() or msg.is_container or msg.length > 8 or msg.length < 1 or refusal(msg) is not None:
        return None
    plans = []
    for sig in msg.signals:
        if sig.byte_order == "little_endian":
            shift, big = sig.start, False
        else:
            msb = 8 * (sig.start // 8) + (7 - sig.start % 8)
            shift, big = 64 - msb - sig.length, True  # in the zero-padded 8-byte big-endian view
        lo = 0 if not big else 64 - 8 * msg.length
        if shift < lo or shift + sig.length > (8 * msg.length if not big else 64) or sig.length > 64:
            return None
        ieee = 0
        if sig.is_float:
            if sig.length not in (32, 64):
                return None
            ieee = sig.length
        base = getattr(sig.conversion, "_conversion", sig.conversion)
        scale: int | float | None
        offset: int | float = 0
        if isinstance(base, IdentityConversion):
            scale = None
        elif isinstance(base, (LinearIntegerConversion, LinearConversion)):
            scale, offset = base.scale, base.offset
            if type(scale) not in (int, float) or type(offset) not in (int, float):
                return None
            if not ieee and sig.length > _EXACT_BITS:
                return None
            if type(scale) is int and type(offset) is int and abs(scale) > 1 << 8:
                return None  # int64 products stay far from overflow
        else:
            return None
        if sig.length == 64 and not sig.is_signed and not ieee:
            return None  # values beyond int64
        plans.append(
            _Plan(big, shift, (1 << sig.length) - 1, sig.length, sig.is_signed, ieee, scale, offset, format_spec(sig))
        )
    return plans


class BatchDecoder:
    """``cells(payloads)`` -> per payload its cells ``"v1,...,vk"`` (``msg.signals`` order), as
    :func:`~hilbench.replay.fastdecode.cells_function` writes them."""

    def __init__(self, msg: DbcMessage, plans: list[_Plan]) -> None:
        self.length = msg.length
        k = len(plans)
        self.big = np.array([p.big for p in plans])[None, :]
        self.shift = np.array([p.shift for p in plans], dtype=np.uint64)[None, :]
        self.mask = np.array([p.mask for p in plans], dtype=np.uint64)[None, :]
        # sign extension by shifting the sign bit to bit 63 and back (0 for unsigned signals)
        self.sext = np.array([64 - p.length if p.signed else 0 for p in plans], dtype=np.uint64)[None, :]
        self.ieee = [(j, p.ieee, p) for j, p in enumerate(plans) if p.ieee]
        ints = [j for j, p in enumerate(plans) if not p.ieee]
        self.identity = [j for j in ints if plans[j].scale is None]
        linear = [j for j in ints if plans[j].scale is not None]
        self.int_linear = [j for j in linear if type(plans[j].scale) is int and type(plans[j].offset) is int]
        self.float_linear = [j for j in linear if j not in self.int_linear]

        def consts(cols: list[int], kind: type) -> tuple[np.ndarray, np.ndarray]:
            dtype = np.int64 if kind is int else np.float64
            scale = np.array([plans[j].scale for j in cols], dtype=dtype)[None, :]
            return scale, np.array([plans[j].offset for j in cols], dtype=dtype)[None, :]

        self.int_consts = consts(self.int_linear, int)
        self.float_consts = consts(self.float_linear, float)
        self.format = ",".join("{" + (":" + p.spec if p.spec else "") + "}" for p in plans).format
        self.k = k

    def packed(self, payloads: list[bytes]) -> tuple[np.ndarray, np.ndarray]:
        """The cells of every payload as (uint8 bytes of the rows one after the other, length of each)."""
        texts = self.cells(payloads)
        blob = "".join(texts).encode()
        return np.frombuffer(blob, dtype=np.uint8), np.fromiter(map(len, texts), dtype=np.int64, count=len(texts))

    def _raw(self, payloads: list[bytes]) -> tuple[np.ndarray, np.ndarray]:
        n, length = len(payloads), self.length
        raw8 = np.frombuffer(b"".join(payloads), dtype=np.uint8).reshape(n, length)
        if length < 8:
            padded = np.zeros((n, 8), dtype=np.uint8)
            padded[:, :length] = raw8
            raw8 = padded
        le = raw8.view("<u8").astype(np.uint64)
        be = raw8.view(">u8").astype(np.uint64)
        raw = (np.where(self.big, be, le) >> self.shift) & self.mask  # (n, k)
        return raw, (raw << self.sext).view(np.int64) >> self.sext.astype(np.int64)

    def cells(self, payloads: list[bytes]) -> list[str]:
        raw, ints = self._raw(payloads)
        cols: list[list[Any]] = [[]] * self.k
        if self.identity:
            for j, col in zip(self.identity, ints[:, self.identity].T.tolist(), strict=True):
                cols[j] = col
        if self.int_linear:
            scale, offset = self.int_consts
            for j, col in zip(self.int_linear, (ints[:, self.int_linear] * scale + offset).T.tolist(), strict=True):
                cols[j] = col
        if self.float_linear:
            scale, offset = self.float_consts
            values = ints[:, self.float_linear].astype(np.float64) * scale + offset
            for j, col in zip(self.float_linear, values.T.tolist(), strict=True):
                cols[j] = col
        for j, width, p in self.ieee:
            bits = raw[:, j]
            with np.errstate(invalid="ignore"):  # NaN payloads widen to NaN, as struct.unpack gives them
                values = (
                    bits.astype(np.uint32).view(np.float32).astype(np.float64) if width == 32 else bits.view(np.float64)
                )
                if p.scale is not None:
                    values = values * p.scale + p.offset
            cols[j] = values.tolist()
        return list(map(self.format, *cols))


def batch_decoder(msg: DbcMessage) -> BatchDecoder | None:
    """The batch decoder of a plain message of at most 8 bytes, or None (see the module doc)."""
    plans = _plan(msg)
    return None if plans is None else BatchDecoder(msg, plans)
