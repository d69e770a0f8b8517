"""Every DBC message round-trips encode→decode within its resolution; garbage is counted."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hilbench.paths import DEFAULT_DBC
from hilbench.protocol.codec import RxFrame, RxTable, TxFrame
from hilbench.protocol.dbc import load_bench_dbc

DBC = load_bench_dbc(DEFAULT_DBC)


def draw_values(data, info):
    """One value per data signal of ``info``, anywhere in its DBC range."""
    return [
        data.draw(st.floats(lo, hi, allow_nan=False), label=sig)
        for sig, lo, hi in zip(info.signals, info.minimum, info.maximum)
    ]


@pytest.mark.parametrize("name", sorted(DBC.messages))
@settings(max_examples=60, deadline=None)
@given(data=st.data())
def test_round_trip_within_resolution(name, data):
    info = DBC.message(name)
    values = draw_values(data, info)
    tx, rx = TxFrame(DBC, name), RxFrame(DBC, name)
    frame = tx.encode(values)
    assert len(frame) == info.dlc
    assert rx.accept(frame, 0)
    for sig, v, got, res in zip(info.signals, values, rx.values, info.resolution):
        assert abs(got - v) <= res / 2 + 1e-9 * max(1.0, abs(v)), (sig, v, got)


def test_out_of_range_values_are_clamped_not_raised():
    info = DBC.message("BCU1_Status")
    tx, rx = TxFrame(DBC, "BCU1_Status"), RxFrame(DBC, "BCU1_Status")
    values = [5000.0, -3.0, math.nan, 1, 0, 0, 0, 300]
    assert rx.accept(tx.encode(values), 0)
    assert list(rx.values) == [info.maximum[0], 0.0, 0.0, 1, 0, 0, 0, 255]


def test_bad_frames_never_become_data_and_are_counted():
    tx = TxFrame(DBC, "BCU2_Status")
    rx = RxFrame(DBC, "BCU2_Status")
    table = RxTable(DBC, [rx])
    good = tx.encode([100.0, 50.0, 60.0, 1, 0, 0, 0, 1])
    assert table.feed(rx.frame_id, good, 10) is rx
    snapshot = rx.values.copy()
    corrupt = bytearray(tx.encode([900.0, 900.0, 500.0, 0, 1, 2, 3, 2]))
    corrupt[3] ^= 0x10
    assert table.feed(rx.frame_id, corrupt, 20) is None
    assert table.feed(rx.frame_id, bytes(good[:5]), 30) is None  # wrong DLC
    assert table.feed(0x7A5, b"\x01\x02", 40) is None  # unknown ID
    assert table.feed(0x1ABCDEF, b"", 50, extended=True) is None
    assert table.feed(0x200, b"", 60, error=True) is None
    assert table.feed(rx.frame_id, b"", 70, remote=True) is None
    assert table.feed(DBC.message("PC_TrainCmd").frame_id, b"\0" * 5, 80) is None  # known, not subscribed
    assert (rx.values == snapshot).all()
    assert rx.last_valid_ns == 10
    stats = table.stats()
    assert stats["messages"]["BCU2_Status"] == {
        "frames": 3,
        "usable": 1,
        "rejected": 0,
        "decode_errors": 0,
        "CRC error": 1,
        "wrong DLC": 1,
    }
    assert stats["unknown_ids"] == {"7A5": 1, "01ABCDEFx": 1}
    assert stats["error_frames"] == 1 and stats["remote_frames"] == 1
    assert table.ignored_ids[DBC.message("PC_TrainCmd").frame_id] == 1


def test_validator_rejects_frames():
    rx = RxFrame(DBC, "BCU1_Status", validator=lambda v: None if v[-1] == 5 else "delayed")
    tx = TxFrame(DBC, "BCU1_Status")
    assert not rx.accept(tx.encode([1, 1, 1, 0, 0, 0, 0, 4]), 1)
    assert rx.last_fault == "delayed" and math.isnan(rx.values[0])
    assert rx.accept(tx.encode([1, 1, 1, 0, 0, 0, 0, 5]), 2)
    assert rx.last_fault is None and rx.values[-1] == 5


@pytest.mark.parametrize("name", sorted(DBC.messages))
@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_compiled_layout_is_bit_identical_to_cantools(name, data):
    info = DBC.message(name)
    values = draw_values(data, info)
    fast, slow = TxFrame(DBC, name), TxFrame(DBC, name, use_cantools=True)
    assert fast._layout is not None  # every bench message is little-endian integers
    frame = fast.encode(values)
    assert frame == slow.encode(values)
    a, b = RxFrame(DBC, name), RxFrame(DBC, name, use_cantools=True)
    assert a.accept(frame, 0) and b.accept(frame, 0)
    assert list(a.values) == list(b.values)
    # and against a plain cantools decode of the same bytes
    plain = DBC.cantools_message(name).decode(bytes(frame), decode_choices=False)
    assert [plain[s] for s in info.signals] == list(a.values)
