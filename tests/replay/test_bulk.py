"""The bulk (per block) decode path of ``replay --decode``.

- The bulk candump reader (:func:`candump_blocks`, numpy over a chunk of lines) against the
  line reader (:func:`iter_candump`, checked against python-can in test_formats): on random
  mixes of every line form and every malformed form, strict and ``--skip-bad``, read in
  pieces of every size: the same frames, the same reports, the same first error.
- The bulk number text (:mod:`hilbench.replay.numtext`) against Python's ``format``.
- Cells of a DBC with negative and offset scales (``-0.0`` cells) against cantools' values as
  Python formats them.
- A fresh ``hilbench replay --decode`` of a candump trace does not import asammdf (pandas), and
  python-can's MF4 reader still works after it was deferred.
"""

from __future__ import annotations

import io
import random
import subprocess
import sys
from pathlib import Path
from typing import Any, Literal, cast

import cantools
import numpy as np
import pytest
from cantools.database.can import Database, Message, Signal
from cantools.database.conversion import BaseConversion

from hilbench.errors import ReplayError
from hilbench.replay.badinput import BadInput
from hilbench.replay.candump import candump_blocks, iter_candump
from hilbench.replay.decode import decode_trace
from hilbench.replay.fastdecode import format_spec
from hilbench.replay.numtext import fixed_text, micro_text
from hilbench.replay.traces import open_trace
from hilbench.replay.writers import write_trace
from hilbench.transport.frames import FLAG_RX

from .helpers import ROOT

_GOOD = [
    "(1700000000.000100) can0 123#1122334455667788 R\n",
    "(1700000000.000200) can1 12345678#11 T\n",
    "(1700000000.000300) can0 7FF#\n",
    "(5.5) vcan0 000#00112233\n",
    "(1700000000.000400) can0 1AB#R\n",
    "(1700000000.000500) can0 1AB#R4\n",
    "(1700000000.000600) can0 123##1001122\n",
    "(1700000000.000700) can0 20000080#0000000000000000\n",
    "(1700000000.000800) can0 123#1122334455667788_C\n",
    "(1700000000.000900) can0 123#11\r\n",
    "\n",
    "   \n",
    "(1700000000.001000)  can0 123#11\n",
    "(1700000000.001100)\tcan0 123#11\n",
    "(0.000001) can0 123#aBcD t\n",
]
_BAD = [
    "garbage\n",
    "(x) can0 123#11\n",
    "(nan) can0 123#11\n",
    "(inf) can0 1#1\n",
    "(1.0) can0 800#11\n",
    "(1.0) can0 123#1G\n",
    "(1.0) can0 123#112233445566778899\n",
    "(1.0) can0 FFFFFFFF#00\n",
    "(1.0) can0 123456789#00\n",
    "(1.0) can0 123#11 X\n",
    "(1.0) can0 123#111\n",
    "(1.0.0) can0 123#11\n",
    "(12345678901234567.5) can0 123#11\n",
    "(1e3) can0 123#11\n",
    "(0.5) can0 12#11\n",
    "(-1.0) can0 123#11\n",
    "(1.) can0 123#11\n",
    "(.5) can0 123#11\n",
    "()\n",
    "(1.0) can0\n",
    "(1.0) can0 #11\n",
    "(1.0) can0 123#11 R extra\n",
    "(1700000000.000050) can0 123#11\n",  # backwards after most good lines
    "\xe9(1.0) can0 123#11\n",
]


def _read(raw: bytes, bulk: bool, skip_bad: bool, piece: int) -> Any:
    """(frames without their channel, counts, first reports) or (error type, message)."""
    bad = BadInput(skip_bad=skip_bad)
    try:
        if bulk:
            blocks = candump_blocks(io.BytesIO(raw), "m.log", bad, need_frames=True, piece=piece)
            frames = [block.frame(i) for block in blocks for i in range(len(block))]
        else:
            text = io.StringIO(raw.decode("utf-8", errors="surrogateescape"), newline="")
            frames = list(iter_candump(iter(text.readline, ""), "m.log", bad, need_frames=True))
    except ReplayError as e:
        return "ReplayError", str(e)
    return [f[:6] + f[7:] for f in frames], dict(bad.counts), dict(bad.first)


