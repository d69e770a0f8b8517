"""Crash-safe file writes shared by every layer that writes session files.

:func:`write_text_atomic` replaces a file atomically (temporary file in the same folder,
fsync'ed, renamed over the old one), so even SIGKILL leaves the old or the new file, never
half of one.  :func:`write_all` writes a whole buffer with ``os.write`` (no user-space buffer).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

__all__ = ["write_text_atomic", "write_all", "fsync_file"]


def fsync_file(f: Any) -> None:
    """Flush a Python file object and fsync its descriptor."""
    f.flush()
    os.fsync(f.fileno())


def write_all(fd: int, data: bytes) -> None:
    """All of ``data`` to descriptor ``fd`` (retrying short writes)."""
    view = memoryview(data)
    while view:
        n = os.write(fd, view)
        view = view[n:]


def write_text_atomic(path: Path, text: str) -> None:
    """``text`` into ``path`` via a temporary file in the same folder, fsync'ed and renamed."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
            fsync_file(f)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
