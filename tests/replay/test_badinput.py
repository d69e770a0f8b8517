"""Bad input: one line naming file and line (or byte offset), exit 2; --skip-bad counts what it skips.

Every bad file is made here from the committed fixtures, so the expected line
numbers and offsets are known by construction.
"""

from __future__ import annotations

import gzip
import random
import subprocess
import sys
from pathlib import Path

import pytest

from .helpers import DATA, FIXTURE_DBC

SKIP_HINT = " (use --skip-bad to skip and count such input)"


def _lines(name: str) -> list[str]:
    return (DATA / name).read_text().splitlines(True)


def _decode(cli, path: Path, *extra: object) -> tuple[int, str, str]:
    return cli("replay", path, "--decode", "--dbc", FIXTURE_DBC, "--out", path.with_suffix(".out.csv"), *extra)


BLF_CONTAINER = 144  # python-can's BLFWriter: a 144-byte file header, then the first log container


CASES = {
    # case: (file name, content builder, expected message after "hilbench: error: PATH: ")
    "candump malformed line": (
        "bad.log",
        lambda: "".join(_lines("trace.log")[:2] + ["garbage here\n"] + _lines("trace.log")[2:]),
        "line 3: malformed line: expected '(<seconds>)' at the start: 'garbage here'" + SKIP_HINT,
    ),
    "candump bad hex": (
        "hex.log",
        lambda: "".join(_lines("trace.log")[:3] + ["(1700000000.002500) can0 123#0G\n"] + _lines("trace.log")[3:]),
        "line 4: malformed line: expected '(<seconds>) <interface> <id>#<hex data>': "
        "'(1700000000.002500) can0 123#0G'" + SKIP_HINT,
    ),
    "candump classic frame too long": (
        "long.log",
        lambda: "".join(_lines("trace.log")[:1] + ["(1700000000.000500) can0 123#112233445566778899\n"]),
        "line 2: malformed line: 9 data bytes in a classic CAN frame (use '##' for CAN FD): "
        "'(1700000000.000500) can0 123#112233445566778899'" + SKIP_HINT,
    ),
    "candump cut off": (
        "cut.log",
        lambda: "".join(_lines("trace.log"))[:-10],
        "line 70: truncated: last line has no end of line" + SKIP_HINT,
    ),
    "timestamps backwards": (
        "back.log",
        lambda: "".join(_lines("trace.log")[:5] + [_lines("trace.log")[2]] + _lines("trace.log")[5:]),
        "line 6: timestamp backwards: 1700000000.002000 s is before the previous frame's "
        "1700000000.004000 s" + SKIP_HINT,
    ),
    "gzip cut off": (
        "cut.log.gz",
        lambda: gzip.compress((DATA / "trace.log").read_bytes(), mtime=0)[:400],
        None,  # offset depends on zlib; checked by the prefix below
    ),
    "ASC without End TriggerBlock": (
        "noend.asc",
        lambda: "".join(_lines("trace.asc")[:-1]),
        f"line {len(_lines('trace.asc')) - 1}: truncated: no 'End TriggerBlock' (file cut off?)" + SKIP_HINT,
    ),
    "ASC line cut inside the data": (
        "cutdata.asc",
        lambda: "".join(_lines("trace.asc")[:7]) + _lines("trace.asc")[7][:-12],
        "line 8: truncated: last line has no end of line" + SKIP_HINT,
    ),
    "ASC bad data byte": (
        "hex.asc",
        lambda: "".join(
            _lines("trace.asc")[:8] + [_lines("trace.asc")[8].replace(" d 8 ", " d 8 ZZ ")] + _lines("trace.asc")[9:]
        ),
        "line 9: malformed line: ValueError: invalid literal for int() with base 16: 'ZZ': "
        "'200             Rx   d 8 ZZ DB 0F 49 40 00 00 A0 BF'" + SKIP_HINT,
    ),
    "BLF cut off": (
        "cut.blf",
        lambda: (DATA / "trace.blf").read_bytes()[:446],
        f"byte offset {BLF_CONTAINER}: truncated: object of 1036 bytes, file ends after 302" + SKIP_HINT,
    ),
    "BLF corrupt container": (
        "corrupt.blf",
        lambda: _flip((DATA / "trace.blf").read_bytes(), 400),
        f"byte offset {BLF_CONTAINER}: corrupt: log container zlib data: "
        "Error -3 while decompressing data: incorrect data check" + SKIP_HINT,
    ),
    "not a BLF file": (
        "text.blf",
        lambda: "hello world\n" * 20,
        "byte offset 0: not a BLF file (no valid 'LOGG' header: Unexpected file format)",
    ),
    "TRC data shorter than DLC": (
        "short.trc",
        lambda: _short_trc_line(),
        "line 22: truncated frame: 3 data bytes but DLC 8" + SKIP_HINT,
    ),
    "CSV wrong number of fields": (
        "bad.csv",
        lambda: "".join(_lines("trace.csv")[:4] + ["1700000000.0,0x100,0,0\n"] + _lines("trace.csv")[4:]),
        "line 5: malformed line: ValueError: not enough values to unpack (expected 7, got 4): "
        "'1700000000.0,0x100,0,0'" + SKIP_HINT,
    ),
}


