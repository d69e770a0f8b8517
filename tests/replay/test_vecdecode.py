"""The batch (numpy) decode path of ``replay --decode`` against cantools as the independent decoder.

The generated production-size DBC (2,352 signals: big-endian, signed, scaled, value tables)
and every DBC at hand: a trace of random payloads written as candump, decoded to CSV by
:func:`decode_trace` (frame rows take the batch path), every cell compared with cantools'
``decode(decode_choices=False)`` of the same frame - to 1e-12, and for ``.Nf`` cells as the
exact decimal ``raw * scale + offset`` (cantools' raw value, the DBC's scale/offset in Decimal).
The other signals of the row are empty.
"""

from __future__ import annotations

import csv
import random
from decimal import Decimal
from pathlib import Path

import cantools
import pytest

from hilbench.replay.decode import decode_trace
from hilbench.replay.fastdecode import format_spec
from hilbench.replay.synthetic import big_dbc
from hilbench.replay.traces import open_trace
from hilbench.replay.vecdecode import batch_decoder
from hilbench.replay.writers import write_trace
from hilbench.transport.frames import FLAG_FD, FLAG_RX

from .helpers import FIXTURE_DBC, or_skip, third_party_dbcs


def _check_trace(db: cantools.database.Database, dbc: Path, tmp_path: Path, n_frames: int, seed: int) -> int:
    messages = [m for m in db.messages if m.signals and not m.is_container]
    rng = random.Random(seed)
    frames = []
    for i in range(n_frames):
        msg = rng.choice(messages)
        frames.append(
            (
                1.0 + i * 1e-4,
                msg.frame_id,
                msg.is_extended_frame,
                FLAG_RX | (FLAG_FD if msg.length > 8 else 0),
                rng.randbytes(msg.length),
                msg.length,
                "can0",
                0,
            )
        )
    trace = tmp_path / "t.log"
    write_trace(trace, frames)
    out = tmp_path / "t.csv"
    decode_trace(open_trace(trace), db, out, dbc_path=dbc)
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    header, rows = rows[0], rows[1:]
    col = {name: j for j, name in enumerate(header)}
    checked = 0
    by_id = {(m.frame_id, m.is_extended_frame): m for m in messages}
    decodable = []
    for frame in frames:
        msg = by_id[(frame[1], frame[2])]
        try:
            decodable.append(
                (
                    msg,
                    msg.decode(frame[4], decode_choices=False),
                    msg.decode(frame[4], decode_choices=False, scaling=False),
                )
            )
        except cantools.database.DecodeError:
            continue
    assert len(rows) == len(decodable)
    for row, (msg, scaled, raw) in zip(rows, decodable, strict=True):
        own = set()
        for sig in msg.signals:
            j = col[f"{msg.name}.{sig.name}"]
            own.add(j)
            text = row[j]
            if sig.name not in scaled:
                assert text == ""
                continue
            assert float(text) == pytest.approx(float(scaled[sig.name]), rel=1e-12, abs=1e-12, nan_ok=True)
            if format_spec(sig):
                exact = Decimal(raw[sig.name]) * Decimal(repr(sig.scale)) + Decimal(repr(sig.offset))
                assert Decimal(text) == exact, (msg.name, sig.name, text, exact)
            checked += 1
        assert all(row[j] == "" for j in range(1, len(row)) if j not in own and "." in header[j])  # not sa, priority
    return checked


def test_big_dbc_batch_decode_equals_cantools(tmp_path: Path) -> None:
    dbc = tmp_path / "big.dbc"
    big_dbc(dbc)
    db = cantools.database.load_file(dbc)
    assert all(batch_decoder(m) is not None for m in db.messages)  # every message takes the batch path
    signals = [s for m in db.messages for s in m.signals]
    assert sum(s.byte_order == "big_endian" for s in signals) > 500 and sum(s.is_signed for s in signals) > 300
    assert sum(bool(s.choices) for s in signals) > 100
    assert _check_trace(db, dbc, tmp_path, 6000, seed=14) > 40_000


@pytest.mark.parametrize("dbc", [FIXTURE_DBC, *or_skip(third_party_dbcs())], ids=lambda p: p.name)
def test_batch_decode_equals_cantools_for_every_dbc(dbc: Path, tmp_path: Path) -> None:
    db = cantools.database.load_file(dbc, strict=False)
    if not any(m.signals and not m.is_container for m in db.messages):
        pytest.skip(f"{dbc.name}: no message with signals")
    _check_trace(db, dbc, tmp_path, 3000, seed=len(dbc.name))
