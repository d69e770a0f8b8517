"""Open any trace python-can reads, by suffix, as a stream of checked frames.

``.log`` (candump -L, fast parser), ``.asc`` (Vector), ``.blf`` (Vector), ``.trc``
(PEAK, versions 1.0-2.1), ``.csv`` (python-can), ``.db`` (python-can SQLite),
``.mf4`` (needs asammdf); each also gzip-compressed as ``<name>.<suffix>.gz``.
Every stream is checked the same way: cut-off files, malformed lines/objects,
timestamps going backwards and data shorter than the DLC are reported through
:class:`BadInput` with the file and the line (or byte offset) - strict by
default, counted and skipped with ``--skip-bad``.  Nothing is held in memory:
each call of :meth:`Trace.frames` streams the file again.
"""

from __future__ import annotations

import gzip
import io
import os
import sqlite3
import zlib
from collections.abc import Callable, Iterator
from contextlib import ExitStack
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import BinaryIO

import can
from can.util import dlc2len

from hilbench.errors import ReplayError
from hilbench.replay.badinput import BadInput
from hilbench.replay.blf import CheckedBLFReader
from hilbench.replay.candump import CHUNK_BYTES, MAX_LINE_CHARS, candump_blocks, iter_candump
from hilbench.replay.formats import FORMATS
from hilbench.replay.frameblock import FrameBlock
from hilbench.replay.pycan import mf4_ready
from hilbench.replay.textformats import (
    CheckedASCReader,
    CheckedCSVReader,
    CheckedTRCReader,
    CountingLines,
)
from hilbench.transport.frames import FLAG_ERROR, Frame, from_message

_TEXT_READERS: dict[str, Callable[..., can.io.generic.MessageReader]] = {
    "asc": CheckedASCReader,
    "trc": CheckedTRCReader,
    "csv": CheckedCSVReader,
}
_BUFFER_BYTES = 1 << 20
_GZ_PIECE = 8192  # bytes per read of a compressed candump stream (as the text reader's)


@dataclass(frozen=True, slots=True)
class Trace:
    """A trace file whose format is known from its suffix."""

    path: Path
    fmt: str
    compressed: bool

    def where(self, pos: int) -> str:
        """Position words for messages: ``line 12`` / ``byte offset 4096`` / ``frame 7``."""
        if self.fmt == "blf":
            return f"byte offset {pos}"
        if self.fmt in ("sqlite", "mf4"):
            return f"frame {pos}"
        return f"line {pos}"

    def frames(self, bad: BadInput, on_open: Callable[[BinaryIO], None] | None = None) -> Iterator[Frame]:
        """Stream the checked frames in file order.

        ``on_open`` receives the opened file (the compressed bytes of a ``.gz``), e.g. for
        progress by its ``tell()``; SQLite traces are read from the path, not through it.
        """
        with ExitStack() as stack:
            raw, stream = self._open(stack, on_open)
            try:
                if self.fmt == "candump":
                    text = io.TextIOWrapper(stream, encoding="utf-8", errors="surrogateescape")
                    lines = iter(partial(text.readline, MAX_LINE_CHARS), "")  # bounded memory per line
                    yield from iter_candump(lines, self.path, bad, need_frames=True)
                else:
                    yield from self._pycan_frames(stream, bad)
            except (EOFError, zlib.error, gzip.BadGzipFile) as e:
                self._cut(raw, bad, e)

    def blocks(self, bad: BadInput, on_open: Callable[[BinaryIO], None] | None = None) -> Iterator[FrameBlock]:
        """The checked frames of a candump trace as blocks (:func:`candump_blocks`): the same
        frames, reports and errors as :meth:`frames`, parsed a chunk of lines at a time."""
        if self.fmt != "candump":
            raise ValueError(f"{self.path}: blocks are read from candump traces only")
        with ExitStack() as stack:
            raw, stream = self._open(stack, on_open)
            try:
                piece = _GZ_PIECE if self.compressed else CHUNK_BYTES
                yield from candump_blocks(stream, self.path, bad, need_frames=True, piece=piece)
            except (EOFError, zlib.error, gzip.BadGzipFile) as e:
                self._cut(raw, bad, e)

    def _open(self, stack: ExitStack, on_open: Callable[[BinaryIO], None] | None) -> tuple[BinaryIO, BinaryIO]:
        """(the file, the stream of its bytes: decompressed for ``.gz``), closed with ``stack``."""
        try:
            raw: BinaryIO = stack.enter_context(open(self.path, "rb", buffering=_BUFFER_BYTES))
        except OSError as e:
            raise ReplayError(f"{self.path}: cannot read trace: {e.strerror or e}") from e
        if os.fstat(raw.fileno()).st_size == 0:
            raise ReplayError(f"{self.path}: no CAN frames (an empty file)")
        if on_open is not None:
            on_open(raw)
        stream: BinaryIO = raw
        if self.compressed:
            stream = stack.enter_context(gzip.GzipFile(fileobj=raw, mode="rb"))  # type: ignore[assignment]  # GzipFile is a binary stream
        return raw, stream

    def _cut(self, raw: BinaryIO, bad: BadInput, e: Exception) -> None:
        where = f"byte offset {raw.tell()}" + (" (compressed)" if self.compressed else "")
        bad.bad(self.path, where, "truncated", f"compressed stream: {e}")

    def _pycan_frames(self, stream: BinaryIO, bad: BadInput) -> Iterator[Frame]:
        lines: CountingLines | None = None
        if self.fmt in _TEXT_READERS:
            text = io.TextIOWrapper(stream, encoding="utf-8", errors="surrogateescape")
            lines = CountingLines(text, self.path)
            reader: can.io.generic.MessageReader = _TEXT_READERS[self.fmt](lines, path=self.path, bad=bad)
            pos_of: Callable[[], int] = lambda: lines.lineno  # noqa: E731
        elif self.fmt == "blf":
            blf = CheckedBLFReader(stream, path=self.path, bad=bad)
            reader, pos_of = blf, lambda: blf.container_offset
        else:
            reader = _open_other(self.path, self.fmt, stream)
            counter = iter(range(1, 1 << 62))
            pos_of = lambda: next(counter)  # noqa: E731
        prev_t = float("-inf")
        pos = 0
        try:
            for msg in reader:
                pos = pos_of()
                if lines is not None:
                    if lines.cut_line == pos and self.fmt != "trc":  # PEAK omits the last EOL
                        bad.bad(self.path, f"line {pos}", "truncated", "last line has no end of line")
                        continue
                    if (reason := _length_problem(msg)) is not None:
                        bad.bad(self.path, f"line {pos}", "truncated frame", reason)
                        continue
                frame = from_message(msg, pos)
                if (reason := _id_or_time_problem(frame)) is not None:
                    bad.bad(self.path, self.where(pos), "malformed frame", reason)
                    continue
                if frame.t_s < prev_t:
                    bad.bad(
                        self.path,
                        self.where(pos),
                        "timestamp backwards",
                        f"{frame.t_s:.6f} s is before the previous frame's {prev_t:.6f} s",
                    )
                    continue
                prev_t = frame.t_s
                yield frame
        except (ReplayError, EOFError, zlib.error, gzip.BadGzipFile):
            raise
        except Exception as e:  # python-can parser failure outside the per-line hooks
            bad.bad(self.path, self.where(pos), "unreadable", f"{type(e).__name__}: {e}; rest skipped")
        finally:
            reader.stop()
        if self.fmt == "asc" and lines is not None and lines.saw_begin_block and not lines.saw_end_block:
            bad.bad(self.path, f"line {lines.lineno}", "truncated", "no 'End TriggerBlock' (file cut off?)")
        if prev_t == float("-inf"):
            raise ReplayError(f"{self.path}: no CAN frames in it (not a {_NAMES[self.fmt]} trace?)")