def _flip(data: bytes, at: int) -> bytes:
    b = bytearray(data)
    b[at] ^= 0xFF
    b[at + 1] ^= 0xFF
    return bytes(b)


def _short_trc_line() -> str:
    lines = _lines("trace.trc")
    assert lines[21].split()[2] == "DT"  # line 22: an 8-byte data frame
    lines[21] = lines[21].rsplit(" ", 5)[0] + "\n"
    return "".join(lines)


def _write(path: Path, content: str | bytes) -> None:
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)


@pytest.mark.parametrize("case", list(CASES), ids=list(CASES))
def test_bad_input_gives_one_line_with_file_and_position(cli, tmp_path: Path, case: str) -> None:
    name, build, expected = CASES[case]
    path = tmp_path / name
    _write(path, build())
    rc, out, err = _decode(cli, path)
    assert rc == 2
    assert err.count("\n") == 1, err
    if expected is None:
        assert err.startswith(f"hilbench: error: {path}: byte offset ") and "(compressed): truncated" in err
    else:
        assert err == f"hilbench: error: {path}: {expected}\n"
    assert not path.with_suffix(".out.csv").exists(), "no partial result left behind"
    # the same file replayed onto a bus stops the same way (decode-only checks aside)
    if "DBC" not in case:
        rc, _, err2 = cli("replay", path, "--to", f"bad-{name}", "--speed", "1e9")
        assert rc == 2 and err2 == err


def test_unknown_suffix_and_missing_file(cli, tmp_path: Path) -> None:
    (tmp_path / "x.xyz").write_text("")
    rc, _, err = _decode(cli, tmp_path / "x.xyz")
    assert rc == 2 and err == (
        f"hilbench: error: {tmp_path / 'x.xyz'}: unknown trace format '.xyz' "
        "(known: .asc, .blf, .csv, .db, .log, .mf4, .trc, each also .gz)\n"
    )
    rc, _, err = _decode(cli, tmp_path / "none.log")
    assert rc == 2 and err == f"hilbench: error: {tmp_path / 'none.log'}: no such trace file\n"


def test_bad_dbc_file_is_one_line(cli, tmp_path: Path) -> None:
    dbc = tmp_path / "broken.dbc"
    dbc.write_text('VERSION ""\nBO_ 256 M: 8 X\n SG_ S : 0|8@1+ (1,0) [0|255] ""\nnonsense here\n')
    rc, _, err = cli("replay", DATA / "trace.log", "--decode", "--dbc", dbc, "--out", tmp_path / "o.csv")
    assert rc == 2
    assert err.startswith(f"hilbench: error: {dbc}: cannot load DBC: ") and err.count("\n") == 1


def test_exclude_node_unknown_node(cli) -> None:
    rc, _, err = cli("replay", DATA / "trace.log", "--to", "x", "--dbc", FIXTURE_DBC, "--exclude-node", "NODE_C")
    assert rc == 2 and err == f"hilbench: error: {FIXTURE_DBC}: no node 'NODE_C' (nodes: NODE_A, NODE_B)\n"


def test_skip_bad_counts_every_kind(cli, tmp_path: Path) -> None:
    log = _lines("trace.log")
    # 2 malformed lines, 1 frame going backwards (line 7), 1 cut-off last line; a frame shorter than
    # its DBC message (line 13) is no bad input: decoded as far as its bytes go, counted
    content = (
        log[:2]
        + ["garbage\n"]
        + log[2:5]
        + [log[1]]
        + log[5:9]
        + ["not a frame either\n"]
        + ["(1700000000.016500) can0 100#0102\n"]
        + log[9:]
        + ["(1700000000.300000) can0 1"]
    )
    path = tmp_path / "combo.log"
    path.write_text("".join(content))
    rc, out, err = _decode(cli, path, "--skip-bad")
    assert rc == 0, err
    assert "skipped bad input: 4" in out
    assert "skipped 2 x malformed line (first: " in out and f"{path}: line 3: malformed line" in out
    assert "skipped 1 x timestamp backwards (first: " in out and f"{path}: line 7: timestamp backwards" in out
    assert "short frames (signals beyond the received bytes left empty): A_Status 1\n" in out
    assert "skipped 1 x truncated (first: " in out and f"{path}: line {len(content)}: truncated" in out
    # every good frame is still decoded: the fixture's 70 frames + the short one read,
    # the fixture's 56 decodable frames and the short one decoded
    assert ": 71 frames, 57 decoded, 57 rows" in out


