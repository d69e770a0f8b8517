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

import gzip
import zlib
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import BinaryIO

import numpy as np

from hilbench.errors import ReplayError
from hilbench.replay.badinput import BadInput
from hilbench.replay.frameblock import FrameBlock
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
_NL = ord("\n")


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


def _line_frame(line: str, lineno: int) -> Frame | None:
    """The frame of one complete line (with its end of line); None for a blank line.

    :raises _Malformed: (reason) the line does not follow the grammar.
    :raises ValueError: a field that does not parse (bad hex, bad number).
    """
    if line[0] != "(":
        if line.isspace():
            return None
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
        data = bytes.fromhex(payload)
        dlc = len(data)
        if dlc > 8 and not err:
            raise _Malformed(f"{dlc} data bytes in a classic CAN frame (use '##' for CAN FD)")
    flags |= err
    chan = parts[0]
    return tuple.__new__(Frame, (t, aid, ext, flags, data, dlc, int(chan) if chan.isdigit() else chan, lineno))


def _problem(line: str, lineno: int) -> tuple[Frame | None, tuple[str, str] | None]:
    """(frame or None, None) of a complete line, or (None, (kind, detail)) when it is malformed."""
    try:
        return _line_frame(line, lineno), None
    except ValueError as e:  # _Malformed too
        return None, _malformed(e, line)


def _malformed(e: ValueError, line: str) -> tuple[str, str]:
    """(kind, detail) of a malformed line."""
    what = e.args[0] if isinstance(e, _Malformed) else "expected '(<seconds>) <interface> <id>#<hex data>'"
    return "malformed line", f"{what}: {line.strip()[:80]!r}"


def _too_long(path: Path | str, lineno: int) -> ReplayError:
    return ReplayError(
        f"{path}: line {lineno}: longer than {MAX_LINE_CHARS} characters: not a candump log (binary data?)"
    )


def _backwards(t: float, prev_t: float) -> tuple[str, str]:
    return "timestamp backwards", f"{t:.6f} s is before the previous frame's {prev_t:.6f} s"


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
    prev_t = float("-inf")
    lineno = 0
    for lineno, line in enumerate(lines, 1):
        if line[-1] != "\n":
            if len(line) >= MAX_LINE_CHARS:
                raise _too_long(path, lineno)
            bad.bad(path, f"line {lineno}", "truncated", "last line has no end of line")
            continue
        try:
            frame = _line_frame(line, lineno)
        except ValueError as e:  # _Malformed too
            bad.bad(path, f"line {lineno}", *_malformed(e, line))
            continue
        if frame is None:
            continue
        if frame.t_s < prev_t:
            bad.bad(path, f"line {lineno}", *_backwards(frame.t_s, prev_t))
            continue
        prev_t = frame.t_s
        yield frame
    if need_frames and prev_t == float("-inf"):
        raise ReplayError(
            f"{path}: no CAN frames in {lineno} lines (expected candump -L lines '(<seconds>) "
            "<interface> <id>#<hex data>')"
        )


# --- bulk reader: the lines of a chunk parsed with numpy (the decoder's blocks) ---

CHUNK_BYTES = 1 << 19
"""Bytes read at once by :func:`candump_blocks` (~14,000 lines of 8-byte frames)."""
_HEX = np.full(256, 255, dtype=np.uint8)
for _i, _c in enumerate(b"0123456789abcdef"):
    _HEX[_c] = _i
for _i, _c in enumerate(b"ABCDEF"):
    _HEX[_c] = 10 + _i
_DIGIT = np.full(256, 255, dtype=np.uint8)
_DIGIT[ord("0") : ord("9") + 1] = np.arange(10, dtype=np.uint8)
_RT = np.zeros(256, dtype=np.int8)  # direction letter: 1 received, 2 transmitted
_RT[[ord("R"), ord("r")]] = 1
_RT[[ord("T"), ord("t")]] = 2
_POW10 = 10.0 ** np.arange(23)
_POW10_INT = 10 ** np.arange(19, dtype=np.int64)
_T_DIGITS = 16  # timestamp digits read as one integer (and below 2**53: digits / 10**frac is float(text))


