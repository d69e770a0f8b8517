"""Real-world traces (issue 14): short and long frames, every multiplexer form, a malformed switch,
J1939 by PGN with TP reassembly, ``--id-mask``; cantools is the independent decoder throughout.

Each DBC is written here (features of production DBCs: plain, simple multiplexer, extended
multiplexing with ``SG_MUL_VAL_``, a switch written ``m`` instead of ``M``, a message
shorter than 8 bytes, J1939 parameter groups at another priority and source address than
the trace's, a PDU1 group, a multi-packet group); the traces are built here from seeded
random payloads of random lengths.  The reference decodes every frame with cantools'
``Message.decode(data, decode_choices=False, allow_truncated=True)`` and finds the message
with cantools' own lookups (``get_message_by_frame_id``, ``cantools.j1939``).
"""

from __future__ import annotations

import random
from pathlib import Path

import cantools
import cantools.j1939
import pytest
from cantools.database.errors import DecodeError

from .helpers import THIRD_PARTY
from .test_decode import filled, read_csv

MIXED_DBC = """VERSION ""

NS_ :

BS_:

BU_: A B

BO_ 256 Plain: 8 A
 SG_ Lo : 0|16@1+ (0.1,0) [0|6553.5] "" B
 SG_ Mid : 16|8@1- (1,0) [-128|127] "" B
 SG_ Hi : 39|16@0+ (1,0) [0|65535] "" B
 SG_ Last : 56|8@1+ (1,0) [0|255] "" B

BO_ 257 Mux: 8 A
 SG_ Sel M : 0|8@1+ (1,0) [0|255] "" B
 SG_ Wa m0 : 8|16@1+ (1,0) [0|65535] "" B
 SG_ Wb m1 : 8|8@1+ (1,0) [0|255] "" B
 SG_ Wc m1 : 48|16@1- (0.5,0) [-16384|16383.5] "" B
 SG_ Tail : 40|8@1+ (1,0) [0|255] "" B

BO_ 258 ExtMux: 8 A
 SG_ S0 M : 0|8@1+ (1,0) [0|255] "" B
 SG_ S1 m0M : 8|8@1+ (1,0) [0|255] "" B
 SG_ X m3 : 16|16@1+ (1,0) [0|65535] "" B
 SG_ Y m4 : 16|8@1+ (1,0) [0|255] "" B
 SG_ Z m1 : 8|32@1+ (1,0) [0|4294967295] "" B

BO_ 259 BadSw: 8 A
 SG_ Sw m : 0|8@1+ (1,0) [0|255] "" B
 SG_ P m0 : 8|8@1+ (1,0) [0|255] "" B
 SG_ Q m1 : 8|8@1+ (1,0) [0|255] "" B

BO_ 260 Six: 6 A
 SG_ U : 0|16@1+ (1,0) [0|65535] "" B
 SG_ V : 47|8@0- (1,0) [-128|127] "" B

SG_MUL_VAL_ 258 S1 S0 0-0;
SG_MUL_VAL_ 258 X S1 3-3;
SG_MUL_VAL_ 258 Y S1 4-4;
SG_MUL_VAL_ 258 Z S0 1-1;
"""

# J1939: EEC1 listed at priority 6 from 0xFE (0x18F004FE); a PDU1 group 0xEF00 listed to DA 0x00
# from 0xFE; a 20-byte group 0xFEE3 that travels by TP; a plain 11-bit message beside them.
J1939_DBC = """VERSION ""

NS_ :

BS_:

BU_: ECU

BO_ 2565866750 EEC1: 8 ECU
 SG_ EngSpeed : 24|16@1+ (0.125,0) [0|8031.875] "rpm" ECU
 SG_ TorqueMode : 0|4@1+ (1,0) [0|15] "" ECU
 SG_ SrcAddr : 48|8@1+ (1,0) [0|255] "" ECU

BO_ 2565800190 Prop1: 8 ECU
 SG_ Cmd : 0|16@1- (0.01,0) [-327.68|327.67] "" ECU
 SG_ Flag : 16|2@1+ (1,0) [0|3] "" ECU

BO_ 2566841342 EngConfig: 20 ECU
 SG_ SpeedAt1 : 0|16@1+ (0.125,0) [0|8031.875] "rpm" ECU
 SG_ TorqueAt9 : 128|8@1+ (1,-125) [-125|130] "%" ECU
 SG_ Last : 152|8@1+ (1,0) [0|255] "" ECU

BO_ 291 Plain11: 2 ECU
 SG_ W : 0|16@1+ (1,0) [0|65535] "" ECU

BA_DEF_ "ProtocolType" STRING ;
BA_DEF_ BO_ "VFrameFormat" ENUM "StandardCAN","ExtendedCAN","reserved","J1939PG";
BA_DEF_DEF_ "ProtocolType" "J1939";
BA_DEF_DEF_ "VFrameFormat" "J1939PG";
BA_ "ProtocolType" "J1939";
BA_ "VFrameFormat" BO_ 291 0;
"""


