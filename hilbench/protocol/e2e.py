"""End-to-end protection of bench frames: CRC-8/AUTOSAR + 4-bit alive counter.

Shared by the PC side and the BCU emulators, so both compute exactly the same bytes.

Layout (every message with a non-zero ``HbDataId`` attribute in the DBC):

* byte 0: ``CRC8``; low nibble of byte 1: ``AliveCounter`` (0..15, +1 per frame, wraps);
* CRC-8/AUTOSAR: polynomial 0x2F, init 0xFF, xorout 0xFF, not reflected
  (catalogue check value ``crc(b"123456789") == 0xDF``);
* the CRC runs over the data ID low byte, the data ID high byte, then payload bytes
  ``1 .. DLC-1`` (everything except the CRC byte itself).

Receivers classify each frame (:class:`E2eStatus`): a bad CRC, a repeated counter
(``FROZEN``) or a jump of more than ``max_delta`` (``SKIPPED``) make the frame unusable
as data.  As in the AUTOSAR E2E profiles (MaxDeltaCounter), a jump of 2..``max_delta``
means ``delta − 1`` lost frames: the frame is usable and the loss is counted
(:attr:`E2eChecker.lost`), so two consecutive corrupted frames are lost frames, not a
safe-state trip.  After a skip the checker re-synchronises on the received counter, so
one out-of-sequence frame costs one discarded frame, not an alarm (alarms are
:mod:`hilbench.protocol.supervision`'s job).

Fault injection (CANoe ``ILNodeDisturbCounter``/``ILNodeDisturbChecksum`` style) is on
the sender: :meth:`E2eSender.inject` with ``freeze`` (the previous counter repeats), ``skip``
(``gap`` counter values left out, default 1) or ``corrupt_crc`` (CRC byte inverted), for ``count`` frames (-1: until
cleared).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

__all__ = [
    "CRC_POLY",
    "CRC_INIT",
    "CRC_XOROUT",
    "crc8_autosar",
    "frame_crc",
    "crc_seed",
    "seeded_crc",
    "E2eStatus",
    "E2eSender",
    "E2eChecker",
    "Disturbance",
]

CRC_POLY = 0x2F
CRC_INIT = 0xFF
CRC_XOROUT = 0xFF
COUNTER_MODULO = 16


def _make_table(poly: int) -> tuple[int, ...]:
    table = []
    for byte in range(256):
        crc = byte
        for _ in range(8):
            crc = ((crc << 1) ^ poly) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
        table.append(crc)
    return tuple(table)


_TABLE = _make_table(CRC_POLY)


def crc8_autosar(data: bytes | bytearray, start: int = 0) -> int:
    """CRC-8/AUTOSAR of ``data[start:]`` (init 0xFF, xorout 0xFF)."""
    crc = CRC_INIT
    table = _TABLE
    for i in range(start, len(data)):
        crc = table[crc ^ data[i]]
    return crc ^ CRC_XOROUT


def crc_seed(data_id: int) -> int:
    """The CRC register after the data ID's two bytes (low, high): the same for every frame of a message."""
    crc = _TABLE[CRC_INIT ^ (data_id & 0xFF)]
    return _TABLE[crc ^ ((data_id >> 8) & 0xFF)]


def seeded_crc(seed: int, data: bytes | bytearray) -> int:
    """:func:`frame_crc` from :func:`crc_seed` of the data ID: ``data[1:]`` only."""
    table = _TABLE
    crc = seed
    for b in data[1:]:
        crc = table[crc ^ b]
    return crc ^ CRC_XOROUT


def frame_crc(data_id: int, data: bytes | bytearray) -> int:
    """CRC of a frame: data ID (low, high byte) then ``data[1:]``."""
    return seeded_crc(crc_seed(data_id), data)


