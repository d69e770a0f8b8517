"""Trace recorder: every frame python-can reads back, in each format; .log lines flushed per batch."""

from __future__ import annotations

import can
import pytest

from hilbench.runtime.recorder import TraceRecorder


def frames(n):
    return [
        can.Message(
            timestamp=1_700_000_000.0 + 0.01 * i,
            arbitration_id=0x100 + i % 7,
            data=bytes([i % 256, (i * 7) % 256, 3]),
            is_extended_id=False,
            is_rx=bool(i % 2),
            channel="vcan0",
        )
        for i in range(n)
    ]


@pytest.mark.parametrize("fmt", ["log", "asc", "blf"])
def test_every_frame_reads_back(tmp_path, fmt):
    path = tmp_path / f"t.{fmt}"
    rec = TraceRecorder(path, fmt, flush_every=3)
    sent = frames(250)
    for i, m in enumerate(sent):
        rec.on_message_received(m)
        if i % 10 == 9:
            rec.end_batch()
    rec.stop()
    rec.stop()  # idempotent
    with can.LogReader(path) as reader:
        back = list(reader)
    assert rec.frames == len(back) == len(sent)
    for a, b in zip(sent, back):
        assert (a.arbitration_id, bytes(a.data)) == (b.arbitration_id, bytes(b.data))
        # relative timing kept in every format (python-can's ASC writer starts its times at 0)
        assert b.timestamp - back[0].timestamp == pytest.approx(a.timestamp - sent[0].timestamp, abs=1e-5)


def test_log_is_readable_before_stop_after_each_flush(tmp_path):
    path = tmp_path / "t.log"
    rec = TraceRecorder(path, "log", flush_every=2)
    sent = frames(40)
    try:
        for batch in range(4):
            for m in sent[batch * 10 : (batch + 1) * 10]:
                rec.on_message_received(m)
            rec.end_batch()
            if batch % 2 == 1:  # flushed: everything so far is on disk, complete lines only
                with can.LogReader(path) as reader:
                    assert len(list(reader)) == (batch + 1) * 10
    finally:
        rec.stop()


def test_unknown_format():
    with pytest.raises(ValueError, match="trace format"):
        TraceRecorder("x.mf4", "mf4")


def test_log_keeps_remote_frame_dlc_and_error_frame_data(tmp_path):
    """The candump formatter keeps what python-can's CanutilsLogWriter drops (issue 14); read back
    with python-can's own reader."""
    path = tmp_path / "t.log"
    rec = TraceRecorder(path, "log", channel="vcan0")
    sent = [
        can.Message(
            timestamp=10.0 + n / 100,
            arbitration_id=0x1C0 + n,
            is_extended_id=bool(n % 2),
            is_remote_frame=True,
            dlc=n,
            channel="vcan0",
        )
        for n in range(9)
    ]
    sent.append(
        can.Message(
            timestamp=11.0,
            is_error_frame=True,
            arbitration_id=0x84,
            data=bytes([0, 8, 0, 0, 0, 0, 0, 0]),
            channel="vcan0",
        )
    )
    for m in sent:
        rec.on_message_received(m)
    rec.stop()
    with can.LogReader(path) as reader:
        back = list(reader)
    assert [(m.arbitration_id, m.is_extended_id, m.is_remote_frame, m.dlc) for m in back[:9]] == [
        (m.arbitration_id, m.is_extended_id, True, m.dlc) for m in sent[:9]
    ]
    # python-can's reader flags error frames with the bus-error class bit 0x80 only, and drops their
    # data: the line itself keeps class bits and data as candump writes them
    assert back[9].is_error_frame
    assert path.read_text().splitlines()[9].split()[2] == "20000084#0008000000000000"


def _reference_lines(msgs, channel):
    """candump lines from the frame record and formatter the replay side shares (not the fast path)."""
    from hilbench.transport.frames import format_frame, from_message

    out, last = [], None
    for m in msgs:
        t = m.timestamp or 0.0
        t = last if last is not None and t < last else t
        last = t
        ch = m.channel if m.channel is not None else channel
        name = f"can{ch}" if isinstance(ch, int) or (isinstance(ch, str) and ch.isdigit()) else str(ch)
        out.append(format_frame((t, *from_message(m, 0)[1:]), name))
    return "".join(out)


