"""Write frames to any trace format by suffix (fixtures, benchmarks, conversions).

``.log`` is written by :func:`hilbench.replay.candump.format_frame` (can-utils
conventions: remote-frame DLC, error-frame class bits and data, direction);
``.asc .blf .trc .csv`` by python-can's writers, which have their own limits:
TRC drops CAN FD, remote and error frames, CSV drops the CAN FD flags, ASC,
BLF and TRC store times relative to the first frame.  ``<name>.<suffix>.gz`` is
gzip with a zero mtime (byte-identical output for identical input).
"""

from __future__ import annotations

import gzip
import shutil
import tempfile
from collections.abc import Iterable
from pathlib import Path

import can

from hilbench.errors import ReplayError
from hilbench.transport.frames import FLAG_RX, Frame, format_frame, to_message

_PYTHON_CAN_SUFFIXES = (".asc", ".blf", ".trc", ".csv")


def write_trace(path: Path, frames: Iterable[Frame], *, channel: str = "can0") -> int:
    """Write ``frames`` to ``path`` (format from the suffix); returns the number written."""
    suffixes = [s.lower() for s in path.suffixes]
    if suffixes and suffixes[-1] == ".gz":
        with tempfile.TemporaryDirectory() as tmp:
            plain = Path(tmp) / path.with_suffix("").name
            n = write_trace(plain, frames, channel=channel)
            with (
                open(plain, "rb") as src,
                open(path, "wb") as raw,
                gzip.GzipFile(filename="", mode="wb", fileobj=raw, mtime=0) as dst,
            ):
                shutil.copyfileobj(src, dst)
            return n
    suffix = path.suffix.lower()
    if suffix == ".log":
        n = 0
        with open(path, "w", encoding="ascii", newline="\n") as out:
            for frame in frames:
                out.write(format_frame(frame, channel))
                n += 1
        return n
    if suffix not in _PYTHON_CAN_SUFFIXES:
        raise ReplayError(f"{path}: cannot write trace format {suffix!r}")
    n = 0
    with can.Logger(path) as writer:
        for items in frames:
            frame = Frame._make(items)  # tests and tools may hand plain tuples
            msg = to_message(frame, frame.t_s)
            msg.channel = 0
            msg.is_rx = bool(frame.flags & FLAG_RX)
            writer.on_message_received(msg)
            n += 1
    return n
