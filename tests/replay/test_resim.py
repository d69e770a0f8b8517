"""Re-simulation of a recorded lock-step session: exact on the unaltered trace, fails on a falsified one."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import cantools

from hilbench.protocol.e2e import frame_crc
from hilbench.replay.badinput import BadInput
from hilbench.replay.traces import open_trace
from hilbench.replay.writers import write_trace

from .helpers import BENCH_DBC

OFFSET_KPA = 50.0


def _offset_bcu3_pressure(session: Path, out: Path) -> None:
    """BCU3_Status.BcPressure + 50 kPa whenever it is above 0, with a valid CRC (a real BCU could send it)."""
    db = cantools.database.load_file(BENCH_DBC)
    msg = db.get_message_by_name("BCU3_Status")
    data_id = int(msg.dbc.attributes["HbDataId"].value)
    frames = []
    for f in open_trace(session / "trace.log").frames(BadInput()):
        if f[1] == msg.frame_id:
            v = msg.decode(f[4], decode_choices=False)
            if v["BcPressure"] > 0:
                v["BcPressure"] += OFFSET_KPA
                data = bytearray(msg.encode(v, strict=False))
                data[0] = frame_crc(data_id, data)
                f = (*f[:4], bytes(data), *f[5:])
        frames.append(f)
    out.mkdir()
    write_trace(out / "trace.log", frames, channel="hilbench0")
    shutil.copy(session / "summary.json", out / "summary.json")


def test_unaltered_session_resimulates_exactly(cli, recorded_session: Path, tmp_path: Path) -> None:
    rc, out, err = cli("replay", recorded_session / "trace.log", "--resim", "--out", tmp_path / "resim")
    assert rc == 0, err
    assert "pass: every signal within tolerance" in out
    diff = json.loads((tmp_path / "resim" / "diff.json").read_text())
    assert diff["passed"] and diff["signals"]
    assert all(s["max_abs_error"] == 0.0 for s in diff["signals"].values())
    recorded = json.loads((recorded_session / "summary.json").read_text())
    resim = json.loads((tmp_path / "resim" / "summary.json").read_text())
    assert resim["stopping_distance_m"] == recorded["stopping_distance_m"]
    assert (tmp_path / "resim" / "signals.csv").read_text().splitlines()[0] == (
        (recorded_session / "signals.csv").read_text().splitlines()[0]
    )


def test_offset_pressure_of_one_bcu_fails_and_names_signal_and_time(
    cli, recorded_session: Path, tmp_path: Path
) -> None:
    _offset_bcu3_pressure(recorded_session, tmp_path / "falsified")
    rc, out, err = cli("replay", tmp_path / "falsified" / "trace.log", "--resim", "--out", tmp_path / "resim")
    assert rc == 1, err
    first = next(line for line in out.splitlines() if line.startswith("FAIL "))
    assert first.startswith("FAIL PC_AxleSpeed_B3.")  # bogie 3 brakes harder: its axles slow first
    diff = json.loads((tmp_path / "resim" / "diff.json").read_text())
    assert not diff["passed"] and diff["out_of_tolerance"][0].startswith("PC_AxleSpeed_B3.")
    t_fail = diff["signals"][diff["out_of_tolerance"][0]]["first_divergence_time_s"]
    recorded = json.loads((recorded_session / "summary.json").read_text())
    assert recorded["brake_initiation_time_s"] < t_fail < recorded["brake_initiation_time_s"] + 1.0
    assert f"at {t_fail:.3f} s" in first
    # more cylinder pressure on one bogie: the re-simulated train stops shorter than the recorded one
    resim = json.loads((tmp_path / "resim" / "summary.json").read_text())
    assert resim["stopping_distance_m"] < recorded["stopping_distance_m"]


def test_tolerance_override_accepts_the_falsified_trace(cli, recorded_session: Path, tmp_path: Path) -> None:
    _offset_bcu3_pressure(recorded_session, tmp_path / "falsified")
    rc, out, err = cli(
        "replay",
        tmp_path / "falsified" / "trace.log",
        "--resim",
        "--out",
        tmp_path / "resim",
        "--tolerance",
        "PC_*=1e9",
    )
    assert rc == 0, err


def test_resim_needs_the_whole_session(cli, recorded_session: Path, tmp_path: Path) -> None:
    lines = (recorded_session / "trace.log").read_text().splitlines(True)
    cut = tmp_path / "cut"
    cut.mkdir()
    (cut / "trace.log").write_text("".join(lines[200:]))
    shutil.copy(recorded_session / "summary.json", cut / "summary.json")
    rc, _, err = cli("replay", cut / "trace.log", "--resim", "--out", tmp_path / "resim")
    assert rc == 2 and "re-simulation needs the whole session from its first cycle" in err
    lone = tmp_path / "lone.log"
    shutil.copy(recorded_session / "trace.log", lone)
    rc, _, err = cli("replay", lone, "--resim", "--out", tmp_path / "resim2")
    assert rc == 2 and err == f"hilbench: error: --resim needs --scenario S: no summary.json beside {lone} names it\n"


def test_short_recorded_frames_compare_the_signals_within_their_bytes(
    cli, recorded_session: Path, tmp_path: Path
) -> None:
    """PC_AxleSpeed_B1 recorded with 6 of its 7 bytes (issue 14): the signals within the 6 bytes are
    still compared (exactly), the cut one is not, the short frames are counted, the run passes."""
    db = cantools.database.load_file(BENCH_DBC)
    msg = db.get_message_by_name("PC_AxleSpeed_B1")
    frames, n_cut = [], 0
    for f in open_trace(recorded_session / "trace.log").frames(BadInput()):
        if f[1] == msg.frame_id and not f[2]:
            f = (*f[:4], f[4][:6], 6, *f[6:])
            n_cut += 1
        frames.append(f)
    (tmp_path / "cut").mkdir()
    write_trace(tmp_path / "cut" / "trace.log", frames, channel="hilbench0")
    shutil.copy(recorded_session / "summary.json", tmp_path / "cut" / "summary.json")
    rc, out, err = cli("replay", tmp_path / "cut" / "trace.log", "--resim", "--out", tmp_path / "resim")
    assert rc == 0, out + err
    assert f"short recorded frames (compared on the signals within their bytes): PC_AxleSpeed_B1 {n_cut}\n" in out
    diff = json.loads((tmp_path / "resim" / "diff.json").read_text())
    within = {
        s.name
        for s in msg.signals
        if s.start + s.length <= 48
        and s.byte_order == "little_endian"
        and f"PC_AxleSpeed_B1.{s.name}" in diff["signals"]
    }  # data signals (not CRC, counter)
    assert within, "the DBC changed: pick a message with signals in its first 6 bytes"
    for name in within:
        assert diff["signals"][f"PC_AxleSpeed_B1.{name}"]["max_abs_error"] == 0.0
        assert diff["signals"][f"PC_AxleSpeed_B1.{name}"]["samples"] > 0
    assert diff["signals"]["PC_AxleSpeed_B1.RefSpeed"]["samples"] == 0  # bits 40-53: cut off
