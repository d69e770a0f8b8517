"""Progress of a long trace decode: bytes read of the file, frames per second, ETA.

A :class:`~hilbench.report.live.ProgressBar` whose position is the byte offset in the trace
file (so the bar and the ETA follow the file size, known before the first frame) while the
rate is counted in frames.  ``hilbench replay --decode`` shows it on stderr for files of at
least :data:`PROGRESS_MIN_BYTES`; the decoder reports every
:data:`~hilbench.replay.decode.PROGRESS_EVERY_FRAMES` frames.
"""

from __future__ import annotations

from typing import IO, Any

from hilbench.replay.traces import Trace
from hilbench.report.live import ProgressBar, format_hms

__all__ = ["DecodeProgress", "PROGRESS_MIN_BYTES", "decode_progress"]

PROGRESS_MIN_BYTES = 4 << 20
"""Smaller traces decode in about a second: no bar."""


class DecodeProgress(ProgressBar):
    """``label [####····] 12.3/45.6 MB  27.0%  412345 frames/s  ETA 0:00:08``."""

    def __init__(self, total_bytes: int | None, label: str = "", stream: IO[str] | None = None, **kw: Any) -> None:
        super().__init__(total_bytes, label, stream, unit="frames", **kw)
        self.frames = 0

    def advance(self, frames: int, bytes_read: int) -> None:
        """The decoder's position: ``frames`` so far, ``bytes_read`` of the file."""
        self.frames = frames
        self.update(max(0, bytes_read - self.done) if self.total else 0)

    @property
    def rate(self) -> float | None:
        """Frames per second."""
        dt = self.clock() - self.t_start
        return self.frames / dt if dt > 0 and self.frames > 0 else None

    @property
    def eta_s(self) -> float | None:
        dt = self.clock() - self.t_start
        if not self.total or self.done <= 0 or dt <= 0:
            return None
        return max(0.0, (self.total - self.done) * dt / self.done)

    def line(self) -> str:
        parts = [self.label] if self.label else []
        if self.total:
            frac = min(1.0, self.done / self.total)
            n = round(self.width * frac)
            parts += [
                f"[{'#' * n}{'·' * (self.width - n)}]",
                f"{self.done / 1e6:.1f}/{self.total / 1e6:.1f} MB",
                f"{100 * frac:5.1f}%",
            ]
        parts.append(f"{self.frames} frames")
        r = self.rate
        parts.append("-" if r is None else f"{r:.0f} frames/s")
        if self.total:
            eta = self.eta_s
            parts.append("ETA " + ("-" if eta is None else format_hms(eta)))
        return "  ".join(parts)


def decode_progress(
    trace: Trace, stream: IO[str] | None = None, *, min_bytes: int | None = None
) -> DecodeProgress | None:
    """A bar for decoding ``trace`` if its file has at least ``min_bytes`` (default :data:`PROGRESS_MIN_BYTES`)."""
    size = trace.path.stat().st_size
    if size < (PROGRESS_MIN_BYTES if min_bytes is None else min_bytes):
        return None
    total = None if trace.fmt == "sqlite" else size  # SQLite is read from the path: no byte position
    return DecodeProgress(total, f"decode {trace.path.name}", stream)
