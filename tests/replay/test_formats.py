"""Trace readers: the fast candump parser against python-can's, every fixture format, third-party traces."""

from __future__ import annotations

import io
import subprocess
import sys
from pathlib import Path

import can
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hilbench.replay.badinput import BadInput
from hilbench.replay.candump import iter_candump
from hilbench.replay.traces import open_trace
from hilbench.transport.frames import (
    FD_LENGTHS,
    FLAG_BRS,
    FLAG_ERROR,
    FLAG_ESI,
    FLAG_FD,
    FLAG_REMOTE,
    FLAG_RX,
    Frame,
    format_frame,
)

from .helpers import DATA, FIXTURE_SUFFIXES, ROOT, THIRD_PARTY_ABSENT, or_skip, third_party_traces

_FLAG_MASK = FLAG_FD | FLAG_BRS | FLAG_ESI | FLAG_REMOTE | FLAG_ERROR


@st.composite
def messages(draw: st.DrawFn) -> can.Message:
    ext = draw(st.booleans())
    aid = draw(st.integers(0, 0x1FFFFFFF if ext else 0x7FF))
    kind = draw(st.sampled_from(["classic", "fd", "remote"]))
    t = draw(st.integers(0, 10**12)) / 1e6
    rx = draw(st.booleans())
    if kind == "remote":
        return can.Message(
            timestamp=t, arbitration_id=aid, is_extended_id=ext, is_remote_frame=True, dlc=0, is_rx=rx, channel="vcan0"
        )
    n = draw(st.sampled_from(sorted(FD_LENGTHS)) if kind == "fd" else st.integers(0, 8))
    data = draw(st.binary(min_size=n, max_size=n))
    return can.Message(
        timestamp=t,
        arbitration_id=aid,
        is_extended_id=ext,
        data=data,
        is_fd=kind == "fd",
        bitrate_switch=kind == "fd" and draw(st.booleans()),
        error_state_indicator=kind == "fd" and draw(st.booleans()),
        is_rx=rx,
        channel="vcan0",
    )


@settings(max_examples=300, deadline=None)
@given(st.lists(messages(), min_size=1, max_size=20))
def test_fast_candump_parser_reads_what_python_can_reads(msgs: list[can.Message]) -> None:
    msgs.sort(key=lambda m: m.timestamp)
    text = io.StringIO()
    writer = can.CanutilsLogWriter(text)
    for m in msgs:
        writer.on_message_received(m)
    lines = text.getvalue()
    reference = list(can.CanutilsLogReader(io.StringIO(lines)))
    ours = list(iter_candump(io.StringIO(lines), "mem.log", BadInput()))
    assert len(ours) == len(reference) == len(msgs)
    for f, m in zip(ours, reference, strict=True):
        assert f[0] == m.timestamp
        assert (f[1], f[2], f[4]) == (m.arbitration_id, m.is_extended_id, bytes(m.data or b""))
        assert bool(f[3] & FLAG_FD) == m.is_fd and bool(f[3] & FLAG_BRS) == m.bitrate_switch
        assert bool(f[3] & FLAG_ESI) == m.error_state_indicator
        assert bool(f[3] & FLAG_REMOTE) == m.is_remote_frame and bool(f[3] & FLAG_RX) == m.is_rx
        assert f[6] == m.channel


def test_candump_writer_keeps_remote_dlc_and_error_class() -> None:
    frames: list[Frame] = [
        (1.0, 0x123, False, FLAG_REMOTE | FLAG_RX, b"", 5, "can0", 0),
        (1.5, 0x004, True, FLAG_ERROR | FLAG_RX, bytes([0, 4, 0, 0, 0, 0, 0, 0]), 8, "can0", 0),
        (2.0, 0x1ABCDEF0, True, FLAG_FD | FLAG_ESI, bytes(12), 12, "can0", 0),
    ]
    text = "".join(format_frame(f, "can0") for f in frames)
    assert text.splitlines() == [
        "(1.000000) can0 123#R5 R",
        "(1.500000) can0 20000004#0004000000000000",
        "(2.000000) can0 1ABCDEF0##2000000000000000000000000 T",
    ]
    back = list(iter_candump(io.StringIO(text), "mem.log", BadInput()))
    assert [(f[1], f[2], f[3] & _FLAG_MASK, f[4], f[5]) for f in back] == [
        (f[1], f[2], f[3] & _FLAG_MASK, f[4], f[5]) for f in frames
    ]


