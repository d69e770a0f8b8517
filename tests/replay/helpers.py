"""Paths and listings shared by the replay tests."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from tests.conftest import THIRD_PARTY, THIRD_PARTY_ABSENT

__all__ = ["THIRD_PARTY", "THIRD_PARTY_ABSENT", "or_skip", "third_party_dbcs", "third_party_traces"]

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data" / "traces"
FIXTURE_DBC = DATA / "fixture.dbc"
PYCAN_TRACES = THIRD_PARTY / "python-can"
CANTOOLS_DBCS = THIRD_PARTY / "cantools-dbc"
BENCH_DBC = ROOT / "dbc" / "hilbench.dbc"

#: every fixture variant under tests/data/traces (trace<suffix>)
FIXTURE_SUFFIXES = (".log", ".asc", ".blf", ".trc", ".csv", ".log.gz", ".asc.gz", ".blf.gz", ".trc.gz", ".csv.gz")


def third_party_traces() -> list[Path]:
    return sorted(p for p in PYCAN_TRACES.glob("*") if p.is_file()) if PYCAN_TRACES.is_dir() else []


def third_party_dbcs() -> list[Path]:
    return sorted(CANTOOLS_DBCS.glob("*.dbc")) if CANTOOLS_DBCS.is_dir() else []


def or_skip(paths: list[Path]) -> list[Any]:
    """``paths`` for ``parametrize``; one skipped case naming the folder when there are none
    (instead of pytest's anonymous "empty parameter set"; scripts/test fails such a skip
    where the folder exists, see tests/conftest.py)."""
    if paths:
        return list(paths)
    return [pytest.param(None, marks=pytest.mark.skip(reason=THIRD_PARTY_ABSENT), id="third-party-absent")]
