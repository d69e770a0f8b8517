"""``hilbench replay --decode`` progress: a bar on stderr for large traces, same CSV, plain lines off a TTY."""

from __future__ import annotations

import io
import re

import hilbench.replay.decode as decode_mod
import hilbench.replay.progress as progress_mod
from hilbench.benchmarks.replay_decode import write_bench_trace
from hilbench.protocol.dbc import load_trace_dbc
from hilbench.replay.decode import PROGRESS_EVERY_FRAMES, decode_trace
from hilbench.replay.progress import PROGRESS_MIN_BYTES, DecodeProgress
from hilbench.replay.traces import open_trace

from .helpers import BENCH_DBC, DATA, FIXTURE_DBC

LINE = re.compile(
    r"decode (?P<name>\S+)  \[[#·]{30}\]  (?P<mb>[\d.]+)/(?P<total>[\d.]+) MB  +(?P<pct>[\d.]+)%  "
    r"(?P<frames>\d+) frames  (?P<rate>\d+|-) frames/s  ETA (?P<eta>[\d:]+|-)"
)


def test_large_trace_decode_shows_bytes_frames_and_eta_and_writes_the_same_csv(tmp_path, cli):
    trace = tmp_path / "big.log"
    n_frames = 110_000
    write_bench_trace(BENCH_DBC, trace, n_frames)
    size = trace.stat().st_size
    assert size > PROGRESS_MIN_BYTES and n_frames > PROGRESS_EVERY_FRAMES
    rc, out, err = cli("replay", trace, "--decode", "--out", tmp_path / "with_bar.csv", "--dbc", BENCH_DBC)
    assert rc == 0 and f": {n_frames} frames, " in out
    lines = err.splitlines()
    assert "\r" not in err and "\x1b" not in err  # not a terminal: plain lines
    parsed = [LINE.fullmatch(line) for line in lines]
    assert all(parsed), lines
    first, last = parsed[0], parsed[-1]
    assert int(first["frames"]) == PROGRESS_EVERY_FRAMES  # first report after 64k frames
    assert 0 < float(first["pct"]) < 100
    assert int(last["frames"]) == n_frames and last["pct"] == "100.0" and last["eta"] == "0:00:00"
    assert float(last["total"]) == round(size / 1e6, 1) and last["mb"] == last["total"]
    decode_trace(open_trace(trace), load_trace_dbc(BENCH_DBC), tmp_path / "plain.csv", dbc_path=BENCH_DBC)
    assert (tmp_path / "with_bar.csv").read_bytes() == (tmp_path / "plain.csv").read_bytes()


def test_small_trace_decode_has_no_bar(tmp_path, cli):
    rc, _, err = cli("replay", DATA / "trace.log", "--decode", "--out", tmp_path / "s.csv", "--dbc", FIXTURE_DBC)
    assert rc == 0 and err == ""


def test_compressed_and_selected_decode_counts_frames_read_and_ends_at_the_file_size(tmp_path, cli, monkeypatch):
    """.gz: the position is in compressed bytes; with --id the bar counts frames read, not selected."""
    monkeypatch.setattr(progress_mod, "PROGRESS_MIN_BYTES", 0)
    monkeypatch.setattr(decode_mod, "PROGRESS_EVERY_FRAMES", 16)
    n_frames = sum(1 for line in (DATA / "trace.log").read_text().splitlines() if line.startswith("("))
    rc, _, err = cli(
        "replay", DATA / "trace.log.gz", "--decode", "--out", tmp_path / "s.csv", "--dbc", FIXTURE_DBC, "--id", "0x100"
    )
    assert rc == 0
    parsed = [LINE.fullmatch(line) for line in err.splitlines()]
    assert all(parsed) and parsed[0]["frames"] == "16"
    assert parsed[-1]["frames"] == str(n_frames) and parsed[-1]["pct"] == "100.0"


def test_rate_is_frames_per_second_and_eta_follows_the_bytes():
    t = [0.0]
    bar = DecodeProgress(1000, "decode x", io.StringIO(), tty=False, clock=lambda: t[0])
    t[0] = 2.0
    bar.advance(5000, 250)  # a quarter of the file in 2 s: 6 s to go; 2500 frames/s
    assert bar.rate == 2500.0
    assert bar.eta_s == 6.0
    assert bar.line().endswith("5000 frames  2500 frames/s  ETA 0:00:06")
