"""Fast reader and writer for candump ``-L`` log lines (``.log``, as canplayer reads them).

Grammar (can-utils ``lib.c``)::

    (<sec>.<usec>) <iface> <frame> [R|T]
    <frame> = <id>#<hex data>[_<raw dlc>]      classic CAN (0..8 bytes)
            | <id>#R[<dlc>[_<raw dlc>]]         remote frame
            | <id>##<flags><hex data>           CAN FD (flags: 1 = BRS, 2 = ESI)
    <id>    = 3 hex digits (11-bit) | 8 hex digits (29-bit; 0x20000000 set = error frame)

python-can's generic reader costs ~10 µs per line; this one ~1 µs, which the
``replay --decode`` performance goal needs.  It also keeps what python-can's
reader drops: the class bits and data of every error frame, and rejects lines
that python-can would misread (bad hex, over-long data, IDs out of range).
The raw DLC suffix ``_<dlc>`` of classic frames is accepted and not kept.
Blank lines are skipped; anything else that does not parse is reported.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from pathlib import Path

from hilbench.errors import ReplayError
from hilbench.replay.badinput import BadInput
from hilbench.transport.frames import (
    CAN_ERR_FLAG,
    FD_LENGTHS,
    FLAG_BRS,
    FLAG_ERROR,
    FLAG_ESI,
    FLAG_FD,
    FLAG_REMOTE,
    FLAG_RX,
    Frame,
)

MAX_LINE_CHARS = 1 << 16
"""Longest line read: a longer one is binary data, rejected before it fills memory."""
CAN_EFF_MASK = 0x1FFFFFFF
CAN_SFF_MASK = 0x7FF
_RX = FLAG_RX


class _Malformed(ValueError):
    """Internal: a line does not follow the grammar (reason in args[0])."""


def _special(payload: str) -> tuple[int, bytes, int]:
    """Remote, CAN FD and raw-DLC frames: returns (flags, data, dlc)."""
    if payload[:1] == "#":
        if len(payload) < 2:
            raise _Malformed("CAN FD frame without flags digit")
        if payload[1] == "#":
            raise _Malformed("CAN XL frames are not supported")
        fd_flags = int(payload[1], 16)
        data = bytes.fromhex(payload[2:])
        if len(data) not in FD_LENGTHS:
            raise _Malformed(f"{len(data)} data bytes is not a CAN FD length")
        flags = FLAG_FD | (FLAG_BRS if fd_flags & 1 else 0) | (FLAG_ESI if fd_flags & 2 else 0)
        return flags, data, len(data)
    if payload[:1] in ("R", "r"):
        dlc_text = payload[1:].split("_", 1)[0]
        dlc = int(dlc_text, 16) if dlc_text else 0
        if dlc > 8:
            raise _Malformed(f"remote frame DLC {dlc} > 8")
        return FLAG_REMOTE, b"", dlc
    data_text, _, raw_dlc = payload.partition("_")
    data = bytes.fromhex(data_text)
    if len(data) != 8 or len(raw_dlc) != 1 or int(raw_dlc, 16) < 9:
        raise _Malformed("raw DLC suffix '_<9..F>' needs exactly 8 data bytes")
    return 0, data, 8


def _parse_id(hid: str) -> tuple[int, bool, int]:
    """(arbitration id, extended, extra flags) from the ID digits."""
    aid = int(hid, 16)
    if len(hid) > 3:
        if len(hid) > 8 or aid > CAN_ERR_FLAG | CAN_EFF_MASK:  # RTR/EFF flag bits are no part of an ID
            raise _Malformed(f"ID {hid} is beyond 29 bits (expected 3 or 8 hex digits, at most 1FFFFFFF)")
        if aid & CAN_ERR_FLAG:
            return aid & CAN_EFF_MASK, True, FLAG_ERROR
        if aid > CAN_EFF_MASK:
            raise _Malformed(f"29-bit ID {hid} out of range")
        return aid, True, 0
    if aid > CAN_SFF_MASK:
        raise _Malformed(f"11-bit ID {hid} out of range")
    return aid, False, 0


def iter_candump(
    lines: Iterable[str], path: Path | str, bad: BadInput, *, need_frames: bool = False
) -> Iterator[Frame]:
    """Frames of a candump ``-L`` text, in file order; ``pos`` = line number.

    Reports (through ``bad``) malformed lines, a last line cut short (no end of
    line), timestamps that are not finite or go backwards and IDs beyond 29 bits.
    A line of :data:`MAX_LINE_CHARS` without an end of line (read with that cap) is
    binary data: :class:`ReplayError`.  ``need_frames``: a text without a single
    frame (empty, or every line bad) is a :class:`ReplayError` too.
    """
    fromhex = bytes.fromhex
    prev_t = float("-inf")
    lineno = 0
    for lineno, line in enumerate(lines, 1):
        try:
            if line[-1] != "\n":
                if len(line) >= MAX_LINE_CHARS:
                    raise ReplayError(
                        f"{path}: line {lineno}: longer than {MAX_LINE_CHARS} characters: "
                        "not a candump log (binary data?)"
                    )
                bad.bad(path, f"line {lineno}", "truncated", "last line has no end of line")
                continue
            if line[0] != "(":
                if line.isspace():
                    continue
                raise _Malformed("expected '(<seconds>)' at the start")
            rp = line.index(")")
            t = float(line[1:rp])
            if t - t != 0.0:  # nan or inf (float() reads both)
                raise _Malformed(f"timestamp {line[1:rp]!r} is not a finite number")
            parts = line[rp + 1 :].split()
            n_parts = len(parts)
            if n_parts == 2:
                flags = _RX
            elif n_parts == 3 and parts[2] in ("R", "T", "r", "t"):
                flags = _RX if parts[2] in ("R", "r") else 0
            else:
                raise _Malformed("expected '<interface> <id>#<data> [R|T]' after the timestamp")
            hid, sep, payload = parts[1].partition("#")
            if not sep or not hid:
                raise _Malformed("frame is not '<id>#<data>'")
            if len(hid) == 3:  # the common 11-bit case inline
                aid, ext, err = int(hid, 16), False, 0
                if aid > CAN_SFF_MASK:
                    raise _Malformed(f"11-bit ID {hid} out of range")
            else:
                aid, ext, err = _parse_id(hid)
            if payload[:1] in ("#", "R", "r") or "_" in payload:
                extra, data, dlc = _special(payload)
                flags |= extra
            else:
                data = fromhex(payload)
                dlc = len(data)
                if dlc > 8 and not err:
                    raise _Malformed(f"{dlc} data bytes in a classic CAN frame (use '##' for CAN FD)")
            flags |= err
            chan = parts[0]
        except _Malformed as e:
            bad.bad(path, f"line {lineno}", "malformed line", f"{e.args[0]}: {line.strip()[:80]!r}")
            continue
        except ValueError:
            bad.bad(
                path,
                f"line {lineno}",
                "malformed line",
                f"expected '(<seconds>) <interface> <id>#<hex data>': {line.strip()[:80]!r}",
            )
            continue
        if t < prev_t:
            bad.bad(
                path,
                f"line {lineno}",
                "timestamp backwards",
                f"{t:.6f} s is before the previous frame's {prev_t:.6f} s",
            )
            continue
        prev_t = t
        yield (t, aid, ext, flags, data, dlc, int(chan) if chan.isdigit() else chan, lineno)
    if need_frames and prev_t == float("-inf"):
        raise ReplayError(
            f"{path}: no CAN frames in {lineno} lines (expected candump -L lines '(<seconds>) "
            "<interface> <id>#<hex data>')"
        )