def _gather(buf: np.ndarray, start: np.ndarray, length: np.ndarray, width: int, table: np.ndarray) -> np.ndarray:
    """(lines, width) values by ``table`` of the ``length[i]`` bytes at ``start[i]``, right-aligned
    (missing leading positions 0; a byte beyond a line's field never read: its value is 0)."""
    col = np.arange(width)
    pad = width - length
    index = start[:, None] + col[None, :] - pad[:, None]
    inside = col[None, :] >= pad[:, None]
    values: np.ndarray = table[buf[np.where(inside, index, 0)]]
    values[~inside] = 0
    return values


def _number(digits: np.ndarray, base: int) -> np.ndarray:
    """int64 value of each row of digit values (most significant first)."""
    weights = base ** np.arange(digits.shape[1] - 1, -1, -1, dtype=np.int64)
    value: np.ndarray = digits.astype(np.int64) @ weights
    return value


def _fast_lines(buf: np.ndarray, starts: np.ndarray, ends: np.ndarray) -> tuple[np.ndarray, ...]:
    """Vector parse of the lines ``buf[starts[i]:ends[i]]`` (no end of line) in the common shape
    ``(<digits>.<digits>) <iface> <3 or 8 hex>#<0..16 hex, even> [R|T]`` with single spaces.

    Returns (ok per line, t, aid, ext, flags, length, data (lines, 8)); lines not ok take the
    per-line parser (:func:`_line_frame`), which also names what is wrong with them."""
    last = np.maximum(ends - 1, starts)
    ok = (ends - starts >= 9) & (buf[starts] == ord("("))

    def nth(char: int, k: int) -> tuple[np.ndarray, np.ndarray]:
        """(number of ``char`` bytes in each line, position of its k-th one or -1)."""
        pos = np.flatnonzero(buf == char)
        a = np.searchsorted(pos, starts)
        count = np.searchsorted(pos, ends) - a
        at = np.where(count > k, pos[np.minimum(a + k, max(pos.size - 1, 0))] if pos.size else -1, -1)
        return count, at

    n_close, close = nth(ord(")"), 0)
    n_space, s1 = nth(ord(" "), 0)
    _, s2 = nth(ord(" "), 1)
    _, s3 = nth(ord(" "), 2)
    n_hash, hash_at = nth(ord("#"), 0)
    n_dot, dot = nth(ord("."), 0)
    direction = _RT[buf[last]]
    three = n_space == 3
    ok &= (n_close == 1) & (s1 == close + 1) & ((n_space == 2) | (three & (s3 == ends - 2) & (direction > 0)))
    ok &= (n_hash == 1) & (s2 > s1 + 1) & (hash_at > s2) & (n_dot >= 1) & (dot < close)
    frame_end = np.where(three, s3, ends)
    id_len = hash_at - s2 - 1
    data_len = frame_end - hash_at - 1
    ok &= ((id_len == 3) | (id_len == 8)) & (data_len >= 0) & (data_len <= 16) & (data_len % 2 == 0)
    int_len = dot - starts - 1
    frac_len = close - dot - 1
    ok &= (int_len >= 1) & (frac_len >= 1) & (int_len + frac_len <= _T_DIGITS)
    if not ok.any():
        return (ok,)
    lines = np.flatnonzero(ok)
    int_len, frac_len, dot = int_len[lines], frac_len[lines], dot[lines]
    int_digits = _gather(buf, starts[lines] + 1, int_len, int(int_len.max()), _DIGIT)
    frac_digits = _gather(buf, dot + 1, frac_len, int(frac_len.max()), _DIGIT)
    good = (int_digits != 255).all(axis=1) & (frac_digits != 255).all(axis=1)
    t_int = _number(int_digits, 10) * _POW10_INT[frac_len] + _number(frac_digits, 10)
    good &= t_int < 1 << 53
    t = t_int.astype(np.float64) / _POW10[frac_len]  # both exact: one rounding, as float(text)
    idl = id_len[lines]
    id_digits = _gather(buf, hash_at[lines] - idl, idl, 8, _HEX)
    good &= (id_digits != 255).all(axis=1)
    aid = _number(id_digits, 16)
    ext = idl == 8
    good &= np.where(ext, aid <= CAN_EFF_MASK, aid <= CAN_SFF_MASK)
    dl = data_len[lines]
    # data left-aligned: gather 16 hex digits starting after '#', zero beyond the line's own
    col16 = np.arange(16)
    inside = col16[None, :] < dl[:, None]
    hex_digits = _HEX[buf[np.where(inside, hash_at[lines, None] + 1 + col16[None, :], 0)]]
    good &= ((hex_digits != 255) | ~inside).all(axis=1)
    hex_digits[~inside] = 0
    data = ((hex_digits[:, 0::2] << 4) | hex_digits[:, 1::2]).astype(np.uint8)
    flags = np.where(three[lines] & (direction[lines] == 2), 0, _RX).astype(np.int64)
    ok[lines] = good
    return ok, t[good], aid[good], ext[good], flags[good], (dl // 2)[good], data[good]


def candump_blocks(
    stream: BinaryIO, path: Path | str, bad: BadInput, *, need_frames: bool = False, piece: int = CHUNK_BYTES
) -> Iterator[FrameBlock]:
    """The frames of a candump ``-L`` file as blocks (one per chunk of lines), checked exactly as
    :func:`iter_candump` checks them, with the same reports in the same order.

    The lines of a chunk in the common shape are parsed together (:func:`_fast_lines`: bytes
    looked up in digit tables, fields gathered by the positions of ``)``, spaces and ``#``;
    timestamps as ``digits / 10**decimals``, which is ``float(text)`` exactly for digits
    below 2**53); every other line (CAN FD, remote, error frames, ``\\r\\n``, anything malformed) by
    the per-line parser.  Timestamps going backwards are found with a running maximum (the last
    accepted time is the maximum of all before it).  ``piece``: bytes per read (less for
    compressed streams, so a cut-off one loses no more lines than the text reader did; the lines
    read before such a stream's error come first).
    """
    prev_t = float("-inf")
    lineno = 0
    carry = b""
    any_frame = False
    pending: BaseException | None = None
    while pending is None:
        pieces: list[bytes] = []
        size = 0
        try:
            while size < CHUNK_BYTES:
                more = stream.read(piece)
                if not more:
                    break
                pieces.append(more)
                size += len(more)
        except (EOFError, zlib.error, gzip.BadGzipFile) as e:  # a cut-off compressed stream: the lines
            pending = e  # read so far first, as the text reader gave them
        if not size:
            break
        data = carry + b"".join(pieces)
        cut = data.rfind(b"\n") + 1
        if cut == 0:
            if len(data) >= MAX_LINE_CHARS and _chars(data) >= MAX_LINE_CHARS:
                raise _too_long(path, lineno + 1)
            carry = data
            continue
        carry = data[cut:]
        block, lineno, prev_t = _chunk(data[:cut], lineno, prev_t, path, bad)
        if block is not None:
            any_frame = True
            yield block
    if pending is not None:
        raise pending
    if carry:
        lineno += 1
        if _chars(carry) >= MAX_LINE_CHARS:
            raise _too_long(path, lineno)
        bad.bad(path, f"line {lineno}", "truncated", "last line has no end of line")
    if need_frames and not any_frame:
        raise ReplayError(
            f"{path}: no CAN frames in {lineno} lines (expected candump -L lines '(<seconds>) "
            "<interface> <id>#<hex data>')"
        )


def _chars(data: bytes) -> int:
    return len(data.decode("utf-8", errors="surrogateescape"))


def _chunk(
    chunk: bytes, lineno: int, prev_t: float, path: Path | str, bad: BadInput
) -> tuple[FrameBlock | None, int, float]:
    """(block of the complete lines of ``chunk``, line number of its last line, last time)."""
    buf = np.frombuffer(chunk, dtype=np.uint8)
    ends = np.flatnonzero(buf == _NL)
    starts = np.empty_like(ends)
    starts[0] = 0
    starts[1:] = ends[:-1] + 1
    n_lines = len(ends)
    for i in np.flatnonzero(ends - starts + 1 >= MAX_LINE_CHARS).tolist():
        if _chars(chunk[starts[i] : ends[i]]) >= MAX_LINE_CHARS:  # the text reader's readline cap
            if i:  # the lines before it are checked (and reported) first
                _chunk(chunk[: starts[i]], lineno, prev_t, path, bad)
            raise _too_long(path, lineno + i + 1)
    fast = _fast_lines(buf, starts, ends)
    ok = fast[0]
    slow_lines = np.flatnonzero(~ok).tolist()
    problems: list[tuple[int, str, str]] = []  # (line number, kind, detail)
    slow_frames: list[tuple[int, Frame]] = []  # (line index, frame)
    for i in slow_lines:
        text = chunk[starts[i] : ends[i] + 1].decode("utf-8", errors="surrogateescape")
        frame, problem = _problem(text, lineno + i + 1)
        if problem is not None:
            problems.append((lineno + i + 1, *problem))
        elif frame is not None:
            slow_frames.append((i, frame))
    fast_lines = np.flatnonzero(ok)
    n_fast = len(fast_lines)
    n = n_fast + len(slow_frames)
    if n_fast:
        _, t, aid, ext, flags, length, data = fast
    else:
        t, aid, ext, flags, length = (np.zeros(0, dtype=d) for d in (np.float64, np.int64, bool, np.int64, np.int64))
        data = np.zeros((0, 8), dtype=np.uint8)
    line_index = fast_lines
    special: dict[int, Frame] = {}
    if slow_frames:
        slow_idx = np.array([i for i, _ in slow_frames], dtype=np.int64)
        slow_block = FrameBlock.of([f for _, f in slow_frames])
        line_index = np.concatenate([fast_lines, slow_idx])
        order = np.argsort(line_index, kind="stable")
        line_index = line_index[order]
        t, aid, ext, flags, length = (
            np.concatenate([a, b])[order]
            for a, b in (
                (t, slow_block.t),
                (aid, slow_block.aid),
                (ext, slow_block.ext),
                (flags, slow_block.flags),
                (length, slow_block.length),
            )
        )
        data = np.concatenate([data, slow_block.data])[order]
        where_slow = np.flatnonzero(order >= n_fast)
        for row, src in zip(where_slow.tolist(), (order[where_slow] - n_fast).tolist(), strict=True):
            special[row] = slow_frames[src][1]
    pos = lineno + 1 + line_index
    if n:
        running = np.maximum.accumulate(np.concatenate([[prev_t], t]))
        before = running[:-1]
        back = t < before
        if back.any():
            for row in np.flatnonzero(back).tolist():
                problems.append((int(pos[row]), *_backwards(float(t[row]), float(before[row]))))
        prev_t = float(running[-1])
    else:
        back = np.zeros(0, dtype=bool)
    if problems:
        problems.sort(key=lambda p: p[0])
        for line, kind, detail in problems:
            bad.bad(path, f"line {line}", kind, detail)
    lineno += n_lines
    if not n or back.all():
        return None, lineno, prev_t
    block = FrameBlock(t=t, aid=aid, ext=ext, flags=flags, length=length, data=data, special=special, pos=pos)
    if back.any():
        block = block.select(np.flatnonzero(~back))
    return block, lineno, prev_t
