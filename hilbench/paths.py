"""Where the embedded defaults live (configs/, dbc/ of the checkout)."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CONFIG_DIR = ROOT / "configs"
SCENARIO_DIR = CONFIG_DIR / "scenarios"
DBC_DIR = ROOT / "dbc"
DEFAULT_CONFIG = CONFIG_DIR / "default.yaml"
DEFAULT_DBC = DBC_DIR / "hilbench.dbc"
