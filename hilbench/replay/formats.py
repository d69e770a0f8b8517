"""Trace formats by file suffix (no imports: the CLI's help text reads it at start-up)."""

from __future__ import annotations

#: suffix -> format name
FORMATS: dict[str, str] = {
    ".log": "candump",
    ".asc": "asc",
    ".blf": "blf",
    ".trc": "trc",
    ".csv": "csv",
    ".db": "sqlite",
    ".mf4": "mf4",
}
