"""``replay --decode --out FILE.mf4``: read back with asammdf, every signal's samples and times equal
cantools' own ``decode_message`` of the same frames (read by python-can's candump reader)."""

from __future__ import annotations

import logging
import random
import warnings
from pathlib import Path

import can
import cantools
import numpy as np
import pytest

from .helpers import BENCH_DBC, DATA, FIXTURE_DBC
from .test_realworld import J1939_DBC, MIXED_DBC, _line, _mixed_frames

NO_ASAMMDF = "MF4 output needs asammdf: pip install 'hilbench[mf4]'"


def _bench_trace(path: Path, n: int = 3000, seed: int = 14) -> None:
    """Random payloads of every message of the bench DBC, 1 ms apart (full length)."""
    db = cantools.database.load_file(BENCH_DBC)
    messages = [m for m in db.messages if m.signals]
    rng = random.Random(seed)
    lines = []
    for i in range(n):
        m = rng.choice(messages)
        ident = f"{m.frame_id:08X}" if m.is_extended_frame else f"{m.frame_id:03X}"
        sep = "##0" if m.length > 8 else "#"
        lines.append(f"({50.0 + i * 0.001:.6f}) can0 {ident}{sep}{rng.randbytes(m.length).hex().upper()}\n")
    path.write_text("".join(lines))


def _reference(trace: Path, dbc: Path) -> dict[str, tuple[list[float], dict[str, list[float | int | None]]]]:
    """Per message: frame times (from the first frame of the file) and per signal its values
    (None where cantools decodes no value: another multiplexer branch)."""
    db = cantools.database.load_file(dbc, strict=False)
    ref: dict[str, tuple[list[float], dict[str, list[float | int | None]]]] = {}
    t0 = None
    for msg in can.CanutilsLogReader(trace):
        t0 = msg.timestamp if t0 is None else t0
        if msg.is_remote_frame or msg.is_error_frame:
            continue
        try:
            m = db.get_message_by_frame_id(msg.arbitration_id)
        except KeyError:
            continue
        if m.is_extended_frame != msg.is_extended_id or not m.signals:
            continue
        try:  # short frames: the signals within the received bytes (as hilbench's rule)
            values = m.decode(bytes(msg.data), decode_choices=False, allow_truncated=True)
        except Exception:  # noqa: BLE001  (cantools refuses the frame: hilbench counts it, no row)
            continue
        if not values:  # no signal within the bytes: no MF4 sample
            continue
        times, signals = ref.setdefault(m.name, ([], {s.name: [] for s in m.signals}))
        times.append(msg.timestamp - t0)
        for s in m.signals:
            signals[s.name].append(values.get(s.name))
    return ref