_NAMES = {
    "asc": "Vector ASC",
    "blf": "Vector BLF",
    "trc": "PEAK TRC",
    "csv": "python-can CSV",
    "sqlite": "python-can SQLite",
    "mf4": "MF4",
}


def _id_or_time_problem(frame: Frame) -> str | None:
    """What python-can's readers let through: non-finite timestamps, IDs beyond 29 (11) bits."""
    t, aid = frame.t_s, frame.arbitration_id
    if t - t != 0.0:
        return f"timestamp {t} is not a finite number"
    if aid > 0x1FFFFFFF and not frame.flags & FLAG_ERROR:
        return f"ID 0x{aid:X} is beyond 29 bits"
    return None


def _length_problem(msg: can.Message) -> str | None:
    """Text readers take whatever bytes a cut-off line has: compare with the DLC."""
    if msg.is_remote_frame or msg.is_error_frame:
        return None
    n = len(msg.data)
    if msg.is_fd:
        if n == msg.dlc or (msg.dlc <= 15 and n == dlc2len(msg.dlc)):
            return None
    elif n == min(msg.dlc, 8):
        return None
    return f"{n} data bytes but DLC {msg.dlc}"


def _open_other(path: Path, fmt: str, stream: BinaryIO) -> can.io.generic.MessageReader:
    if fmt == "sqlite":
        try:
            return can.SqliteReader(path)
        except sqlite3.DatabaseError as e:
            raise ReplayError(f"{path}: not a python-can SQLite trace: {e}") from e
    mf4_ready()
    try:
        return can.MF4Reader(stream)
    except NotImplementedError as e:
        raise ReplayError(f"{path}: reading .mf4 needs asammdf (pip install 'python-can[mf4]')") from e


def open_trace(path: Path | str) -> Trace:
    """A :class:`Trace` for ``path``; the format comes from the suffix.

    :raises ReplayError: missing file or unknown suffix.
    """
    p = Path(path)
    suffixes = [s.lower() for s in p.suffixes]
    compressed = bool(suffixes) and suffixes[-1] == ".gz"
    if compressed:
        suffixes = suffixes[:-1]
    suffix = suffixes[-1] if suffixes else ""
    if suffix not in FORMATS:
        known = ", ".join(sorted(FORMATS))
        raise ReplayError(f"{p}: unknown trace format {suffix or p.name!r} (known: {known}, each also .gz)")
    if compressed and FORMATS[suffix] == "sqlite":
        raise ReplayError(f"{p}: compressed SQLite traces are not supported")
    if not p.is_file():
        raise ReplayError(f"{p}: no such trace file")
    return Trace(p, FORMATS[suffix], compressed)


__all__ = ["FORMATS", "Trace", "open_trace"]