def _key(frames: list[Frame]) -> list[tuple[object, ...]]:
    """Relative time (µs), ID, format, flags, data, DLC: what every format must agree on."""
    t0 = frames[0][0]
    return [(round((f[0] - t0) * 1e6), f[1], f[2], f[3] & _FLAG_MASK, f[4], f[5]) for f in frames]


def _writer_limits(suffix: str, key: list[tuple[object, ...]]) -> list[tuple[object, ...]]:
    """What python-can's writer for ``suffix`` can carry of the .log frames (see writers.py)."""
    fmt = suffix.split(".")[1]
    out = []
    for t, aid, ext, flags, data, dlc in key:
        assert isinstance(flags, int)
        if fmt == "trc" and flags & (FLAG_FD | FLAG_REMOTE | FLAG_ERROR):
            continue  # TRCWriter drops them
        if fmt == "asc" and flags & FLAG_ERROR:
            aid, data, dlc = 0, b"", 0  # ASC 'ErrorFrame' has no ID or data
        if fmt == "csv":
            flags &= ~(FLAG_BRS | FLAG_ESI)  # CSV has no FD flags (length > 8 marks FD)
        out.append((t, aid, ext, flags, data, dlc))
    return out


@pytest.mark.parametrize("suffix", FIXTURE_SUFFIXES)
def test_fixture_formats_carry_the_same_frames(suffix: str) -> None:
    log = _key(list(open_trace(DATA / "trace.log").frames(BadInput())))
    got = _key(list(open_trace(DATA / f"trace{suffix}").frames(BadInput())))
    assert got == _writer_limits(suffix, log)
    # and python-can's own reader sees as many frames
    assert len(got) == sum(1 for _ in can.LogReader(DATA / f"trace{suffix}"))


def test_fixture_script_regenerates_the_committed_fixtures(tmp_path: Path) -> None:
    subprocess.run(
        [sys.executable, ROOT / "scripts" / "make_trace_fixtures.py", "--out", tmp_path],
        check=True,
        capture_output=True,
    )
    for suffix in FIXTURE_SUFFIXES:
        fresh = list(open_trace(tmp_path / f"trace{suffix}").frames(BadInput()))
        committed = list(open_trace(DATA / f"trace{suffix}").frames(BadInput()))
        assert [f[:7] for f in fresh] == [f[:7] for f in committed], suffix


@pytest.mark.parametrize("path", or_skip(third_party_traces()), ids=lambda p: p.name)
def test_third_party_trace_reads_like_python_can(path: Path) -> None:
    reference = list(can.LogReader(path))
    ours = list(open_trace(path).frames(BadInput()))
    assert len(ours) == len(reference)
    for f, m in zip(ours, reference, strict=True):
        assert (f[0], f[1], f[2]) == (m.timestamp, m.arbitration_id, m.is_extended_id)
        assert f[4] == (b"" if m.is_remote_frame else bytes(m.data))
        assert bool(f[3] & FLAG_FD) == m.is_fd and bool(f[3] & FLAG_REMOTE) == m.is_remote_frame
        assert bool(f[3] & FLAG_ERROR) == m.is_error_frame and f[6] == m.channel


def test_third_party_folder_present_or_skipped() -> None:
    if not third_party_traces():
        pytest.skip(THIRD_PARTY_ABSENT)
    names = {p.name for p in third_party_traces()}
    assert {".asc", ".blf", ".trc", ".gz"} <= {Path(n).suffix for n in names}