def test_skip_bad_resumes_after_a_corrupt_blf_container(tmp_path: Path) -> None:
    from hilbench.replay.badinput import BadInput
    from hilbench.replay.traces import open_trace

    # two containers: the first corrupt, the second intact -> the second's frames survive
    blf = (DATA / "trace.blf").read_bytes()
    header, container = blf[:BLF_CONTAINER], blf[BLF_CONTAINER:]
    assert container[:4] == b"LOBJ" and len(container) % 4 == 0
    path = tmp_path / "two.blf"
    path.write_bytes(header + _flip(container, 400 - BLF_CONTAINER) + container)
    bad = BadInput(skip_bad=True)
    frames = list(open_trace(path).frames(bad))
    assert bad.counts == {"corrupt": 1}
    assert len(frames) == len(list(open_trace(DATA / "trace.blf").frames(BadInput())))


def test_short_frame_and_undefined_multiplexer_value_are_warnings_golden(cli, tmp_path: Path) -> None:
    """Neither refuses the trace (issue 14): each message is named once on stderr, counted on stdout."""
    log = _lines("trace.log")
    path = tmp_path / "short.log"
    path.write_text(
        "".join(
            log[:3]
            + [
                "(1700000000.002500) can0 100#0102\n",
                "(1700000000.002600) can0 100#01\n",
                "(1700000000.002700) can0 101#0700000000000000\n",
            ]
            + log[3:]
        )
    )
    rc, out, err = _decode(cli, path)
    assert rc == 0, err
    assert err == (
        f"hilbench: warning: {path}: line 4: frame 0x100 has 2 data bytes, DBC message A_Status has 8: signals "
        "beyond the received bytes left empty (2 frames not of the DBC length)\n"
        f"hilbench: warning: {path}: line 6: frame 0x101 does not decode as A_Mux: expected multiplexer id 0 or 1, "
        "but got 7 (1 frame not decoded)\n"
    )
    assert "short frames (signals beyond the received bytes left empty): A_Status 2\n" in out
    assert "not decoded (cantools refuses them): A_Mux 1\n" in out
    # bus replay with the DBC: sent as they are, counted the same way
    rc, out, err = cli("replay", path, "--to", "short-frames", "--dbc", FIXTURE_DBC, "--speed", "1e9")
    assert rc == 0, err
    assert "short frames (sent as they are; fewer bytes than the DBC message): A_Status 2\n" in out


MORE_CASES = {
    # issue 12 item 13 and issue 14 item 6: (file name, content, expected message after "PATH: ")
    "candump nan timestamp": (
        "nan.log",
        lambda: "".join(_lines("trace.log")[:2] + ["(nan) can0 100#0000000000000000\n"]),
        "line 3: malformed line: timestamp 'nan' is not a finite number: '(nan) can0 100#0000000000000000'" + SKIP_HINT,
    ),
    "candump inf timestamp": (
        "inf.log",
        lambda: "".join(_lines("trace.log")[:1] + ["(inf) can0 100#00\n"] + _lines("trace.log")[1:]),
        "line 2: malformed line: timestamp 'inf' is not a finite number: '(inf) can0 100#00'" + SKIP_HINT,
    ),
    "candump ID beyond 29 bits": (
        "id.log",
        lambda: "".join(_lines("trace.log")[:1] + ["(1700000000.000100) can0 FFFFFFFF#00\n"]),
        "line 2: malformed line: ID FFFFFFFF is beyond 29 bits (expected 3 or 8 hex digits, at most 1FFFFFFF): "
        "'(1700000000.000100) can0 FFFFFFFF#00'" + SKIP_HINT,
    ),
    "candump 9-digit ID": (
        "id9.log",
        lambda: "(1700000000.000100) can0 012345678#00\n",
        "line 1: malformed line: ID 012345678 is beyond 29 bits (expected 3 or 8 hex digits, at most 1FFFFFFF): "
        "'(1700000000.000100) can0 012345678#00'" + SKIP_HINT,
    ),
    "empty candump": ("empty.log", lambda: "", "no CAN frames (an empty file)"),
    "candump without frames": (
        "blank.log",
        lambda: "\n\n \n",
        "no CAN frames in 3 lines (expected candump -L lines '(<seconds>) <interface> <id>#<hex data>')",
    ),
    "empty ASC": ("empty.asc", lambda: "", "no CAN frames (an empty file)"),
    "empty BLF": ("empty.blf", lambda: "", "no CAN frames (an empty file)"),
    "ASC without frames": (
        "noframes.asc",
        lambda: (
            "date Mon Jan 1 00:00:00.000 am 2024\nbase hex timestamps absolute\nBegin TriggerBlock\nEnd TriggerBlock\n"
        ),
        "no CAN frames in it (not a Vector ASC trace?)",
    ),
    "random bytes as ASC": (
        "random.asc",
        lambda: _random_text(),
        "no CAN frames in it (not a Vector ASC trace?)",
    ),
    "empty TRC": ("empty.trc", lambda: "", "no CAN frames (an empty file)"),
}


