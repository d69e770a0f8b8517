"""CAN trace recorder: a python-can Listener around a trace writer.

Formats: candump ``-L`` ``.log`` (default; line-oriented, readable by ``canplayer``
and python-can's ``LogReader`` even if the process is killed; written by the
project's candump formatter, :func:`hilbench.replay.candump.format_frame`, which keeps
what python-can's ``CanutilsLogWriter`` drops: the DLC of remote frames and the
class bits and data of error frames), Vector ``.asc`` and ``.blf`` (python-can's
writers).  Lines are buffered and flushed every ``flush_every`` batches (one batch
= one loop cycle); :meth:`TraceRecorder.stop` (called in ``finally`` by the session)
flushes and closes, so Ctrl-C, SIGTERM or an error leave a complete file.  A BLF
file is only complete after ``stop`` (its header holds the object count), which is
why ``.log`` is the default.  python-can's ASC writer stores times relative to the first
frame (absolute epoch times are kept in ``.log`` and ``.blf``).
"""

from __future__ import annotations

import logging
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
        if fmt == "log":
            writer = _CandumpWriter(self.path, channel=channel)
        elif fmt == "asc":
            writer = can.ASCWriter(self.path, channel=1)
        else:
            writer = can.BLFWriter(self.path, channel=1)
        self._writer = writer
        self._file = getattr(writer, "file", None) if fmt != "blf" else None

    def on_message_received(self, msg: can.Message) -> None:
        self._writer.on_message_received(msg)
        self.frames += 1

    def end_batch(self) -> None:
        self._batches += 1
        if self._batches % self.flush_every == 0:
            self.flush()

    def flush(self) -> None:
        if self._file is not None and not self._stopped:
            self._file.flush()

    def on_error(self, exc: Exception) -> None:
        log.error("trace recorder: %s", exc)

    def stop(self) -> None:
        if not self._stopped:
            self._stopped = True
            self._writer.stop()


class _CandumpWriter:
    """candump ``-L`` lines as can-utils writes them (``123#R5`` keeps a remote frame's DLC).

    Channel and timestamps as python-can's writer: the frame's channel (``can<N>`` for a
    number), else ``channel``; a timestamp before the previous one is written as the previous.
    """

    def __init__(self, path: Path, *, channel: str) -> None:
        from hilbench.replay.candump import format_frame
        from hilbench.replay.frames import from_message

        self.file = open(path, "w", encoding="utf-8")  # noqa: SIM115 (closed by stop)
        self._format, self._frame = format_frame, from_message
        self.channel = channel
        self._last_t: float | None = None

    def on_message_received(self, msg: can.Message) -> None:
        t = msg.timestamp or 0.0
        if self._last_t is not None and t < self._last_t:
            t = self._last_t
        self._last_t = t
        ch = msg.channel if msg.channel is not None else self.channel
        channel = f"can{ch}" if isinstance(ch, int) or (isinstance(ch, str) and ch.isdigit()) else str(ch)
        frame = self._frame(msg, 0)
        self.file.write(self._format((t, *frame[1:]), channel))

    def stop(self) -> None:
        self.file.close()