def _line(t: float, aid: int, ext: bool, data: bytes) -> str:
    ident = f"{aid:08X}" if ext else f"{aid:03X}"
    return f"({t:.6f}) can0 {ident}#{data.hex().upper()}\n"


def _reference(
    db: cantools.database.Database, frames: list[tuple[float, int, bool, bytes]], find
) -> tuple[list[dict[str, str]], dict[str, int]]:
    """cantools rows (one per frame it decodes) and the frames it refuses, per message."""
    t0 = frames[0][0]
    rows, refused = [], {}
    for t, aid, ext, data in frames:
        msg = find(db, aid, ext)
        if msg is None:
            continue
        try:
            values = msg.decode(data, decode_choices=False, allow_truncated=True)
        except DecodeError:
            refused[msg.name] = refused.get(msg.name, 0) + 1
            continue
        rows.append({"time_s": f"{t - t0:.6f}", **{f"{msg.name}.{k}": str(v) for k, v in values.items()}})
    return rows, refused


def _by_id(db, aid: int, ext: bool):
    try:
        msg = db.get_message_by_frame_id(aid)
    except KeyError:
        return None
    return msg if msg.is_extended_frame == ext else None


def _assert_same(rows: list[dict[str, str]], expected: list[dict[str, str]], ignore=("sa", "priority")) -> None:
    assert len(rows) == len(expected)
    for row, ref in zip(rows, expected, strict=True):
        got = {k: v for k, v in filled(row).items() if k not in ignore}
        assert got.keys() == ref.keys(), (got, ref)
        for key, value in ref.items():
            assert float(got[key]) == pytest.approx(float(value), rel=1e-12, abs=1e-12), (key, got, ref)


def _mixed_frames(n: int, seed: int) -> list[tuple[float, int, bool, bytes]]:
    rng = random.Random(seed)
    frames = []
    for i in range(n):
        aid = rng.choice((256, 257, 258, 259, 260))
        length = rng.choice((0, 1, 2, 3, 4, 5, 6, 7, 8, 8, 8, 8))
        data = bytearray(rng.randbytes(length))
        if aid in (257, 258) and data:
            data[0] = rng.choice((0, 1, 1, 0, 9)) if aid == 257 else rng.choice((0, 1))
        if aid == 258 and len(data) > 1 and data[0] == 0:
            data[1] = rng.choice((3, 4))
        frames.append((1000.0 + i * 0.001, aid, False, bytes(data)))
    return frames


def test_short_long_and_every_multiplexer_form_decode_as_cantools(cli, tmp_path: Path) -> None:
    dbc = tmp_path / "mixed.dbc"
    dbc.write_text(MIXED_DBC)
    frames = _mixed_frames(3000, seed=14)
    trace = tmp_path / "mixed.log"
    trace.write_text("".join(_line(*f) for f in frames))
    rc, out, err = cli("replay", trace, "--decode", "--dbc", dbc, "--out", tmp_path / "o.csv")
    assert rc == 0, err
    _, rows = read_csv(tmp_path / "o.csv")
    db = cantools.database.load_file(dbc, strict=False)
    expected, refused = _reference(db, frames, _by_id)
    _assert_same(rows, expected)
    # cantools refuses BadSw (its 'm' switch makes P and Q overlap) and Mux frames with selector 9
    assert set(refused) == {"BadSw", "Mux"}
    n_short = {
        m: sum(
            1
            for _, a, _, d in frames
            if a == db.get_message_by_name(m).frame_id and len(d) < db.get_message_by_name(m).length
        )
        for m in ("Plain", "Mux", "ExtMux", "Six", "BadSw")
    }
    n_long = sum(1 for _, a, _, d in frames if a == 260 and len(d) > 6)
    assert (
        "short frames (signals beyond the received bytes left empty): "
        + ", ".join(f"{m} {n_short[m]}" for m in sorted(n_short))
        + "\n"
        in out
    )
    assert f"long frames (bytes beyond the DBC length ignored): Six {n_long}\n" in out
    assert "not decoded (cantools refuses them): " + ", ".join(f"{m} {refused[m]}" for m in sorted(refused)) in out
    warnings = [w for w in err.splitlines() if "warning" in w]
    # each message named once: five of another length, two refused, one malformed in the DBC
    assert sum("DBC message BadSw: cantools cannot decode it" in w for w in warnings) == 1
    for m in n_short:
        assert sum(f"DBC message {m} has" in w for w in warnings) == 1, (m, warnings)
    assert sum("does not decode as Mux: expected multiplexer id 0 or 1, but got 9" in w for w in warnings) == 1