def _random_text() -> str:
    rng = random.Random(12)
    return "".join(chr(rng.choice(range(32, 127))) if rng.random() > 0.02 else "\n" for _ in range(20_000)) + "\n"


@pytest.mark.parametrize("case", list(MORE_CASES), ids=list(MORE_CASES))
def test_more_bad_input_is_one_line_exit_2(cli, tmp_path: Path, case: str) -> None:
    name, build, expected = MORE_CASES[case]
    path = tmp_path / name
    _write(path, build())
    rc, out, err = _decode(cli, path)
    assert (rc, err) == (2, f"hilbench: error: {path}: {expected}\n")
    rc, _, err2 = cli("replay", path, "--to", f"bad-{name}", "--speed", "1e9")
    assert (rc, err2) == (2, err)


@pytest.mark.parametrize("suffix", [".log", ".asc"])
def test_sparse_gigabyte_file_is_one_line_in_bounded_memory(tmp_path: Path, suffix: str) -> None:
    """1 GiB of zero bytes (a sparse file) and no end of line: rejected at the line-length cap."""
    path = tmp_path / f"sparse{suffix}"
    with open(path, "wb") as f:
        f.truncate(1 << 30)
    probe = (
        # VmHWM, not ru_maxrss: ru_maxrss survives exec, so it can report the forking pytest's size
        "import sys; from hilbench.cli.main import main; rc = main(sys.argv[1:]); "
        "from hilbench.benchmarks.replay_decode import peak_rss_kib; print(rc, peak_rss_kib())"
    )
    run = subprocess.run(
        [
            sys.executable,
            "-c",
            probe,
            "replay",
            str(path),
            "--decode",
            "--dbc",
            str(FIXTURE_DBC),
            "--out",
            str(tmp_path / "o.csv"),
        ],
        capture_output=True,
        text=True,
    )
    rc, peak_kib = map(int, run.stdout.split())
    what = "candump log" if suffix == ".log" else "text trace"
    # (a file this size shows the progress bar on stderr first)
    assert rc == 2 and run.stderr.splitlines()[-1] == (
        f"hilbench: error: {path}: line 1: longer than 65536 characters: not a {what} (binary data?)"
    )
    assert run.stderr.count("error") == 1
    assert peak_kib < 300 * 1024, f"peak RSS {peak_kib / 1024:.0f} MiB"


def test_out_errors_golden(cli, tmp_path: Path) -> None:
    trace = DATA / "trace.log"
    (tmp_path / "dir").mkdir()
    cases = {
        str(tmp_path / "dir"): f"--out {tmp_path / 'dir'}: is a directory; expected a file to write, e.g. "
        f"{tmp_path / 'dir' / 'signals.csv'}",
        f"{tmp_path / 'new'}/": f"--out {tmp_path / 'new'}/: is a directory; expected a file to write, e.g. "
        f"{tmp_path / 'new' / 'signals.csv'}",
        "/nonexistent/d/x.csv": "--out /nonexistent/d/x.csv: folder /nonexistent/d does not exist",
    }
    for out, message in cases.items():
        rc, _, err = cli("replay", trace, "--decode", "--dbc", FIXTURE_DBC, "--out", out)
        assert (rc, err) == (2, f"hilbench: error: {message}\n")
    assert not (tmp_path / "new").exists()


def test_dbc_error_names_what_stopped_the_load(cli, tmp_path: Path) -> None:
    """Strict load: overlapping signals; non-strict load: an unused VAL_ - the latter stopped it."""
    dbc = tmp_path / "two.dbc"
    dbc.write_text(
        'VERSION ""\nNS_ :\nBS_:\nBU_: A\nBO_ 256 M: 8 A\n SG_ S : 0|8@1+ (1,0) [0|255] "" A\n'
        ' SG_ T : 4|8@1+ (1,0) [0|255] "" A\nVAL_ 256 Nope 0 "a" ;\n'
    )
    rc, _, err = cli("replay", DATA / "trace.log", "--decode", "--dbc", dbc, "--out", tmp_path / "o.csv")
    assert (rc, err) == (2, f"hilbench: error: {dbc}: cannot load DBC: unused VAL_ entries in DBC: VAL_ 256 Nope\n")
