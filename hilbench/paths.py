"""Where the embedded defaults live: configs/ and dbc/ of the checkout, else the installed copy.

A checkout (or an editable install) uses ``<repo>/configs`` and ``<repo>/dbc`` directly.  A
wheel carries the same two folders as package data ``hilbench/data/configs`` and
``hilbench/data/dbc`` (in the checkout these are symlinks to the top-level folders, which
setuptools copies into the wheel as files), found with :mod:`importlib.resources`.  The
relative references between them (``configs/bus.yaml``: ``dbc: ../dbc/hilbench.dbc``) hold
in both layouts.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

__all__ = ["ROOT", "CONFIG_DIR", "SCENARIO_DIR", "DBC_DIR", "DEFAULT_CONFIG", "DEFAULT_DBC", "installed_data_dir"]

ROOT = Path(__file__).resolve().parent.parent


def installed_data_dir() -> Path:
    """``hilbench/data`` of the installed package (a directory on disk: wheels install unzipped)."""
    return Path(str(resources.files("hilbench") / "data"))


def _base() -> tuple[Path, Path]:
    if (ROOT / "configs" / "default.yaml").is_file() and (ROOT / "dbc").is_dir():
        return ROOT / "configs", ROOT / "dbc"
    data = installed_data_dir()
    return data / "configs", data / "dbc"


CONFIG_DIR, DBC_DIR = _base()
SCENARIO_DIR = CONFIG_DIR / "scenarios"
DEFAULT_CONFIG = CONFIG_DIR / "default.yaml"
DEFAULT_DBC = DBC_DIR / "hilbench.dbc"