def _find_j1939(db, aid: int, ext: bool):
    """cantools' own J1939 helpers: the DBC message of the frame's PGN (or exact ID)."""
    if not ext:
        return _by_id(db, aid, ext)
    pgn = cantools.j1939.pgn_from_frame_id(aid)
    for m in db.messages:
        if m.is_extended_frame and cantools.j1939.pgn_from_frame_id(m.frame_id) == pgn:
            return m
    return None


def _j1939_id(priority: int, pgn: int, sa: int, da: int = 0xFF) -> int:
    pf = (pgn >> 8) & 0xFF
    ps = da if pf < 240 else pgn & 0xFF
    return cantools.j1939.frame_id_pack(priority, 0, (pgn >> 16) & 1, pf, ps, sa)


def _bam(t: float, priority: int, pgn: int, sa: int, payload: bytes) -> list[tuple[float, int, bool, bytes]]:
    """A J1939-21 BAM session (TP.CM then TP.DT packets of 7 bytes, padded with 0xFF)."""
    n = -(-len(payload) // 7)
    cm = bytes([0x20, len(payload) & 0xFF, len(payload) >> 8, n, 0xFF, pgn & 0xFF, (pgn >> 8) & 0xFF, pgn >> 16])
    out = [(t, _j1939_id(priority, 0xEC00, sa), True, cm)]
    for k in range(n):
        chunk = payload[7 * k : 7 * k + 7].ljust(7, b"\xff")
        out.append((t + 0.05 * (k + 1), _j1939_id(priority, 0xEB00, sa), True, bytes([k + 1]) + chunk))
    return out


def test_j1939_by_pgn_with_tp_reassembly_decodes_as_cantools(cli, tmp_path: Path) -> None:
    dbc = tmp_path / "j1939.dbc"
    dbc.write_text(J1939_DBC)
    db = cantools.database.load_file(dbc)
    assert {m.name: m.protocol for m in db.messages} == {
        "EEC1": "j1939",
        "Prop1": "j1939",
        "EngConfig": "j1939",
        "Plain11": None,
    }
    rng = random.Random(1939)
    frames: list = []
    t = 50.0
    for i in range(400):
        t += 0.01
        kind = i % 4
        if kind == 0:  # EEC1 from a truck: priority 3, source 0x00 (the DBC: 6 and 0xFE)
            frames.append((t, _j1939_id(3, 0xF004, 0x00), True, rng.randbytes(8)))
        elif kind == 1:  # PDU1 to destination 0x2A from 0x17 (the DBC: to 0x00 from 0xFE)
            frames.append((t, _j1939_id(rng.choice((3, 6)), 0xEF00, 0x17, da=0x2A), True, rng.randbytes(8)))
        elif kind == 2:
            frames.append((t, 0x123, False, rng.randbytes(2)))
        else:  # an unknown PG
            frames.append((t, _j1939_id(6, 0xFECA, 0x31), True, rng.randbytes(8)))
    payloads = []
    for k in range(3):  # three multi-packet EngConfig groups by BAM from 0x00, between the rest
        payload = rng.randbytes(20)
        payloads.append(payload)
        frames += _bam(50.5 + k, 7, 0xFEE3, 0x00, payload)
    frames.sort(key=lambda f: f[0])
    trace = tmp_path / "truck.log"
    trace.write_text("".join(_line(*f) for f in frames))
    rc, out, err = cli("replay", trace, "--decode", "--dbc", dbc, "--out", tmp_path / "o.csv")
    assert rc == 0, err
    columns, rows = read_csv(tmp_path / "o.csv")
    assert columns[:3] == ["time_s", "sa", "priority"]
    # reference: every single frame by PGN with cantools, plus one row per BAM session at its
    # last TP.DT, decoded by cantools from the original payload
    expected, _ = _reference(db, frames, _find_j1939)
    t0 = frames[0][0]
    for k, payload in enumerate(payloads):
        t_last = 50.5 + k + 0.05 * 3
        values = db.get_message_by_name("EngConfig").decode(payload, decode_choices=False)
        expected.append({"time_s": f"{t_last - t0:.6f}", **{f"EngConfig.{n}": str(v) for n, v in values.items()}})
    expected.sort(key=lambda r: float(r["time_s"]))  # stable: a reassembled row after its last TP.DT
    _assert_same(rows, expected)
    for row in rows:
        if row["EEC1.EngSpeed"]:
            assert (row["sa"], row["priority"]) == ("0", "3")
        elif row["Prop1.Cmd"]:
            assert row["sa"] == "23"
        elif row["EngConfig.SpeedAt1"]:
            assert (row["sa"], row["priority"]) == ("0", "7")
        else:
            assert row["Plain11.W"] and (row["sa"], row["priority"]) == ("", "")
    assert "J1939 transport protocol: 3 multi-packet PGs reassembled\n" in out


def test_id_mask_matches_on_the_mask_bits_as_cantools(cli, tmp_path: Path) -> None:
    dbc = tmp_path / "mask.dbc"
    dbc.write_text(
        'VERSION ""\n\nNS_ :\n\nBS_:\n\nBU_: A\n\n'
        'BO_ 2454096384 Ext: 8 A\n SG_ K : 0|32@1+ (1,0) [0|4294967295] "" A\n'
        ' SG_ L : 55|12@0- (0.25,0) [-512|511.75] "" A\n'
    )
    rng = random.Random(7)
    frames = [(10.0 + i * 0.002, 0x12468A00 | rng.randrange(1, 256), True, rng.randbytes(8)) for i in range(300)]
    trace = tmp_path / "mask.log"
    trace.write_text("".join(_line(*f) for f in frames))
    rc, out, err = cli("replay", trace, "--decode", "--dbc", dbc, "--out", tmp_path / "no-mask.csv")
    assert rc == 0 and ", 0 decoded, " in out and "matches none of the frames" in err
    rc, out, err = cli(
        "replay", trace, "--decode", "--dbc", dbc, "--out", tmp_path / "o.csv", "--id-mask", "0x1FFFFF00"
    )
    assert rc == 0, err
    masked = cantools.database.load_file(dbc, frame_id_mask=0x1FFFFF00)
    expected, _ = _reference(masked, frames, _by_id)
    assert len(expected) == 300
    _, rows = read_csv(tmp_path / "o.csv")
    _assert_same(rows, expected)


def test_bad_id_mask_is_one_line(cli, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    trace = tmp_path / "x.log"
    trace.write_text(_line(1.0, 0x100, False, b"\x01"))
    with pytest.raises(SystemExit) as e:
        cli("replay", trace, "--decode", "--out", tmp_path / "o.csv", "--id-mask", "0x40000000")
    err = capsys.readouterr().err
    assert e.value.code == 2 and err.splitlines()[-1] == (
        "hilbench replay: error: argument --id-mask: expected a mask in 0x1..0x1FFFFFFF, got '0x40000000'"
    )


J1939_THIRD_PARTY = THIRD_PARTY / "cantools-dbc" / "j1939.dbc"


@pytest.mark.skipif(not J1939_THIRD_PARTY.is_file(), reason=f"needs {J1939_THIRD_PARTY.parent} (absent)")
def test_third_party_j1939_dbc_decodes_by_pgn(cli, tmp_path: Path) -> None:
    """cantools' own J1939 DBC: frames at other priorities and source addresses than it lists."""
    db = cantools.database.load_file(J1939_THIRD_PARTY)
    rng = random.Random(3)
    frames = []
    for i in range(200):
        msg = db.messages[i % len(db.messages)]
        fid = cantools.j1939.frame_id_unpack(msg.frame_id)
        aid = cantools.j1939.frame_id_pack(
            rng.randrange(8),
            0,
            fid.data_page,
            fid.pdu_format,
            fid.pdu_specific if fid.pdu_format >= 240 else rng.randrange(256),
            rng.randrange(256),
        )
        frames.append((i * 0.01, aid, True, rng.randbytes(msg.length)))
    trace = tmp_path / "j.log"
    trace.write_text("".join(_line(*f) for f in frames))
    rc, out, err = cli("replay", trace, "--decode", "--dbc", J1939_THIRD_PARTY, "--out", tmp_path / "o.csv")
    assert rc == 0, err
    expected, _ = _reference(db, frames, _find_j1939)
    assert len(expected) == 200
    _, rows = read_csv(tmp_path / "o.csv")
    _assert_same(rows, expected)
    for row, (_, aid, _, _) in zip(rows, frames, strict=True):
        assert (int(row["sa"]), int(row["priority"])) == (aid & 0xFF, aid >> 26)
