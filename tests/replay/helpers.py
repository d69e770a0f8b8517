"""Paths and listings shared by the replay tests."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data" / "traces"
FIXTURE_DBC = DATA / "fixture.dbc"
#: ../shared/traces/third-party of the checkout (two levels up for a worktree under /work/wt/)
THIRD_PARTY = next((p / "shared" / "traces" / "third-party" for p in (ROOT.parent, ROOT.parent.parent)
                    if (p / "shared" / "traces" / "third-party").is_dir()),
                   ROOT.parent / "shared" / "traces" / "third-party")
PYCAN_TRACES = THIRD_PARTY / "python-can"
CANTOOLS_DBCS = THIRD_PARTY / "cantools-dbc"
BENCH_DBC = ROOT / "dbc" / "hilbench.dbc"

#: every fixture variant under tests/data/traces (trace<suffix>)
FIXTURE_SUFFIXES = (".log", ".asc", ".blf", ".trc", ".csv", ".log.gz", ".asc.gz", ".blf.gz", ".trc.gz", ".csv.gz")


def third_party_traces() -> list[Path]:
    return sorted(p for p in PYCAN_TRACES.glob("*") if p.is_file()) if PYCAN_TRACES.is_dir() else []


def third_party_dbcs() -> list[Path]:
    return sorted(CANTOOLS_DBCS.glob("*.dbc")) if CANTOOLS_DBCS.is_dir() else []
