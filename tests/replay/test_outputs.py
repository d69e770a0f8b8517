"""Output formats of ``replay --decode``: Parquet read back with pyarrow equals the CSV cell for cell;
``--choices`` writes value-table names as cantools decodes them."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import cantools
import pandas as pd
import pyarrow.dataset as ds
import pyarrow.parquet as pq
import pytest

from .helpers import DATA, FIXTURE_DBC, THIRD_PARTY
from .test_realworld import J1939_DBC, MIXED_DBC, _line, _mixed_frames


def _csv_cells(path: Path) -> tuple[list[str], list[list[str]]]:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def _same_cell(text: str, value: object, nan: bool = False) -> bool:
    """The Parquet ``value`` is the CSV cell ``text`` (with ``nan``: NaN is written ``nan``)."""
    if text == "":
        return value is None
    if isinstance(value, str):
        return value == text
    if isinstance(value, int) and not isinstance(value, bool):
        return str(value) == text
    if nan and isinstance(value, float) and math.isnan(value):
        return text == "nan"
    return isinstance(value, float) and math.isfinite(value) and value == float(text)


@pytest.mark.parametrize(
    "case", ["fixture", "mixed", "fixture --hold", "fixture --period", "fixture --choices", "j1939"]
)
def test_parquet_equals_csv_cell_for_cell(cli, tmp_path: Path, case: str, monkeypatch: pytest.MonkeyPatch) -> None:
    from hilbench.replay import parquetsink

    monkeypatch.setattr(parquetsink, "GROUP_CELLS", 1024)  # row groups of 1024 rows
    monkeypatch.setattr(parquetsink, "PART_CHUNKS", 1)  # one row group per part: many parts, read in order
    trace, dbc, extra = DATA / "trace.log", FIXTURE_DBC, case.split()[1:]
    if case == "mixed":
        dbc = tmp_path / "mixed.dbc"
        dbc.write_text(MIXED_DBC)
        trace = tmp_path / "mixed.log"
        trace.write_text("".join(_line(*f) for f in _mixed_frames(6000, seed=15)))
    elif case == "j1939":
        dbc = tmp_path / "j.dbc"
        dbc.write_text(J1939_DBC)
        trace = tmp_path / "j.log"
        trace.write_text(
            "".join(_line(1.0 + i / 100, 0x0CF00400 | i % 3, True, bytes([i % 256] * 8)) for i in range(500))
        )
    if extra == ["--period"]:
        extra = ["--period", "0.005"]
    args = ["replay", trace, "--decode", "--dbc", dbc, *extra]
    rc, out, err = cli(*args, "--out", tmp_path / "s.csv")
    assert rc == 0, err
    rc, out_pq, err = cli(*args, "--out", tmp_path / "s.parquet")
    assert rc == 0, err
    header, rows = _csv_cells(tmp_path / "s.csv")
    table = pq.read_table(tmp_path / "s.parquet")
    assert table.column_names == header
    columns = [table.column(name).to_pylist() for name in header]
    assert len(rows) == table.num_rows > 0
    for i, row in enumerate(rows):
        for j, text in enumerate(row):
            assert _same_cell(text, columns[j][i]), (i, header[j], text, columns[j][i])
    # typed columns: float time, integer counters, names with --choices
    schema = {f.name: str(f.type) for f in table.schema}
    assert schema["time_s"] == "double"
    if case.startswith("fixture"):
        assert schema["A_Status.Speed"] == "double" and schema["A_Status.Counter"] == "int64"
        assert schema["A_Status.Mode"] == ("string" if "--choices" in extra else "int64")
    if case == "j1939":
        assert schema["sa"] == schema["priority"] == "int64"
    # streamed: one row group per chunk of 1024 rows, one part per row group here
    parts = parquetsink.part_files(tmp_path / "s.parquet")
    assert [pq.ParquetFile(p).metadata.num_row_groups for p in parts] == [1] * -(-len(rows) // 1024)
    # pandas and pyarrow.dataset read the folder as the same one table
    assert pd.read_parquet(tmp_path / "s.parquet").equals(table.to_pandas())
    assert ds.dataset(tmp_path / "s.parquet").to_table().equals(table)


def test_choices_are_cantools_names(cli, tmp_path: Path) -> None:
    rc, _, err = cli(
        "replay", DATA / "trace.log", "--decode", "--dbc", FIXTURE_DBC, "--choices", "--out", tmp_path / "s.csv"
    )
    assert rc == 0, err
    header, rows = _csv_cells(tmp_path / "s.csv")
    col = header.index("A_Status.Mode")
    db = cantools.database.load_file(FIXTURE_DBC)
    msg = db.get_message_by_name("A_Status")
    import can

    expected = [
        str(msg.decode(bytes(m.data))["Mode"])
        for m in can.LogReader(DATA / "trace.log")
        if m.arbitration_id == msg.frame_id and not m.is_extended_id and not m.is_remote_frame
    ]
    assert [r[col] for r in rows if r[col]] == expected
    assert set(expected) <= {"release", "service", "emergency"} and expected


def test_parquet_replaces_an_earlier_dataset_and_refuses_other_folders(cli, tmp_path: Path) -> None:
    """``--out X.parquet`` again replaces the folder an earlier decode wrote (or a file of that name);
    a folder holding anything else is refused (one line, exit 2) and left as it was."""
    args = ["replay", DATA / "trace.log", "--decode", "--dbc", FIXTURE_DBC, "--out"]
    out = tmp_path / "s.parquet"
    out.write_bytes(b"an older single-file output")
    for _ in range(2):
        rc, _, err = cli(*args, out)
        assert rc == 0, err
        assert out.is_dir() and [p.name for p in out.iterdir()] == ["part-000000.parquet"]
        assert pq.read_table(out).num_rows > 0
    assert [p.name for p in tmp_path.iterdir()] == ["s.parquet"]  # no .partial, no moved-aside folder
    other = tmp_path / "other.parquet"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    rc, _, err = cli(*args, other)
    assert (rc, err) == (
        2,
        f"hilbench: error: --out {other}: is a directory; expected a file to write, e.g. {other / 'signals.csv'}\n",
    )
    assert [p.name for p in other.iterdir()] == ["notes.txt"]


def test_parquet_of_no_rows_reads_as_an_empty_table(cli, tmp_path: Path) -> None:
    """A selection that keeps no frame: the folder still reads as a table (0 rows, every column)."""
    out = tmp_path / "s.parquet"
    rc, _, err = cli("replay", DATA / "trace.log", "--decode", "--dbc", FIXTURE_DBC, "--id", "0x7FF", "--out", out)
    assert rc == 0, err
    rc, _, err = cli("replay", DATA / "trace.log", "--decode", "--dbc", FIXTURE_DBC, "--out", tmp_path / "s.csv")
    header, _ = _csv_cells(tmp_path / "s.csv")
    table = pq.read_table(out)
    assert table.num_rows == 0 and table.column_names == header


def test_decode_never_replaces_a_folder_of_other_files(tmp_path: Path) -> None:
    """Library callers too (the CLI refuses such an --out first): the folder stays, the output is removed."""
    from hilbench.errors import ReplayError
    from hilbench.protocol.dbc import load_trace_dbc
    from hilbench.replay.decode import decode_trace
    from hilbench.replay.traces import open_trace

    out = tmp_path / "s.parquet"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    with pytest.raises(ReplayError, match="not replaced"):
        decode_trace(open_trace(DATA / "trace.log"), load_trace_dbc(FIXTURE_DBC), out, dbc_path=FIXTURE_DBC)
    assert [p.name for p in tmp_path.iterdir()] == ["s.parquet"]
    assert [p.name for p in out.iterdir()] == ["notes.txt"]


@pytest.mark.parametrize("choices", [False, True])
def test_parquet_of_a_wide_dbc_equals_cantools_and_the_csv(
    cli, tmp_path: Path, choices: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The generated production-style DBC (little- and big-endian, signed, scaled with offsets, value
    tables) over many row groups and parts, with frames cut short every 97th: every Parquet cell is
    cantools' value (integers as int64, names with --choices) and the CSV's, and every empty cell
    a null."""
    from hilbench.replay import parquetsink
    from hilbench.replay.synthetic import big_dbc, big_trace_frames
    from hilbench.replay.writers import write_trace

    monkeypatch.setattr(parquetsink, "GROUP_CELLS", 1 << 16)  # row groups of 1024 rows
    monkeypatch.setattr(parquetsink, "PART_CHUNKS", 1000)  # two row groups per part (~370 columns)
    dbc = tmp_path / "wide.dbc"
    big_dbc(dbc, n_messages=40)
    frames = [f if i % 97 else (*f[:4], f[4][:5], 5, *f[6:]) for i, f in enumerate(big_trace_frames(5000, 40))]
    trace = tmp_path / "wide.log"
    write_trace(trace, frames)
    args = ["replay", trace, "--decode", "--dbc", dbc, *(["--choices"] if choices else [])]
    for out in ("s.csv", "s.parquet"):
        rc, _, err = cli(*args, "--out", tmp_path / out)
        assert rc == 0, err
    assert len(parquetsink.part_files(tmp_path / "s.parquet")) == 3  # 5 row groups
    header, rows = _csv_cells(tmp_path / "s.csv")
    table = pq.read_table(tmp_path / "s.parquet")
    assert table.column_names == header and table.num_rows == len(rows) == len(frames)
    columns = {name: table.column(name).to_pylist() for name in header}
    for i, row in enumerate(rows):
        for j, text in enumerate(row):
            assert _same_cell(text, columns[header[j]][i]), (i, header[j], text, columns[header[j]][i])
    db = cantools.database.load_file(dbc)
    schema = {f.name: str(f.type) for f in table.schema}
    seen = set()
    for i, (t, aid, _ext, _flags, data, *_rest) in enumerate(frames):
        assert columns["time_s"][i] == pytest.approx(t - frames[0][0], abs=1e-6)
        msg = db.get_message_by_frame_id(aid)
        expected = msg.decode(data, decode_choices=choices, allow_truncated=True)
        for sig in msg.signals:
            name = f"{msg.name}.{sig.name}"
            value = columns[name][i]
            if sig.name not in expected:
                assert value is None, (i, name)
                continue
            want = expected[sig.name]
            if choices and sig.choices:
                assert (schema[name], value) == ("string", str(want)), (i, name)
            elif isinstance(want, int):
                assert (schema[name], value) == ("int64", want), (i, name)
            else:
                assert schema[name] == "double" and value == pytest.approx(want, rel=1e-12, abs=1e-12), (i, name)
            seen.add((sig.byte_order, sig.is_signed, sig.scale != 1, bool(sig.choices), isinstance(want, int)))
    # every kind of signal was met: both byte orders, signed, scaled, value tables
    assert {s[0] for s in seen} == {"little_endian", "big_endian"}
    assert any(s[1] for s in seen) and any(s[2] for s in seen) and any(s[3] for s in seen)


