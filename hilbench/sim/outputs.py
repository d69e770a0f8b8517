"""Session folder writer (CONTRACTS.md §5): signals.csv, summary.json, config.resolved.yaml.

Reusable by every runner: :func:`write_signals_csv` takes column names and a row matrix;
:func:`write_session` writes all three files.  Each file is written completely, flushed and
fsync'ed, so a session interrupted by an error or Ctrl-C still leaves readable files.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from hilbench.errors import HilbenchError

__all__ = ["SIGNALS_CSV", "SUMMARY_JSON", "RESOLVED_CONFIG", "write_signals_csv", "write_summary_json",
           "write_session"]

SIGNALS_CSV = "signals.csv"
SUMMARY_JSON = "summary.json"
RESOLVED_CONFIG = "config.resolved.yaml"


def _finish(f: Any) -> None:
    f.flush()
    os.fsync(f.fileno())


def write_signals_csv(path: Path, names: Sequence[str], data: npt.NDArray[np.float64]) -> None:
    """Header row of ``names``, then one row per sample (``%.9g``, 'nan' for missing)."""
    if data.ndim != 2 or data.shape[1] != len(names):
        raise ValueError(f"signals: {len(names)} names for data of shape {data.shape}")
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write(",".join(names) + "\n")
        if data.shape[0]:
            np.savetxt(f, data, fmt="%.9g", delimiter=",")
        _finish(f)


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
    """Pretty JSON; non-finite numbers become ``null``."""
    with open(path, "w", encoding="utf-8") as f:
        json.dump(_clean(dict(summary)), f, indent=2, allow_nan=False)
        f.write("\n")
        _finish(f)


def write_session(out_dir: str | Path, *, names: Sequence[str], data: npt.NDArray[np.float64],
                  summary: Mapping[str, Any], resolved_config: str) -> list[Path]:
    """Write the session folder ``out_dir`` (created if needed); returns the file paths.

    :raises HilbenchError: the folder or a file cannot be written.
    """
    out = Path(out_dir)
    paths = [out / SIGNALS_CSV, out / SUMMARY_JSON, out / RESOLVED_CONFIG]
    try:
        out.mkdir(parents=True, exist_ok=True)
        write_signals_csv(paths[0], names, data)
        write_summary_json(paths[1], summary)
        with open(paths[2], "w", encoding="utf-8") as f:
            f.write(resolved_config)
            _finish(f)
    except OSError as e:
        raise HilbenchError(f"{e.filename or out}: cannot write session output ({e.strerror})") from e
    return paths
