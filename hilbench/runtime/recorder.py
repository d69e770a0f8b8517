"""CAN trace recorder: a python-can Listener around a trace writer.

Formats: candump ``-L`` ``.log`` (default; line-oriented, readable by ``canplayer``
and python-can's ``LogReader`` even if the process is killed; written by the
project's candump formatter, :func:`hilbench.replay.candump.format_frame`, which keeps
what python-can's ``CanutilsLogWriter`` drops: the DLC of remote frames and the
class bits and data of error frames), Vector ``.asc`` and ``.blf`` (python-can's
writers).  The ``.log``/``.asc`` writers write into a memory buffer; every ``flush_every``
batches (one batch = one loop cycle) the buffer goes to the file in one ``write`` of
whole lines (no user-space buffer that could spill half a line), so after SIGKILL the
file holds every frame up to the last flush.  :meth:`TraceRecorder.stop` (called in
``finally`` by the session) writes the rest and closes, so Ctrl-C, SIGTERM or an error
leave a complete file.  A BLF file is only complete after ``stop`` (its header holds the
object count), which is why ``.log`` is the default.  python-can's ASC writer stores
times relative to the first frame (absolute epoch times are kept in ``.log`` and ``.blf``).
"""

from __future__ import annotations

import io
import logging
import os
from collections.abc import Sequence
from pathlib import Path

import can

__all__ = ["TraceRecorder", "TRACE_SUFFIX"]

log = logging.getLogger(__name__)

TRACE_SUFFIX = {"log": ".log", "asc": ".asc", "blf": ".blf"}


class TraceRecorder(can.Listener):
    """Writes every frame it is given; :meth:`end_batch` once per cycle."""

    def __init__(self, path: str | Path, fmt: str = "log", *, channel: str = "vcan0", flush_every: int = 10) -> None:
        if fmt not in TRACE_SUFFIX:
            raise ValueError(f"trace format: expected one of {', '.join(TRACE_SUFFIX)}, got {fmt!r}")
        self.path = Path(path)
        self.fmt = fmt
        self.flush_every = max(1, flush_every)
        self.frames = 0
        self._batches = 0
        self._stopped = False
        writer: can.io.generic.MessageWriter | _CandumpWriter
        self._buf: _Buffer | None = None
        self._fd: int | None = None
        if fmt == "blf":
            writer = can.BLFWriter(self.path, channel=1)
        else:
            self._fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC | os.O_CLOEXEC, 0o644)
            self._buf = _Buffer()
            writer = _CandumpWriter(self._buf, channel=channel) if fmt == "log" else can.ASCWriter(self._buf, channel=1)
        self._writer = writer

    def on_message_received(self, msg: can.Message) -> None:
        self._writer.on_message_received(msg)
        self.frames += 1

    def on_messages_received(self, msgs: Sequence[can.Message]) -> None:
        """:meth:`on_message_received` of each, in order (``.log``: one write for them all)."""
        w = self._writer
        if isinstance(w, _CandumpWriter):
            w.messages(msgs)
        else:
            for msg in msgs:
                w.on_message_received(msg)
        self.frames += len(msgs)

    def record(self, t_s: float, arbitration_id: int, data: bytes | bytearray, *, rx: bool, channel: str) -> None:
        """One classic 11-bit data frame, written as :meth:`on_message_received` writes the
        ``can.Message`` of it (the loop's own sends: no message object for ``.log``)."""
        w = self._writer
        if isinstance(w, _CandumpWriter):
            w.data_frame(t_s, arbitration_id, False, data, rx, channel)
        else:
            w.on_message_received(
                can.Message(
                    timestamp=t_s,
                    arbitration_id=arbitration_id,
                    is_extended_id=False,
                    data=data,
                    is_rx=rx,
                    channel=channel,
                )
            )
        self.frames += 1

    def record_sent(self, t_s: float, frames: Sequence[tuple[int, bytes | bytearray]], *, channel: str) -> None:
        """Classic 11-bit data frames sent together at ``t_s``: the lines :meth:`record` writes for
        each (``.log``: the time and channel printed once for them all)."""
        w = self._writer
        if isinstance(w, _CandumpWriter):
            w.sent_frames(t_s, frames, channel)
            self.frames += len(frames)
            return
        for fid, data in frames:
            self.record(t_s, fid, data, rx=False, channel=channel)

    def end_batch(self) -> bool:
        """End of one cycle; True when this one flushed the trace to the file."""
        self._batches += 1
        if self._batches % self.flush_every == 0:
            self.flush()
            return True
        return False

    def flush(self) -> None:
        """Everything written so far to the file, as whole lines (one ``write``)."""
        buf, fd = self._buf, self._fd
        if buf is None or fd is None:
            return
        text = buf.getvalue()
        if text:
            buf.seek(0)
            buf.truncate()
            view = memoryview(text.encode("utf-8"))
            while view:
                view = view[os.write(fd, view) :]

    def on_error(self, exc: Exception) -> None:
        log.error("trace recorder: %s", exc)

    def stop(self) -> None:
        if not self._stopped:
            self._stopped = True
            self._writer.stop()  # the ASC footer goes into the buffer
            self.flush()
            if self._fd is not None:
                fd, self._fd = self._fd, None
                try:
                    os.fsync(fd)
                finally:
                    os.close(fd)