@pytest.mark.parametrize("case", ["fixture", "bench", "mixed", "bench streamed", "mixed streamed"])
def test_mf4_equals_cantools_decode(
    cli, tmp_path: Path, case: str, caplog: pytest.LogCaptureFixture, monkeypatch: pytest.MonkeyPatch
) -> None:
    asammdf = pytest.importorskip("asammdf", reason=NO_ASAMMDF)
    if case.endswith(" streamed"):  # written in blocks of 1,024 rows: one append, then extends
        from hilbench.replay import mf4sink

        monkeypatch.setattr(mf4sink, "_BATCH_CELLS", 1)
        monkeypatch.setattr(mf4sink, "FLUSH_CELLS", 1)
        case = case.split()[0]
    trace, dbc = DATA / "trace.log", FIXTURE_DBC
    if case == "bench":
        trace, dbc = tmp_path / "bench.log", BENCH_DBC
        _bench_trace(trace)
    elif case == "mixed":  # short and long frames, every multiplexer form (tests/replay/test_realworld.py)
        dbc, trace = tmp_path / "mixed.dbc", tmp_path / "mixed.log"
        dbc.write_text(MIXED_DBC)
        trace.write_text("".join(_line(*f) for f in _mixed_frames(3000, seed=16)))
    out = tmp_path / "s.mf4"
    rc, _, err = cli("replay", trace, "--decode", "--dbc", dbc, "--out", out)
    assert rc == 0, err
    ref = _reference(trace, dbc)
    assert ref
    db = cantools.database.load_file(dbc, strict=False)
    caplog.clear()  # from here: what reading the file logs (the mixed DBC's own warning is the decoder's)
    with caplog.at_level(logging.WARNING), warnings.catch_warnings():
        warnings.simplefilter("error")
        mdf = asammdf.MDF(out)
        try:
            assert mdf.version.startswith("4.")
            acq = [g.channel_group.acq_name for g in mdf.groups]
            assert acq == [m.name for m in db.messages if m.name in ref]  # one per message received, DBC order
            checked = 0
            for name, (times, signals) in ref.items():
                m = db.get_message_by_name(name)
                for s in m.signals:
                    got = mdf.get(f"{name}.{s.name}", raw=True)
                    assert got.unit == (s.unit or "")
                    # asammdf drops invalid samples (another multiplexer branch): compare the rest
                    want = [(t, v) for t, v in zip(times, signals[s.name], strict=True) if v is not None]
                    np.testing.assert_allclose(got.timestamps, [t for t, _ in want], rtol=0, atol=1e-6)
                    assert len(got.samples) == len(want), (name, s.name)
                    for g, (_, w) in zip(got.samples.tolist(), want, strict=True):
                        if isinstance(w, int):
                            assert g == w and got.samples.dtype.kind in "iu", (name, s.name, g, w)
                        else:
                            assert g == pytest.approx(float(w), rel=1e-12, abs=1e-12), (name, s.name, g, w)
                    # the group's master holds every frame of the message, invalidation bits the gaps
                    full = mdf.get(f"{name}.{s.name}", raw=True, ignore_invalidation_bits=True)
                    np.testing.assert_allclose(full.timestamps, times, rtol=0, atol=1e-6)
                    bits = np.zeros(len(times), bool) if full.invalidation_bits is None else full.invalidation_bits
                    assert list(~bits) == [v is not None for v in signals[s.name]], (name, s.name)
                    checked += len(want)
            assert checked > 100 if case == "fixture" else checked > 1000
            if case == "fixture":  # units, and the value table as a value-to-text conversion
                assert mdf.get("A_Status.Speed").unit == "m/s"
                assert mdf.get("A_Status.Pressure").unit == "kPa"
                assert mdf.get("B_Ext.Position").unit == "m"
                modes = mdf.get("A_Status.Mode")
                raw = mdf.get("A_Status.Mode", raw=True).samples.tolist()
                names = {0: b"release", 1: b"service", 2: b"emergency"}
                assert [bytes(x) for x in modes.samples] == [names.get(r, b"") for r in raw]
        finally:
            mdf.close()
    assert not [r for r in caplog.records if r.levelno >= logging.WARNING], caplog.records


def test_mf4_hold_is_one_group_of_every_signal(cli, tmp_path: Path) -> None:
    """--hold: one channel group, the CSV's rows (same times, same held values)."""
    import csv

    asammdf = pytest.importorskip("asammdf", reason=NO_ASAMMDF)
    args = ["replay", DATA / "trace.log", "--decode", "--dbc", FIXTURE_DBC, "--hold"]
    rc, _, err = cli(*args, "--out", tmp_path / "s.csv")
    assert rc == 0, err
    rc, _, err = cli(*args, "--out", tmp_path / "s.mf4")
    assert rc == 0, err
    with open(tmp_path / "s.csv", newline="") as f:
        header, *rows = list(csv.reader(f))
    mdf = asammdf.MDF(tmp_path / "s.mf4")
    try:
        assert len(mdf.groups) == 1
        for j, name in enumerate(header[1:], 1):
            got = mdf.get(name, raw=True)  # the valid samples: the CSV's non-empty cells
            cells = [(float(r[0]), float(r[j])) for r in rows if r[j] != ""]
            np.testing.assert_allclose(got.timestamps, [t for t, _ in cells], rtol=0, atol=1e-9)
            assert got.samples.tolist() == [v for _, v in cells]
            full = mdf.get(name, raw=True, ignore_invalidation_bits=True)
            np.testing.assert_allclose(full.timestamps, [float(r[0]) for r in rows], rtol=0, atol=1e-9)
    finally:
        mdf.close()


