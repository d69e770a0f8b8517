"""Replace a file atomically: a temporary file in the same folder, fsync'ed, renamed over it.

Readers (and a process killed at any moment) see the old file or the new one, never half
of one.  No hilbench imports (used from every layer that writes a session's files).
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["temporary_name", "write_text_atomic"]


def temporary_name(path: Path) -> Path:
    """``.NAME.PID.tmp`` beside ``path``."""
    return path.with_name(f".{path.name}.{os.getpid()}.tmp")


def write_text_atomic(path: str | Path, text: str) -> None:
    """``text`` (UTF-8, ``\\n`` newlines) into ``path``, atomically."""
    path = Path(path)
    tmp = temporary_name(path)
    try:
        with open(tmp, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