CANTOOLS_DBCS = sorted((THIRD_PARTY / "cantools-dbc").glob("*.dbc"))


@pytest.mark.skipif(not CANTOOLS_DBCS, reason=f"needs {THIRD_PARTY / 'cantools-dbc'} (absent)")
@pytest.mark.parametrize("dbc", CANTOOLS_DBCS, ids=lambda p: p.stem)
def test_parquet_equals_csv_with_third_party_dbcs(cli, tmp_path: Path, dbc: Path) -> None:
    """cantools' own test DBCs (IEEE floats, CAN FD, J1939, multiplexed, signed, value tables): random
    payloads of every message, every 13th frame 3 bytes short, with and without --choices."""
    import random

    from hilbench.replay.writers import write_trace
    from hilbench.transport.frames import FLAG_FD, FLAG_RX

    db = cantools.database.load_file(dbc, strict=False)
    messages = [m for m in db.messages if m.signals]
    rng = random.Random(1)
    frames = []
    for i in range(1500):
        m = messages[i % len(messages)]
        n = m.length if i % 13 else max(0, m.length - 3)
        flags = FLAG_RX | (FLAG_FD if m.length > 8 else 0)
        frames.append((i * 1e-3, m.frame_id, m.is_extended_frame, flags, rng.randbytes(n), n, "can0", 0))
    trace = tmp_path / "t.log"
    write_trace(trace, frames)
    for extra in ([], ["--choices"]):
        for out in ("s.csv", "s.parquet"):
            rc, _, err = cli("replay", trace, "--decode", "--dbc", dbc, *extra, "--out", tmp_path / out)
            assert rc == 0, err
        header, rows = _csv_cells(tmp_path / "s.csv")
        table = pq.read_table(tmp_path / "s.parquet")
        assert table.column_names == header and table.num_rows == len(rows) > 0
        columns = [table.column(name).to_pylist() for name in header]
        for i, row in enumerate(rows):
            for j, text in enumerate(row):
                assert _same_cell(text, columns[j][i], nan=True), (extra, i, header[j], text, columns[j][i])