class _Buffer(io.StringIO):
    """The writers' file: kept readable after the writer closes it (the recorder owns the file)."""

    def close(self) -> None:
        pass


class _CandumpWriter:
    """candump ``-L`` lines as can-utils writes them (``123#R5`` keeps a remote frame's DLC).

    Channel and timestamps as python-can's writer: the frame's channel (``can<N>`` for a
    number), else ``channel``; a timestamp before the previous one is written as the previous.
    """

    def __init__(self, file: io.StringIO, *, channel: str) -> None:
        from hilbench.transport.frames import format_frame, from_message

        self.file = file
        self._write = file.write
        self._format, self._frame = format_frame, from_message
        self.channel = channel
        self._last_t: float | None = None
        self._names: dict[object, str] = {}

    def _channel(self, ch: object) -> str:
        """The candump interface name of a frame's channel (``can<N>`` for a number), cached."""
        try:
            return self._names[ch]
        except (KeyError, TypeError):  # TypeError: an unhashable channel object
            c = ch if ch is not None else self.channel
            name = f"can{c}" if isinstance(c, int) or (isinstance(c, str) and c.isdigit()) else str(c)
            if isinstance(ch, str | int | None) and len(self._names) < 64:
                self._names[ch] = name
            return name

    def _time(self, t: float) -> float:
        if self._last_t is not None and t < self._last_t:
            t = self._last_t
        self._last_t = t
        return t

    def _line_start(self, t: float | None, channel: object) -> tuple[float, str]:
        """A line's time (never before the previous line's) and interface name."""
        t = t or 0.0
        last = self._last_t
        if last is not None and t < last:
            t = last
        self._last_t = t
        try:
            return t, self._names[channel]  # an unhashable channel: TypeError, handled
        except (KeyError, TypeError):
            return t, self._channel(channel)

    def data_frame(
        self, t: float, arbitration_id: int, extended: bool, data: bytes | bytearray, rx: bool, channel: object
    ) -> None:
        """A classic data frame: the line :func:`format_frame` writes for it, without the frame record."""
        t, name = self._line_start(t, channel)
        head = f"{arbitration_id:08X}#" if extended else f"{arbitration_id:03X}#"
        self._write(f"({t:.6f}) {name} {head}{data.hex().upper()}{' R' if rx else ' T'}\n")

    def sent_frames(self, t: float, frames: Sequence[tuple[int, bytes | bytearray]], channel: object) -> None:
        """:meth:`data_frame` of each (transmitted, standard IDs, one time), in one write."""
        if not frames:
            return
        t, name = self._line_start(t, channel)
        head = f"({t:.6f}) {name} "
        self._write("".join([f"{head}{fid:03X}#{data.hex().upper()} T\n" for fid, data in frames]))

    def messages(self, msgs: Sequence[can.Message]) -> None:
        """:meth:`on_message_received` of each; the data frames' lines joined into one write."""
        lines: list[str] = []
        last = self._last_t
        names = self._names
        for msg in msgs:
            if msg.is_fd or msg.is_remote_frame or msg.is_error_frame:
                self._last_t = last
                self._write("".join(lines))
                lines = []
                self.on_message_received(msg)
                last = self._last_t
                continue
            t = msg.timestamp or 0.0
            if last is not None and t < last:
                t = last
            last = t
            ch = msg.channel
            try:
                name = names[ch]
            except (KeyError, TypeError):
                name = self._channel(ch)
            fid = msg.arbitration_id
            head = f"{fid:08X}#" if msg.is_extended_id else f"{fid:03X}#"
            lines.append(f"({t:.6f}) {name} {head}{msg.data.hex().upper()}{' R' if msg.is_rx else ' T'}\n")
        self._last_t = last
        self._write("".join(lines))

    def on_message_received(self, msg: can.Message) -> None:
        if not (msg.is_fd or msg.is_remote_frame or msg.is_error_frame):
            self.data_frame(msg.timestamp, msg.arbitration_id, msg.is_extended_id, msg.data, msg.is_rx, msg.channel)
            return
        t = self._time(msg.timestamp or 0.0)
        frame = self._frame(msg, 0)
        self._write(self._format(frame._replace(t_s=t), self._channel(msg.channel)))

    def stop(self) -> None:
        self.file.close()
