"""The production-size benchmark inputs are what they claim, and both benchmarks run (tiny size)."""

from __future__ import annotations

from pathlib import Path

import cantools

from hilbench.benchmarks.replay_big import bench_big_dbc, bench_startup
from hilbench.replay.synthetic import big_dbc


def test_generated_dbc_is_production_size_with_its_features(tmp_path: Path) -> None:
    n = big_dbc(tmp_path / "big.dbc")
    db = cantools.database.load_file(tmp_path / "big.dbc")  # strict: no overlaps, every signal fits
    signals = [s for m in db.messages for s in m.signals]
    assert n == len(signals) >= 2000
    assert sum(s.byte_order == "big_endian" for s in signals) > 500
    assert sum(s.is_signed for s in signals) > 300 and sum(bool(s.choices) for s in signals) > 100
    assert sum(s.scale != 1 or s.offset != 0 for s in signals) > 500
    big_dbc(tmp_path / "again.dbc")
    assert (tmp_path / "again.dbc").read_text() == (tmp_path / "big.dbc").read_text()  # deterministic


def test_benchmarks_run_at_a_tiny_size() -> None:
    result = bench_big_dbc(0, n_frames=400)
    labels = [f.label for f in result.figures]
    assert labels[:4] == ["candump", "ASC", "BLF", "TRC"] and "cantools decode" in labels and "ratio" in labels
    assert all(f.value > 0 for f in result.figures)
    assert all(f.value > 0 for f in bench_startup(0).figures)
