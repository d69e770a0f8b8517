"""The frame record every trace reader yields, and its conversion to ``can.Message``.

A frame is a :class:`Frame` named tuple (a tuple, so it still compares equal to a
plain tuple of the same items):

``Frame(t_s, arbitration_id, is_extended_id, flags, data, dlc, channel, pos)``

The per-frame readers build it with ``tuple.__new__(Frame, (...))``: the decode
path handles ~10^5 frames per second, and that skips the keyword-argument
``__new__`` a plain ``Frame(...)`` call goes through (about half the cost).

- ``t_s``: timestamp in seconds as the trace gives it (epoch or relative).
- ``flags``: bit set of ``FLAG_*`` below.
- ``data``: payload bytes (empty for remote frames).
- ``dlc``: ``len(data)`` for data and error frames (readers normalise python-can's
  mix of DLC codes and lengths); for remote frames the requested length.
- ``channel``: as the reader reports it (candump interface name, ASC/BLF 0-based
  channel number, TRC bus number), or ``None``.
- ``pos``: where the frame is in the file (line number for text formats, byte
  offset for BLF); the reader's ``where(pos)`` turns it into words.
"""

from __future__ import annotations

from typing import Final, NamedTuple, TypeAlias

import can

T_S: Final = 0
ARB_ID: Final = 1
IS_EXT: Final = 2
FLAGS: Final = 3
DATA: Final = 4
DLC: Final = 5
CHANNEL: Final = 6
POS: Final = 7

FLAG_FD = 0x01
FLAG_BRS = 0x02
FLAG_ESI = 0x04
FLAG_REMOTE = 0x08
FLAG_ERROR = 0x10
FLAG_RX = 0x20

Channel: TypeAlias = str | int | None


class Frame(NamedTuple):
    """One CAN frame of a trace; the ``*_`` index constants above are its field positions."""

    t_s: float
    arbitration_id: int
    is_extended_id: bool
    flags: int
    data: bytes
    dlc: int
    channel: Channel
    pos: int


#: Valid CAN FD payload lengths.
FD_LENGTHS = frozenset((0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64))


def from_message(msg: can.Message, pos: int) -> Frame:
    flags = (
        (FLAG_FD if msg.is_fd else 0)
        | (FLAG_BRS if msg.bitrate_switch else 0)
        | (FLAG_ESI if msg.error_state_indicator else 0)
        | (FLAG_REMOTE if msg.is_remote_frame else 0)
        | (FLAG_ERROR if msg.is_error_frame else 0)
        | (FLAG_RX if msg.is_rx else 0)
    )
    data = b"" if msg.is_remote_frame else bytes(msg.data)
    dlc = msg.dlc if msg.is_remote_frame else len(data)
    channel: Channel = msg.channel  # type: ignore[assignment]  # python-can allows a sequence; no reader here yields one
    return tuple.__new__(
        Frame, (float(msg.timestamp), msg.arbitration_id, msg.is_extended_id, flags, data, dlc, channel, pos)
    )


def to_message(frame: Frame, timestamp_s: float) -> can.Message:
    """A ``can.Message`` for sending ``frame``, stamped ``timestamp_s``."""
    flags = frame.flags
    remote = bool(flags & FLAG_REMOTE)
    return can.Message(
        timestamp=timestamp_s,
        arbitration_id=frame.arbitration_id,
        is_extended_id=frame.is_extended_id,
        is_remote_frame=remote,
        is_error_frame=bool(flags & FLAG_ERROR),
        is_fd=bool(flags & FLAG_FD),
        bitrate_switch=bool(flags & FLAG_BRS),
        error_state_indicator=bool(flags & FLAG_ESI),
        is_rx=False,
        dlc=frame.dlc,
        data=None if remote else frame.data,
        check=False,
    )


def describe(frame: Frame) -> str:
    """``0x123``/``0x1ABCDEF0x`` style ID text used in messages and summaries."""
    return id_text(frame.arbitration_id, frame.is_extended_id)


def id_text(arbitration_id: int, is_extended: bool) -> str:
    return f"0x{arbitration_id:08X}x" if is_extended else f"0x{arbitration_id:03X}"


#: the error flag of a SocketCAN ID (``CAN_ERR_FLAG``): candump writes error frames with it
CAN_ERR_FLAG = 0x20000000


def format_frame(frame: Frame, channel: str) -> str:
    """One candump ``-L`` line (with end of line) as can-utils writes it (``-x`` direction)."""
    t_s, aid, ext, flags, data, dlc, _ch, _pos = frame
    if flags & FLAG_ERROR:
        head = f"{aid | CAN_ERR_FLAG:08X}#"
        return f"({t_s:.6f}) {channel} {head}{data.hex().upper()}\n"
    head = f"{aid:08X}#" if ext else f"{aid:03X}#"
    direction = " R" if flags & FLAG_RX else " T"
    if flags & FLAG_REMOTE:
        body = f"R{dlc:X}" if dlc else "R"
    elif flags & FLAG_FD:
        fd_flags = (1 if flags & FLAG_BRS else 0) | (2 if flags & FLAG_ESI else 0)
        body = f"#{fd_flags:X}{data.hex().upper()}"
    else:
        body = data.hex().upper()
    return f"({t_s:.6f}) {channel} {head}{body}{direction}\n"
