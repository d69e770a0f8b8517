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
from hilbench.replay.numtext import MAX_MAGNITUDE, fixed_text

_COMMA = ord(",")
_POW10F = np.array([10.0**n for n in range(19)])  # exact doubles up to 10**18 (10**22 is the last)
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


@dataclass(frozen=True, slots=True)
class _Fixed:
    """A signal's cells as fixed-point text: value = (raw * s + o) / 10**n, sign of ``raw * fs + fo``."""

    s: int
    o: int
    n: int
    float_sign: bool  # the sign of the float64 ``raw * fs + fo`` (as cantools computes it) is the text's
    fs: float
    fo: float


_FIXED_BOUND = 1 << 48  # |value| * 10**n below this: the float64 value rounds to the exact decimal


def _fixed(p: _Plan) -> _Fixed | None:
    """How a plain integer signal's cells are written by :func:`~hilbench.replay.numtext.fixed_text`
    with the text of its format spec (None: another text, e.g. shortest repr of an odd scale)."""
    if p.ieee or p.length > 59:  # magnitudes within numtext.MAX_MAGNITUDE
        return None
    top = 1 << p.length
    if p.scale is None:
        return _Fixed(1, 0, 0, False, 1.0, 0.0)
    if type(p.scale) is int and type(p.offset) is int:
        if top * abs(p.scale) + abs(p.offset) > MAX_MAGNITUDE:
            return None
        return _Fixed(p.scale, p.offset, 0, False, 1.0, 0.0)
    if not p.spec.startswith("."):
        return None  # shortest repr
    n = int(p.spec[1:-1])
    s, o = round(p.scale * 10**n), round(p.offset * 10**n)
    if float(p.scale) != float(f"{s}e-{n}") or float(p.offset) != float(f"{o}e-{n}"):
        return None
    if (top * abs(p.scale) + abs(p.offset)) * 10**n >= _FIXED_BOUND:
        return None
    return _Fixed(s, o, n, True, float(p.scale), float(p.offset))


class CellTable:
    """The cells of many frames of many plain messages at once: one numpy pass over every cell of a
    block (no loop over messages or frames), the text written by :func:`~hilbench.replay.numtext.fixed_text`.

    Messages are added with :meth:`add` (those whose every signal is integer or short-decimal
    scaled; others return False and keep :class:`BatchDecoder`).  The text of a cell is that of
    :func:`~hilbench.replay.fastdecode.cells_function`: ``format(raw * scale + offset, ".Nf")`` of
    the float64 cantools computes equals the exact decimal ``(raw * S + O) / 10**N`` for values
    below ``2**48 / 10**N`` (the float is within 1e-15 relative), and its sign (``-0.0``) is taken
    from that float.
    """

    def __init__(self) -> None:
        self._params: list[tuple[Any, ...]] = []
        self._first: list[int] = []
        self._k: list[int] = []
        self._frozen: tuple[np.ndarray, ...] | None = None

    def add(self, msg: DbcMessage) -> int | None:
        """The slot of ``msg`` in the table, or None when its cells need another path."""
        plans = _plan(msg)
        if plans is None or not plans:
            return None
        fixed = [f for p in plans if (f := _fixed(p)) is not None]
        if len(fixed) < len(plans):
            return None
        slot = len(self._first)
        self._first.append(len(self._params))
        self._k.append(len(plans))
        for p, f in zip(plans, fixed, strict=True):
            sext = 64 - p.length if p.signed else 0
            self._params.append((p.big, p.shift, p.mask, sext, f.s, f.o, f.n, f.float_sign, f.fs, f.fo))
        self._frozen = None
        return slot

    def _arrays(self) -> tuple[np.ndarray, ...]:
        if self._frozen is None:
            cols = list(zip(*self._params, strict=True)) if self._params else [()] * 10
            types = (bool, np.uint64, np.uint64, np.uint64, np.int64, np.int64, np.int64, bool, np.float64, np.float64)
            arrays = [np.array(c, dtype=t) for c, t in zip(cols, types, strict=True)]
            self._frozen = (
                *arrays,
                np.array(self._first, dtype=np.int64),
                np.array(self._k, dtype=np.int64),
            )
        return self._frozen

    def k(self, slots: np.ndarray) -> np.ndarray:
        """Cells per frame of messages ``slots``."""
        k: np.ndarray = self._arrays()[11][slots]
        return k

    def _fixed(self, data: np.ndarray, slots: np.ndarray) -> tuple[np.ndarray, ...]:
        """Per cell of the frames (frame by frame, signals in DBC order): the fixed-point value
        ``x`` (int64, the cell is ``x / 10**dec``), ``dec``, whether its text is negative, its frame
        and its signal's index in the message."""
        big, shift, mask, sext, s, o, dec, fsign, fs, fo, first, ks = self._arrays()
        n = len(slots)
        k = ks[slots]
        total = int(k.sum())
        row_first = np.cumsum(k) - k
        frame = np.repeat(np.arange(n), k)
        j = np.arange(total) - np.repeat(row_first, k)
        sig = np.repeat(first[slots], k) + j
        words = np.ascontiguousarray(data).reshape(n, 8)
        le = words.view("<u8")[:, 0].astype(np.uint64)
        be = words.view(">u8")[:, 0].astype(np.uint64)
        raw = (np.where(big[sig], be[frame], le[frame]) >> shift[sig]) & mask[sig]
        e = sext[sig]
        ints = (raw << e).view(np.int64) >> e.astype(np.int64)
        x = ints * s[sig] + o[sig]
        negative = x < 0
        floats = np.flatnonzero(fsign[sig])
        if floats.size:
            fsig = sig[floats]
            negative[floats] = np.signbit(ints[floats].astype(np.float64) * fs[fsig] + fo[fsig])
        return x, dec[sig], negative, frame, j

    def values(self, data: np.ndarray, slots: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The cells of :meth:`cells` as numbers: per cell (its frame, its signal's index in the
        message, the int64 value, the float64 value), the float the nearest to the cell's decimal
        text (``|x| / 10**dec`` is one correctly rounded division of exact doubles, ``|x| < 2**48``;
        the sign, ``-0.0`` included, the text's) and the int the text's for integer signals
        (``dec = 0``, any float column's int is not used)."""
        x, dec, negative, frame, j = self._fixed(data, slots)
        floats = np.abs(x).astype(np.float64) / _POW10F[dec]
        np.negative(floats, out=floats, where=negative)
        return frame, j, x, floats

    def cells(self, data: np.ndarray, slots: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``data``: (n, 8) uint8 payloads (zero-padded), ``slots``: their messages.  Returns (text of all
        cells, each followed by a comma; per frame the offset of its cells in it and their length
        ``"v1,...,vk"`` without the last comma)."""
        n = len(slots)
        k = self._arrays()[11][slots]
        row_first = np.cumsum(k) - k
        x, dec, negative, _frame, _j = self._fixed(data, slots)
        blob, length = fixed_text(np.abs(x), dec, negative, sep=_COMMA)
        ends = np.cumsum(length + 1)
        row_end = ends[row_first + k - 1] - 1  # the last cell's comma
        row_start = np.empty(n, dtype=np.int64)
        row_start[0:1] = 0
        row_start[1:] = ends[row_first[1:] - 1]
        return blob, row_start, row_end - row_start
