"""CAN trace recorder: a python-can Listener around python-can's own writers.

Formats: candump ``-L`` ``.log`` (default; line-oriented, readable by ``canplayer``
and python-can's ``LogReader`` even if the process is killed), Vector ``.asc`` and
``.blf``.  Lines are buffered and flushed every ``flush_every`` batches (one batch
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
        writer: can.io.generic.MessageWriter
        if fmt == "log":
            writer = can.CanutilsLogWriter(self.path, channel=channel)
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