def test_log_lines_of_the_data_frame_path_equal_the_frame_formatter(tmp_path):
    """Data frames take a direct line (no frame record); every kind of frame must still give
    the line of :func:`format_frame`, also through :meth:`TraceRecorder.record`."""
    msgs = [
        can.Message(
            timestamp=100.0 + 0.001 * i - (0.5 if i == 7 else 0.0),  # one frame back in time: clamped
            arbitration_id=(0x1ABCDEF0 + i) if i % 4 == 1 else 0x100 + i,
            is_extended_id=i % 4 == 1,
            is_remote_frame=i % 9 == 5,
            is_error_frame=i % 11 == 10,
            is_fd=i % 13 == 12,
            bitrate_switch=i % 13 == 12,
            dlc=3 if i % 9 == 5 else None,
            data=None if i % 9 == 5 else bytes(range(i % 9)),
            is_rx=bool(i % 2),
            channel=("vcan0", 0, "1", None)[i % 4],
        )
        for i in range(40)
    ]
    path = tmp_path / "t.log"
    rec = TraceRecorder(path, "log", channel="hilbench0")
    for i, m in enumerate(msgs):
        if i % 3 == 0 and not (m.is_extended_id or m.is_remote_frame or m.is_error_frame or m.is_fd):
            rec.record(m.timestamp, m.arbitration_id, bytes(m.data), rx=m.is_rx, channel=m.channel)
        else:
            rec.on_message_received(m)
    rec.stop()
    assert path.read_text() == _reference_lines(msgs, "hilbench0")
    # the same frames handed over in batches (a drain's worth each): the same lines
    batched = tmp_path / "b.log"
    rec = TraceRecorder(batched, "log", channel="hilbench0")
    for i in range(0, len(msgs), 7):
        rec.on_messages_received(msgs[i : i + 7])
    rec.stop()
    assert batched.read_text() == path.read_text() and rec.frames == len(msgs)


@pytest.mark.parametrize("fmt", ["asc", "blf"])
def test_record_reads_back_in_python_cans_formats(tmp_path, fmt):
    path = tmp_path / f"t.{fmt}"
    rec = TraceRecorder(path, fmt)
    for i in range(30):
        rec.record(50.0 + 0.01 * i, 0x200 + i, bytes([i, 255 - i]), rx=bool(i % 2), channel="vcan0")
    rec.stop()
    with can.LogReader(path) as reader:
        back = list(reader)
    assert [(m.arbitration_id, bytes(m.data), m.is_rx) for m in back] == [
        (0x200 + i, bytes([i, 255 - i]), bool(i % 2)) for i in range(30)
    ]


@pytest.mark.parametrize("fmt", ["log", "asc"])
def test_record_sent_writes_what_record_writes_frame_by_frame(tmp_path, fmt):
    """The batch of a cycle's sent frames gives the lines of one ``record`` per frame (incl. a clamped time)."""
    batches = [
        (10.0 + 0.01 * k - (0.5 if k == 3 else 0.0), [(0x100 + i, bytes(range(i))) for i in range(k % 9)])
        for k in range(12)
    ]
    ref_path, got_path = tmp_path / f"ref.{fmt}", tmp_path / f"got.{fmt}"
    ref, got = TraceRecorder(ref_path, fmt, channel="vcan0"), TraceRecorder(got_path, fmt, channel="vcan0")
    for t, frames in batches:
        for fid, data in frames:
            ref.record(t, fid, data, rx=False, channel="vcan0")
        got.record_sent(t, frames, channel="vcan0")
    ref.stop()
    got.stop()
    assert got.frames == ref.frames == sum(len(f) for _, f in batches)
    strip = (
        (lambda text: [ln for ln in text.splitlines() if not ln.startswith("date ")])
        if fmt == "asc"
        else str.splitlines
    )
    assert strip(got_path.read_text()) == strip(ref_path.read_text())
