"""Read a session folder (CONTRACTS.md §5) without ever crashing on bad files.

Every input gets an :class:`InputStatus` (ok / missing / truncated / invalid with a
one-line detail); the report lists them.  ``signals.csv`` rows that are cut short
(a session killed mid-write) or unparsable are dropped and counted.
"""

from __future__ import annotations

import io
import json
import logging
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

log = logging.getLogger(__name__)

__all__ = ["Signals", "InputStatus", "SessionFolder", "load_session", "SIGNALS", "SUMMARY", "CONFIG", "TIMING", "TRACE"]

SIGNALS = "signals.csv"
SUMMARY = "summary.json"
CONFIG = "config.resolved.yaml"
TIMING = "timing.json"
TRACE = "trace.log"

_INDEXED = re.compile(r"^(.*)_(\d+)$")


class Signals:
    """Recorded columns by name (``time_s`` first), float64 arrays of equal length."""

    def __init__(self, columns: dict[str, NDArray[np.float64]]) -> None:
        self._cols = columns

    def __contains__(self, name: object) -> bool:
        return name in self._cols

    def __len__(self) -> int:
        return len(self._cols.get("time_s", ()))

    @property
    def names(self) -> list[str]:
        return list(self._cols)

    def get(self, name: str) -> NDArray[np.float64] | None:
        return self._cols.get(name)

    def col(self, name: str) -> NDArray[np.float64]:
        """Column ``name``; KeyError when absent (check with ``in`` first)."""
        return self._cols[name]

    def indexed(self, base: str) -> dict[int, NDArray[np.float64]]:
        """``{1: col base_1, 2: ...}`` for every recorded ``base_<n>`` column, sorted."""
        out: dict[int, NDArray[np.float64]] = {}
        for name, col in self._cols.items():
            m = _INDEXED.match(name)
            if m and m.group(1) == base:
                out[int(m.group(2))] = col
        return dict(sorted(out.items()))


@dataclass(frozen=True, slots=True)
class InputStatus:
    name: str
    status: Literal["ok", "missing", "truncated", "invalid"]
    detail: str = ""


@dataclass(slots=True)
class SessionFolder:
    """Everything read from one session folder."""

    path: Path
    signals: Signals | None
    summary: dict[str, Any]
    config_text: str | None
    timing: dict[str, Any] | None
    inputs: list[InputStatus] = field(default_factory=list)

    @property
    def name(self) -> str:
        return str(self.summary.get("scenario") or self.path.name)

    def problems(self) -> list[InputStatus]:
        return [s for s in self.inputs if s.status != "ok"]


def _read_signals(path: Path) -> tuple[Signals | None, InputStatus]:
    if not path.is_file():
        return None, InputStatus(SIGNALS, "missing")
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as e:
        return None, InputStatus(SIGNALS, "invalid", f"cannot read ({e.strerror})")
    lines = text.splitlines()
    if not lines or not lines[0].strip():
        return None, InputStatus(SIGNALS, "invalid", "empty file (no header row)")
    header = [h.strip() for h in lines[0].split(",")]
    if "time_s" not in header:
        return None, InputStatus(SIGNALS, "invalid", f"header has no time_s column (got {header[:4]}...)")
    body = [ln for ln in lines[1:] if ln.strip()]
    ncol = len(header)
    bad: list[int] = []
    if len(body) < 2:  # a session killed before its second row (np.loadtxt would warn on none)
        return None, InputStatus(SIGNALS, "invalid", f"fewer than 2 complete data rows ({len(body)})")
    try:
        data = np.loadtxt(io.StringIO("\n".join(body)), delimiter=",", ndmin=2, dtype=np.float64)
        if body and data.shape[1] != ncol:
            raise ValueError("column count")
    except ValueError:
        rows = []
        for k, ln in enumerate(body):
            parts = ln.split(",")
            try:
                if len(parts) != ncol:
                    raise ValueError
                rows.append([float(p) for p in parts])
            except ValueError:
                bad.append(k + 2)  # 1-based file line number
        data = np.array(rows, dtype=np.float64).reshape(-1, ncol)
    if data.shape[0] < 2:
        return None, InputStatus(SIGNALS, "invalid", f"fewer than 2 complete data rows ({data.shape[0]})")
    t = data[:, header.index("time_s")]
    if not np.all(np.diff(t) > 0):
        return None, InputStatus(SIGNALS, "invalid", "time_s is not strictly increasing")
    cols = {name: np.ascontiguousarray(data[:, j]) for j, name in enumerate(header)}
    if bad:
        last_only = bad == [len(body) + 1]
        what = "last row cut short" if last_only else f"{len(bad)} bad row(s), first at line {bad[0]}"
        return Signals(cols), InputStatus(SIGNALS, "truncated", f"{what}; {data.shape[0]} rows used")
    return Signals(cols), InputStatus(SIGNALS, "ok", f"{data.shape[0]} rows, {ncol} columns")


def _read_json(path: Path, name: str) -> tuple[dict[str, Any] | None, InputStatus]:
    if not path.is_file():
        return None, InputStatus(name, "missing")
    try:
        obj = json.loads(path.read_text(encoding="utf-8"))
    except OSError as e:
        return None, InputStatus(name, "invalid", f"cannot read ({e.strerror})")
    except json.JSONDecodeError as e:
        text = path.read_text(encoding="utf-8", errors="replace").rstrip()
        kind: Literal["truncated", "invalid"] = (
            "truncated" if text.startswith("{") and not text.endswith("}") else "invalid"
        )
        return None, InputStatus(name, kind, f"line {e.lineno}: {e.msg}")
    if not isinstance(obj, dict):
        return None, InputStatus(name, "invalid", f"expected a JSON object, got {type(obj).__name__}")
    return obj, InputStatus(name, "ok")


def load_session(path: str | Path, *, expect_timing: bool = False) -> SessionFolder:
    """Read ``path``; never raises for bad or missing member files.

    ``timing.json`` and ``trace.log`` only exist for real-time/CAN sessions, so
    their absence is listed as missing only when ``expect_timing`` is set or the
    summary says the session was real-time (``"realtime": true``).
    """
    p = Path(path)
    signals, st_sig = _read_signals(p / SIGNALS)
    summary, st_sum = _read_json(p / SUMMARY, SUMMARY)
    timing, st_tim = _read_json(p / TIMING, TIMING)
    inputs = [st_sig, st_sum]
    cfg_path = p / CONFIG
    config_text = None
    if cfg_path.is_file():
        config_text = cfg_path.read_text(encoding="utf-8", errors="replace")
        inputs.append(InputStatus(CONFIG, "ok"))
    else:
        inputs.append(InputStatus(CONFIG, "missing"))
    summary = summary or {}
    if st_tim.status != "missing" or expect_timing or summary.get("realtime") is True:
        inputs.append(st_tim)
    if (p / TRACE).is_file():
        inputs.append(InputStatus(TRACE, "ok"))
    for s in inputs:
        if s.status != "ok":
            log.info("session %s: %s %s %s", p, s.name, s.status, s.detail)
    return SessionFolder(p, signals, summary, config_text, timing, inputs)
