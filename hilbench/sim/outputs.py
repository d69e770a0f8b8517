"""Session folder writer (CONTRACTS.md §5): signals.csv, summary.json, config.resolved.yaml.

Reusable by every runner: :func:`write_signals_csv` takes column names and a row matrix;
:func:`write_session` writes all three files.  Each file is written completely, flushed and
fsync'ed, so a session interrupted by an error or Ctrl-C still leaves readable files;
``summary.json`` and ``config.resolved.yaml`` are replaced atomically (a temporary file
renamed over the old one), so even SIGKILL leaves the old or the new file, never half of one.
:class:`SignalsStream` appends rows while a session runs (``hilbench run``).
"""

from __future__ import annotations

import io
import json
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from hilbench.atomicio import fsync_file as _finish
from hilbench.atomicio import temporary_name, write_text_atomic
from hilbench.atomicio import write_all as _write_all
from hilbench.errors import HilbenchError

__all__ = [
    "SIGNALS_CSV",
    "SUMMARY_JSON",
    "RESOLVED_CONFIG",
    "write_signals_csv",
    "write_summary_json",
    "write_session",
    "write_text_atomic",
    "SignalsStream",
    "csv_rows",
]

SIGNALS_CSV = "signals.csv"
SUMMARY_JSON = "summary.json"
RESOLVED_CONFIG = "config.resolved.yaml"


def csv_rows(data: npt.NDArray[np.float64]) -> str:
    """Rows as signals.csv text (``%.9g``, comma-separated, one line each)."""
    if not data.shape[0]:
        return ""
    buf = io.StringIO()
    np.savetxt(buf, data, fmt="%.9g", delimiter=",")
    return buf.getvalue()


class SignalsStream:
    """signals.csv written as the session runs: header at open, whole rows per :meth:`append`.

    Each append is one ``write`` of complete lines straight to the file (no user-space
    buffer that could spill half a line), so after SIGKILL the file holds every appended row.
    """

    def __init__(self, path: Path, names: Sequence[str]) -> None:
        self.path = Path(path)
        self.width = len(names)
        self.rows = 0
        self._fd: int | None = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC | os.O_CLOEXEC, 0o644)
        _write_all(self._fd, (",".join(names) + "\n").encode())

    def append(self, data: npt.NDArray[np.float64]) -> None:
        if self._fd is None or not data.shape[0]:
            return
        if data.ndim != 2 or data.shape[1] != self.width:
            raise ValueError(f"signals: {self.width} columns expected, got data of shape {data.shape}")
        _write_all(self._fd, csv_rows(data).encode())
        self.rows += data.shape[0]

    def append_lines(self, lines: Sequence[str]) -> None:
        """Already formatted rows (each ending in a newline), in one write."""
        if self._fd is None or not lines:
            return
        _write_all(self._fd, "".join(lines).encode())
        self.rows += len(lines)

    def close(self) -> None:
        if self._fd is not None:
            fd, self._fd = self._fd, None
            try:
                os.fsync(fd)
            finally:
                os.close(fd)


def write_signals_csv(path: Path, names: Sequence[str], data: npt.NDArray[np.float64]) -> None:
    """Header row of ``names``, then one row per sample (``%.9g``, 'nan' for missing)."""
    if data.ndim != 2 or data.shape[1] != len(names):
        raise ValueError(f"signals: {len(names)} names for data of shape {data.shape}")
    path = Path(path)
    tmp = temporary_name(path)
    try:
        with open(tmp, "w", encoding="utf-8", newline="\n") as f:
            f.write(",".join(names) + "\n")
            if data.shape[0]:
                np.savetxt(f, data, fmt="%.9g", delimiter=",")
            _finish(f)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def _clean(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: _clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_clean(x) for x in v]
    if isinstance(v, np.generic):
        return _clean(v.item())
    return v


def write_summary_json(path: Path, summary: Mapping[str, Any]) -> None:
    """Pretty JSON (replaced atomically); non-finite numbers become ``null``."""
    write_text_atomic(path, json.dumps(_clean(dict(summary)), indent=2, allow_nan=False) + "\n")


def write_session(
    out_dir: str | Path,
    *,
    names: Sequence[str],
    data: npt.NDArray[np.float64],
    summary: Mapping[str, Any],
    resolved_config: str,
) -> list[Path]:
    """Write the session folder ``out_dir`` (created if needed); returns the file paths.

    :raises HilbenchError: the folder or a file cannot be written.
    """
    out = Path(out_dir)
    paths = [out / SIGNALS_CSV, out / SUMMARY_JSON, out / RESOLVED_CONFIG]
    try:
        out.mkdir(parents=True, exist_ok=True)
        write_signals_csv(paths[0], names, data)
        write_summary_json(paths[1], summary)
        write_text_atomic(paths[2], resolved_config)
    except OSError as e:
        raise HilbenchError(f"{e.filename or out}: cannot write session output ({e.strerror})") from e
    return paths