@pytest.mark.parametrize("seed", range(3))
def test_bulk_reader_equals_line_reader(seed: int) -> None:
    rng = random.Random(seed)
    compared = fast = 0
    for _ in range(150):
        lines = [rng.choice(_GOOD if rng.random() < 0.8 else _BAD) for _ in range(rng.randrange(0, 40))]
        text = "".join(lines)
        if text and rng.random() < 0.2:
            text = text[: -rng.randrange(1, 5)]  # last line cut off
        raw = text.encode("utf-8", errors="surrogateescape")
        for skip_bad in (False, True):
            piece = rng.choice([3, 64, 1 << 19])
            line_reader = _read(raw, False, skip_bad, 0)
            assert _read(raw, True, skip_bad, piece) == line_reader, (skip_bad, piece, text)
            compared += 1
            fast += isinstance(line_reader[0], list) and len(line_reader[0]) > 0
    assert compared == 300 and fast > 100


def test_bulk_reader_reads_a_big_trace_as_the_line_reader(tmp_path: Path) -> None:
    rng = random.Random(5)
    frames = [
        (1.7e9 + i * 1e-4, rng.randrange(0x800), False, FLAG_RX, rng.randbytes(rng.randrange(9)), 0, "can0", 0)
        for i in range(40_000)
    ]
    frames = [(*f[:5], len(f[4]), *f[6:]) for f in frames]
    path = tmp_path / "t.log"
    write_trace(path, frames)
    with open(path, "rb") as raw:
        bulk = [b.frame(i)[:6] for b in candump_blocks(raw, path, BadInput()) for i in range(len(b))]
    with open(path, encoding="ascii") as text:
        lines = [fr[:6] for fr in iter_candump(text, path, BadInput())]
    assert bulk == lines and len(bulk) == 40_000


