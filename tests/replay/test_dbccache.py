"""The parsed-DBC cache: the cached database decodes as a fresh parse, a changed file is parsed
again (exact invalidation by content), a DBC loaded non-strictly warns every time and is not
cached, a damaged cache file is parsed again, ``off`` disables it."""

from __future__ import annotations

import logging
import random
from pathlib import Path

import cantools
import pytest

import hilbench.replay.dbccache as dbccache
from hilbench.replay.dbccache import cache_dir, load_dbc
from hilbench.replay.synthetic import big_dbc

from .helpers import FIXTURE_DBC


def _no_parse(path: Path) -> None:
    raise AssertionError(f"{path} parsed, expected the cache")


def test_cached_dbc_decodes_as_a_fresh_parse(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    dbc = tmp_path / "big.dbc"
    big_dbc(dbc, n_messages=40)
    first = load_dbc(dbc)
    assert len(list(cache_dir().glob("*.pickle"))) == 1  # type: ignore[union-attr]
    monkeypatch.setattr(dbccache, "load_trace_dbc", _no_parse)
    cached = load_dbc(dbc)
    fresh = cantools.database.load_file(dbc)
    rng = random.Random(1)
    for msg in fresh.messages:
        for _ in range(20):
            data = rng.randbytes(msg.length)
            expected = msg.decode(data, decode_choices=False)
            assert cached.get_message_by_frame_id(msg.frame_id).decode(data, decode_choices=False) == expected
    assert [m.name for m in cached.messages] == [m.name for m in first.messages]


def test_changed_dbc_is_parsed_again(tmp_path: Path) -> None:
    dbc = tmp_path / "f.dbc"
    dbc.write_text(FIXTURE_DBC.read_text())
    before = load_dbc(dbc)
    name = before.messages[0].name
    dbc.write_text(
        FIXTURE_DBC.read_text().replace(
            f"BO_ {before.messages[0].frame_id} {name}:", f"BO_ {before.messages[0].frame_id} Renamed:"
        )
    )
    after = load_dbc(dbc)
    assert after.messages[0].name == "Renamed" and before.messages[0].name == name
    assert len(list(cache_dir().glob("*.pickle"))) == 2  # type: ignore[union-attr]


def test_non_strict_dbc_warns_every_time_and_is_not_cached(tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    dbc = tmp_path / "overlap.dbc"
    dbc.write_text(
        'VERSION ""\n\nBS_:\n\nBU_:\n\nBO_ 256 M: 8 Vector__XXX\n'
        ' SG_ A : 0|8@1+ (1,0) [0|0] "" Vector__XXX\n'
        ' SG_ B : 4|8@1+ (1,0) [0|0] "" Vector__XXX\n'
    )
    for _ in range(2):
        caplog.clear()
        with caplog.at_level(logging.WARNING):
            load_dbc(dbc)
        assert any("loaded non-strictly" in r.getMessage() for r in caplog.records)
    assert not list(cache_dir().glob("*.pickle"))  # type: ignore[union-attr]


def test_damaged_cache_file_is_parsed_again(tmp_path: Path) -> None:
    dbc = tmp_path / "f.dbc"
    dbc.write_text(FIXTURE_DBC.read_text())
    load_dbc(dbc)
    (cached,) = cache_dir().glob("*.pickle")  # type: ignore[union-attr]
    cached.write_bytes(b"not a pickle")
    assert [m.name for m in load_dbc(dbc).messages] == [m.name for m in cantools.database.load_file(dbc).messages]
    assert cached.read_bytes() != b"not a pickle"


def test_off_disables_the_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("HILBENCH_DBC_CACHE", "off")
    assert cache_dir() is None
    dbc = tmp_path / "f.dbc"
    dbc.write_text(FIXTURE_DBC.read_text())
    assert load_dbc(dbc).messages
