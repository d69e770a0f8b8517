"""Decode to CSV: equal across formats, equal to cantools per frame, hold/period rows, any DBC, bounded memory.

The reference everywhere is python-can's own reader plus cantools'
``Message.decode(decode_choices=False)``, i.e. code independent of hilbench's
fast parser and generated decoders.
"""

from __future__ import annotations

import csv
import math
import random
import subprocess
import sys
from pathlib import Path

import can
import cantools
import cantools.j1939
import pytest
from cantools.database.can import Database, Message, Signal

from hilbench.protocol.dbc import load_trace_dbc
from hilbench.replay.decode import decode_trace
from hilbench.replay.traces import open_trace
from hilbench.replay.writers import write_trace

from .helpers import DATA, FIXTURE_DBC, FIXTURE_SUFFIXES, or_skip, third_party_dbcs, third_party_traces


def read_csv(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        return list(reader.fieldnames or []), list(reader)


def reference_rows(trace: Path, db: Database) -> list[dict[str, str]]:
    """One dict per decodable frame: time_s and the cells of its message (cantools values)."""
    msgs = list(can.LogReader(trace))
    t0 = msgs[0].timestamp
    by_id = {(m.frame_id, m.is_extended_frame): m for m in db.messages}
    rows = []
    for frame in msgs:
        dm = by_id.get((frame.arbitration_id, frame.is_extended_id))
        if frame.is_remote_frame or frame.is_error_frame or dm is None or not dm.signals:
            continue
        values = dm.decode(bytes(frame.data), decode_choices=False)
        ids = {}
        if dm.protocol == "j1939":  # a J1939 DBC: source address and priority columns
            fid = cantools.j1939.frame_id_unpack(frame.arbitration_id)
            ids = {"sa": str(fid.source_address), "priority": str(fid.priority)}
        rows.append(
            {"time_s": f"{frame.timestamp - t0:.6f}", **ids, **{f"{dm.name}.{k}": str(v) for k, v in values.items()}}
        )
    return rows


def filled(row: dict[str, str]) -> dict[str, str]:
    return {k: v for k, v in row.items() if v != ""}


def assert_rows(rows: list[dict[str, str]], expected: list[dict[str, str]]) -> None:
    """Same filled cells; numbers equal to 1e-12 (cells are printed at the signal resolution)."""
    assert len(rows) == len(expected)
    for row, ref in zip(rows, expected, strict=True):
        got = filled(row)
        assert got.keys() == ref.keys(), (got, ref)
        for key, value in ref.items():
            assert float(got[key]) == pytest.approx(float(value), rel=1e-12, abs=1e-12), (key, got, ref)


def test_columns_come_from_the_dbc(cli, tmp_path: Path) -> None:
    rc, out, err = cli("replay", DATA / "trace.log", "--decode", "--dbc", FIXTURE_DBC, "--out", tmp_path / "s.csv")
    assert rc == 0, err
    columns, _ = read_csv(tmp_path / "s.csv")
    db = cantools.database.load_file(FIXTURE_DBC)
    assert columns == ["time_s"] + [f"{m.name}.{s.name}" for m in db.messages for s in m.signals]


def test_frame_rows_equal_cantools_decode_of_each_frame(cli, tmp_path: Path) -> None:
    rc, out, err = cli("replay", DATA / "trace.log", "--decode", "--dbc", FIXTURE_DBC, "--out", tmp_path / "s.csv")
    assert rc == 0, err
    _, rows = read_csv(tmp_path / "s.csv")
    expected = reference_rows(DATA / "trace.log", cantools.database.load_file(FIXTURE_DBC))
    assert_rows(rows, expected)
    # value tables are not applied: A_Status.Mode stays a number
    assert {r["A_Status.Mode"] for r in rows if r["A_Status.Mode"]} == {"1", "2"}


def test_unknown_ids_are_counted_not_fatal(cli, tmp_path: Path) -> None:
    rc, out, err = cli("replay", DATA / "trace.log", "--decode", "--dbc", FIXTURE_DBC, "--out", tmp_path / "s.csv")
    db = cantools.database.load_file(FIXTURE_DBC)
    known = {(m.frame_id, m.is_extended_frame) for m in db.messages}
    unknown = [
        m
        for m in can.LogReader(DATA / "trace.log")
        if not m.is_error_frame and (m.arbitration_id, m.is_extended_id) not in known
    ]
    assert rc == 0 and len(unknown) == 10
    assert "not in the DBC: 10 frames (0x7FF: 5, 0x1ABCDEF0x: 5)" in out
    assert "remote frames 1, error frames 1, frames of messages without signals 2" in out


@pytest.mark.parametrize("suffix", [s for s in FIXTURE_SUFFIXES if s != ".log"])
def test_decode_of_every_format_equals_decode_of_the_log(cli, tmp_path: Path, suffix: str) -> None:
    # TRCWriter cannot store CAN FD frames: compare it with the .log without the FD message
    fd_only = ["--exclude-id", "0x300"] if ".trc" in suffix else []
    rc, _, err = cli(
        "replay", DATA / "trace.log", "--decode", "--dbc", FIXTURE_DBC, "--out", tmp_path / "log.csv", *fd_only
    )
    assert rc == 0, err
    rc, _, err = cli(
        "replay", DATA / f"trace{suffix}", "--decode", "--dbc", FIXTURE_DBC, "--out", tmp_path / "other.csv"
    )
    assert rc == 0, err
    assert (tmp_path / "other.csv").read_text() == (tmp_path / "log.csv").read_text()


def _held_reference(trace: Path, db: Database, period_s: float) -> list[dict[str, str]]:
    frames = reference_rows(trace, db)
    held: dict[str, str] = {}
    out = []
    times = [float(r["time_s"]) for r in frames]
    k = math.ceil(times[0] / period_s - 1e-9)
    i = 0
    while k * period_s <= times[-1] + 1e-9:
        while i < len(frames) and times[i] <= k * period_s + 1e-9:
            held.update({c: v for c, v in frames[i].items() if c != "time_s"})
            i += 1
        out.append({"time_s": f"{k * period_s:.6f}", **held})
        k += 1
    return out


def test_period_rows_hold_the_last_value_at_or_before_each_time(cli, tmp_path: Path) -> None:
    rc, _, err = cli(
        "replay", DATA / "trace.log", "--decode", "--dbc", FIXTURE_DBC, "--period", "0.025", "--out", tmp_path / "p.csv"
    )
    assert rc == 0, err
    _, rows = read_csv(tmp_path / "p.csv")
    db = cantools.database.load_file(FIXTURE_DBC)
    assert_rows(rows, _held_reference(DATA / "trace.log", db, 0.025))
    assert len(rows) == 8  # 0, 0.025, ..., 0.175 s: the last frame is at 0.197 s


def test_hold_fills_every_cell_with_its_last_value(cli, tmp_path: Path) -> None:
    rc, _, err = cli(
        "replay", DATA / "trace.log", "--decode", "--dbc", FIXTURE_DBC, "--hold", "--out", tmp_path / "h.csv"
    )
    assert rc == 0, err
    _, rows = read_csv(tmp_path / "h.csv")
    held: dict[str, str] = {}
    expected = []
    for ref in reference_rows(DATA / "trace.log", cantools.database.load_file(FIXTURE_DBC)):
        held.update({c: v for c, v in ref.items() if c != "time_s"})
        expected.append({"time_s": ref["time_s"], **held})
    assert_rows(rows, expected)


def _payloads(msg: Message, rng: random.Random, want: int = 4) -> list[bytes]:
    """Payloads cantools decodes (random; for multiplexed messages the ones with a defined branch)."""
    out: list[bytes] = []
    for _ in range(20000):
        data = bytes(rng.randrange(256) for _ in range(msg.length))
        try:
            msg.decode(data)
        except Exception:  # undefined multiplexer value
            continue
        out.append(data)
        if len(out) == want:
            break
    return out


@pytest.mark.parametrize("dbc", or_skip(third_party_dbcs()), ids=lambda p: p.name)
def test_third_party_dbc_loads_and_decodes(cli, tmp_path: Path, dbc: Path) -> None:
    db = load_trace_dbc(dbc)
    rng = random.Random(dbc.name)
    frames, t = [], 10.0
    for msg in db.messages:
        for data in _payloads(msg, rng):
            t += 0.001
            frames.append(
                (t, msg.frame_id, msg.is_extended_frame, 0x20 | (1 if msg.is_fd else 0), data, len(data), "can0", 0)
            )
    covered = {f[1] for f in frames}
    assert covered >= {m.frame_id for m in db.messages if not m.is_multiplexed()}
    write_trace(tmp_path / "t.log", frames)
    rc, out, err = cli("replay", tmp_path / "t.log", "--decode", "--dbc", dbc, "--out", tmp_path / "s.csv")
    assert rc == 0, err
    _, rows = read_csv(tmp_path / "s.csv")
    assert_rows(rows, reference_rows(tmp_path / "t.log", cantools.database.load_file(dbc)))


def _dbc_for_ids(trace: Path) -> Database:
    """A DBC with one message per ID of ``trace``: its first byte as signal ``b0``."""
    lengths: dict[tuple[int, bool], int] = {}
    for m in can.LogReader(trace):
        if not (m.is_error_frame or m.is_remote_frame):
            key = (m.arbitration_id, m.is_extended_id)
            if m.arbitration_id <= (0x1FFFFFFF if m.is_extended_id else 0x7FF):  # samples hold 11-bit 0x4444444
                lengths[key] = min(lengths.get(key, 64), len(m.data))
    messages = [
        Message(
            frame_id=aid,
            name=f"M{aid:X}{'x' if ext else ''}",
            length=max(n, 1),
            signals=[Signal("b0", start=0, length=8)] if n else [],
            is_extended_frame=ext,
            is_fd=n > 8,
        )
        for (aid, ext), n in sorted(lengths.items())
    ]
    db = Database(messages=messages)
    db.refresh()
    return db


@pytest.mark.parametrize("path", or_skip(third_party_traces()), ids=lambda p: p.name)
def test_third_party_trace_decodes_with_counts_of_python_can(tmp_path: Path, path: Path) -> None:
    reference = list(can.LogReader(path))
    db = _dbc_for_ids(path)
    stats = decode_trace(open_trace(path), db, tmp_path / "s.csv", dbc_path="ids.dbc")
    data_frames = [m for m in reference if not (m.is_error_frame or m.is_remote_frame)]
    out_of_range = [m for m in data_frames if not m.is_extended_id and m.arbitration_id > 0x7FF]
    data_frames = [m for m in data_frames if m not in out_of_range]
    assert stats.frames == len(reference)
    assert stats.remote == sum(m.is_remote_frame for m in reference)
    assert stats.error == sum(m.is_error_frame for m in reference)
    assert stats.decoded + stats.no_signals == len(data_frames)
    assert stats.unknown_total == len(out_of_range)
    _, rows = read_csv(tmp_path / "s.csv")
    assert [next(v for k, v in r.items() if k != "time_s" and v) for r in rows] == [
        str(m.data[0]) for m in data_frames if len(m.data)
    ]


_MEMORY_PROBE = """
import sys
from pathlib import Path
from hilbench.benchmarks.replay_decode import peak_rss_kib
from hilbench.protocol.dbc import load_trace_dbc
from hilbench.replay.decode import decode_trace
from hilbench.replay.traces import open_trace
db = load_trace_dbc(sys.argv[2])
before = peak_rss_kib()
stats = decode_trace(open_trace(sys.argv[1]), db, Path(sys.argv[1] + ".csv"), dbc_path=sys.argv[2])
after = peak_rss_kib()
print(stats.decoded, before, after)
"""


def test_decode_streams_in_bounded_memory(tmp_path: Path) -> None:
    # 400 000 frames: 16 MB of text, > 140 MB as frame tuples in a list; streaming stays flat
    path = tmp_path / "big.log"
    with open(path, "w") as f:
        f.writelines(f"(1700000000.{i:06d}) can0 100#{i % 256:02X}00{i % 7:02X}0000000000 R\n" for i in range(400_000))
    out = subprocess.run(
        [sys.executable, "-c", _MEMORY_PROBE, str(path), str(FIXTURE_DBC)], check=True, capture_output=True, text=True
    ).stdout.split()
    decoded, before_kib, after_kib = map(int, out)
    assert decoded == 400_000
    assert after_kib - before_kib < 20 * 1024, f"peak RSS grew by {(after_kib - before_kib) / 1024:.0f} MiB"


_RSS_PROBE = """
import sys
from pathlib import Path
from hilbench.benchmarks.replay_decode import peak_rss_kib
from hilbench.cli.main import main
rc = main(["replay", sys.argv[1], "--decode", "--dbc", sys.argv[2], "--out", sys.argv[1] + sys.argv[3]])
print(rc, peak_rss_kib())
"""


def test_peak_rss_of_ten_times_the_frames_grows_less_than_20_percent(tmp_path: Path) -> None:
    """Whole ``replay --decode`` processes to CSV: N and 10 N frames of a 2,352-signal DBC.

    (Parquet is not held to it: its footer keeps metadata per row group and column, which grows
    with the trace; 5,000 -> 50,000 frames measured 177 -> 240 MiB on 2026-12-16.)"""
    from hilbench.benchmarks.replay_big import _write_log
    from hilbench.replay.synthetic import big_dbc, big_trace_frames

    dbc = tmp_path / "big.dbc"
    big_dbc(dbc)
    for n in (20_000, 200_000):
        _write_log(tmp_path / f"{n}.log", big_trace_frames(n))
    for suffix, n in ((".csv", 20_000),):
        peaks = []
        for trace in (f"{n}.log", f"{10 * n}.log"):
            out = (
                subprocess.run(
                    [sys.executable, "-c", _RSS_PROBE, str(tmp_path / trace), str(dbc), suffix],
                    check=True,
                    capture_output=True,
                    text=True,
                )
                .stdout.splitlines()[-1]
                .split()
            )
            assert out[0] == "0"
            peaks.append(int(out[1]))
        assert peaks[1] < 1.2 * peaks[0], f"{suffix}: peak RSS {peaks[0] / 1024:.0f} -> {peaks[1] / 1024:.0f} MiB"