def test_fixed_text_is_python_format() -> None:
    rng = random.Random(1)
    values = [rng.choice([0, 1, 9, 10, 99, 100, rng.randrange(10 ** rng.randrange(1, 18))]) for _ in range(20_000)]
    decimals = [rng.randrange(0, 8) for _ in values]
    negative = [rng.random() < 0.4 for _ in values]
    blob, lengths = fixed_text(np.array(values), np.array(decimals), np.array(negative), sep=ord(","))
    expected = [
        ("-" if neg else "") + (format(v // 10**d, "d") + "." + format(v % 10**d, f"0{d}d") if d else format(v, "d"))
        for v, d, neg in zip(values, decimals, negative, strict=True)
    ]
    assert blob.tobytes().decode() == ",".join(expected) + ","
    assert lengths.tolist() == [len(e) for e in expected]


def test_time_text_is_python_format_or_declines() -> None:
    rng = random.Random(2)
    seconds = np.array([rng.random() * 10 ** rng.randrange(-3, 10) for _ in range(50_000)] + [0.0, 1e-4, 3.25])
    text = micro_text(seconds)
    assert text is not None and text[0].tobytes().decode() == "".join(f"{s:.6f}" for s in seconds.tolist())
    assert micro_text(np.array([1.0, 0.0000005])) is None  # a half microsecond: Python's rounding decides
    assert micro_text(np.array([-1.0])) is None


_LAYOUT: list[tuple[int, Literal["little_endian", "big_endian"], bool]] = [
    (0, "little_endian", True),
    (8, "little_endian", False),
    (23, "big_endian", True),
]


def _odd_scale_dbc(path: Path) -> Database:
    """Scales and offsets whose float products land near zero from either side (``-0.0`` cells)."""
    scales = [(-0.1, 0.0), (0.1, -0.3), (0.01, 0.07), (0.5, -40.0), (-0.25, 1.5), (0.3, -0.9), (2, 100), (1, 0)]
    messages = []
    for i, (scale, offset) in enumerate(scales):
        signals = [
            Signal(
                f"S{i}_{j}",
                start=start,
                length=8,
                byte_order=order,
                is_signed=signed,
                conversion=BaseConversion.factory(scale=scale, offset=offset, is_float=False),
            )
            for j, (start, order, signed) in enumerate(_LAYOUT)
        ]
        messages.append(Message(frame_id=0x200 + i, name=f"M{i}", length=3, signals=signals))
    db = Database(messages=messages)
    db.refresh()
    path.write_text(db.as_dbc_string())
    loaded = cantools.database.load_file(path)
    assert isinstance(loaded, Database)
    return loaded


def test_block_cells_are_cantools_values_as_python_formats_them(tmp_path: Path) -> None:
    dbc = tmp_path / "odd.dbc"
    db = _odd_scale_dbc(dbc)
    rng = random.Random(3)
    frames = []
    for i in range(4000):
        msg = rng.choice(db.messages)
        data = bytes(rng.choice([0, 1, 3, 7, 9, 80, 0xFF, 0xFD, rng.randrange(256)]) for _ in range(3))
        frames.append((10.0 + i * 1e-3, msg.frame_id, False, FLAG_RX, data, 3, "can0", 0))
    trace = tmp_path / "t.log"
    write_trace(trace, frames)
    out = tmp_path / "t.csv"
    decode_trace(open_trace(trace), db, out, dbc_path=dbc)
    header, *rows = [line.split(",") for line in out.read_text().splitlines()]
    col = {name: j for j, name in enumerate(header)}
    by_id = {m.frame_id: m for m in db.messages}
    negative_zero = 0
    for row, frame in zip(rows, frames, strict=True):
        msg = by_id[frame[1]]
        values = cast("dict[str, float]", msg.decode(frame[4], decode_choices=False))
        assert row[0] == f"{frame[0] - frames[0][0]:.6f}"
        for sig in msg.signals:
            text = row[col[f"{msg.name}.{sig.name}"]]
            assert text == format(values[sig.name], format_spec(sig)), (msg.name, sig.name, frame[4].hex())
            negative_zero += text.startswith("-") and float(text) == 0.0
    assert len(rows) == len(frames) and negative_zero > 0


_PROBE = """
import sys
from hilbench.cli.main import main
rc = main(sys.argv[1:])
print(rc, "asammdf" in sys.modules, "pandas" in sys.modules)
"""

_MF4_PROBE = """
import sys
from hilbench.replay.pycan import import_can, mf4_ready
import_can()
import can
assert "asammdf" not in sys.modules
from hilbench.replay.badinput import BadInput
from hilbench.replay.traces import open_trace
mf4_ready()
with can.MF4Writer(sys.argv[1]) as w:
    for i in range(5):
        w.on_message_received(can.Message(timestamp=1.0 + i, arbitration_id=0x100 + i, data=bytes([i] * 8)))
frames = list(open_trace(sys.argv[1]).frames(BadInput()))
print(len(frames), [f[1] for f in frames])
"""


def test_candump_decode_does_not_import_asammdf(tmp_path: Path) -> None:
    trace = tmp_path / "t.log"
    write_trace(trace, [(1.0 + i * 1e-3, 0x100, False, FLAG_RX, bytes(8), 8, "can0", 0) for i in range(10)])
    dbc = tmp_path / "odd.dbc"
    _odd_scale_dbc(dbc)
    run = subprocess.run(
        [
            sys.executable,
            "-c",
            _PROBE,
            "replay",
            str(trace),
            "--decode",
            "--dbc",
            str(dbc),
            "--out",
            str(tmp_path / "o.csv"),
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert run.stdout.splitlines()[-1].split() == ["0", "False", "False"], run.stderr


def test_mf4_traces_read_after_asammdf_was_deferred(tmp_path: Path) -> None:
    pytest.importorskip("asammdf")
    run = subprocess.run(
        [sys.executable, "-c", _MF4_PROBE, str(tmp_path / "t.mf4")], capture_output=True, text=True, cwd=ROOT
    )
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "5 [256, 257, 258, 259, 260]"