def test_mf4_without_asammdf_is_one_line(cli, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Also where asammdf is installed: its import made to fail."""
    import sys

    monkeypatch.setitem(sys.modules, "asammdf", None)  # import asammdf -> ImportError
    out = tmp_path / "x.mf4"
    rc, _, err = cli("replay", DATA / "trace.log", "--decode", "--dbc", FIXTURE_DBC, "--out", out)
    assert rc == 2
    assert err == f"hilbench: error: {out}: MF4 output needs asammdf: pip install 'hilbench[mf4]'\n"
    assert not out.exists()


def test_mf4_j1939_groups_carry_source_address_and_priority(cli, tmp_path: Path) -> None:
    """A J1939 DBC: EEC1 sent at priority 3 from SA 0..2 (the DBC lists priority 6 from 0xFE)."""
    asammdf = pytest.importorskip("asammdf", reason=NO_ASAMMDF)
    dbc, trace = tmp_path / "j.dbc", tmp_path / "j.log"
    dbc.write_text(J1939_DBC)
    frames = [(1.0 + i / 100, 0x0CF00400 | i % 3, True, bytes([i % 256] * 8)) for i in range(300)]
    trace.write_text("".join(_line(*f) for f in frames))
    rc, _, err = cli("replay", trace, "--decode", "--dbc", dbc, "--out", tmp_path / "j.mf4")
    assert rc == 0, err
    eec1 = cantools.database.load_file(dbc).get_message_by_name("EEC1")
    mdf = asammdf.MDF(tmp_path / "j.mf4")
    try:
        assert mdf.get("EEC1.sa").samples.tolist() == [aid & 0xFF for _, aid, _, _ in frames]
        assert mdf.get("EEC1.priority").samples.tolist() == [3] * len(frames)
        speed = mdf.get("EEC1.EngSpeed")
        assert speed.unit == "rpm"
        assert speed.samples.tolist() == [eec1.decode(d)["EngSpeed"] for _, _, _, d in frames]
        np.testing.assert_allclose(speed.timestamps, [t - 1.0 for t, _, _, _ in frames], rtol=0, atol=1e-6)
    finally:
        mdf.close()


@pytest.mark.slow
def test_mf4_peak_rss_independent_of_trace_length(tmp_path: Path) -> None:
    """10x the frames of the 2,352-signal DBC (250 channel groups): the peak grows by < 5 %.

    Before the sink streamed, every sample stayed in memory until the file was written
    (measured 2026-12-23 with this test on the earlier sink: 254 MiB at 5,000 frames, 277 MiB at 50,000).
    Written every 65,536 samples here, so the long trace takes many ``extend`` blocks.
    """
    asammdf = pytest.importorskip("asammdf", reason=NO_ASAMMDF)
    from .test_parquet_memory import SMALL_READS, peak_kib, short_and_long

    setup = f"import hilbench.replay.mf4sink as m; m.FLUSH_CELLS = 1 << 16; {SMALL_READS}"
    dbc, short, long = short_and_long(tmp_path, 5_000, 50_000)
    small = peak_kib(setup, short, dbc, tmp_path / "s.mf4")
    large = peak_kib(setup, long, dbc, tmp_path / "l.mf4")
    assert large < 1.05 * small, f"peak RSS {small / 1024:.0f} MiB at 5,000 frames, {large / 1024:.0f} MiB at 50,000"
    with asammdf.MDF(tmp_path / "l.mf4") as mdf:  # every frame is a sample of its message's group
        assert sum(g.channel_group.cycles_nr for g in mdf.groups) == 50_000