class E2eStatus(enum.IntEnum):
    OK = 0
    INITIAL = 1
    """First frame seen (or first after a re-sync); CRC good, usable."""
    CRC_ERROR = 2
    FROZEN = 3
    SKIPPED = 4
    WRONG_LENGTH = 5

    @property
    def usable(self) -> bool:
        return self in (E2eStatus.OK, E2eStatus.INITIAL)


@dataclass(slots=True)
class Disturbance:
    mode: str  # "freeze" | "skip" | "corrupt_crc"
    count: int = -1
    gap: int = 1


class E2eSender:
    """Writes counter and CRC into outgoing frames of one message."""

    __slots__ = ("data_id", "counter", "_disturb", "_seed")

    MODES = ("freeze", "skip", "corrupt_crc")

    def __init__(self, data_id: int, first_counter: int = 0) -> None:
        self.data_id = data_id
        self._seed = crc_seed(data_id)
        self.counter = first_counter % COUNTER_MODULO
        self._disturb: Disturbance | None = None

    def inject(self, mode: str, count: int = -1, gap: int = 1) -> None:
        """Disturb the next ``count`` frames (-1: until :meth:`clear`); ``skip`` leaves ``gap`` values out."""
        if mode not in self.MODES:
            raise ValueError(f"disturbance mode: expected one of {', '.join(self.MODES)}, got {mode!r}")
        if not 1 <= gap < COUNTER_MODULO - 1:
            raise ValueError(f"gap: expected 1..{COUNTER_MODULO - 2}, got {gap}")
        self._disturb = Disturbance(mode, count, gap)

    def clear(self) -> None:
        self._disturb = None

    def protect(self, data: bytearray) -> None:
        """Set counter and CRC of ``data`` in place, then advance the counter.

        Under ``freeze`` the frame repeats the previous frame's counter, under ``skip``
        one counter value is left out, under ``corrupt_crc`` the CRC byte is inverted.
        """
        c = self.counter
        nxt = c + 1
        d = self._disturb
        corrupt = False
        if d is not None:
            if d.mode == "freeze":
                c = (c - 1) % COUNTER_MODULO
                nxt = self.counter
            elif d.mode == "skip":
                c = (c + d.gap) % COUNTER_MODULO
                nxt = c + 1
            else:
                corrupt = True
            if d.count > 0:
                d.count -= 1
                if d.count == 0:
                    self._disturb = None
        data[1] = (data[1] & 0xF0) | c
        crc = seeded_crc(self._seed, data)
        data[0] = crc ^ 0xFF if corrupt else crc
        self.counter = nxt % COUNTER_MODULO


class E2eChecker:
    """Checks CRC and counter continuity of one received message."""

    __slots__ = ("data_id", "dlc", "max_delta", "last_counter", "lost", "_seed")

    def __init__(self, data_id: int, dlc: int, max_delta: int = 1) -> None:
        if not 1 <= max_delta < COUNTER_MODULO - 1:
            raise ValueError(f"max_delta: expected 1..{COUNTER_MODULO - 2}, got {max_delta}")
        self.data_id = data_id
        self._seed = crc_seed(data_id)
        self.dlc = dlc
        self.max_delta = max_delta
        self.last_counter = -1
        self.lost = 0
        """Frames lost inside accepted counter jumps (delta − 1 each)."""

    def reset(self) -> None:
        self.last_counter = -1

    def check(self, data: bytes | bytearray) -> E2eStatus:
        if len(data) != self.dlc:
            return E2eStatus.WRONG_LENGTH
        if seeded_crc(self._seed, data) != data[0]:
            return E2eStatus.CRC_ERROR
        counter = data[1] & 0x0F
        last = self.last_counter
        self.last_counter = counter
        if last < 0:
            return E2eStatus.INITIAL
        delta = (counter - last) % COUNTER_MODULO
        if delta == 0:
            return E2eStatus.FROZEN
        if delta > self.max_delta:
            return E2eStatus.SKIPPED
        self.lost += delta - 1
        return E2eStatus.OK
