"""``replay --decode`` stopped by SIGINT/SIGTERM keeps what it decoded (issue 14 item 5, recordings kept).

A real signal to a real process (``python -m hilbench``) once the decode is under way: exit
128 + signal, one line naming ``<out>.partial``, and that output whole — the CSV rows so far
(each line equal to the full decode's), the Parquet parts closed (the folder reads as one
table, its rows the full decode's first rows), the MF4 file saved (asammdf opens it).
"""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from hilbench.replay.synthetic import big_dbc, big_trace_frames
from hilbench.replay.writers import write_trace

from .test_outputs import _same_cell

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def wide(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, list[str], list[list[str]]]:
    """The 2,352-signal DBC, a 100,000-frame trace of it, and its full CSV decode (header, rows)."""
    from hilbench.cli.main import main

    folder = tmp_path_factory.mktemp("wide")
    dbc, trace = folder / "big.dbc", folder / "t.log"
    big_dbc(dbc)
    write_trace(trace, big_trace_frames(100_000))
    assert main(["replay", str(trace), "--decode", "--dbc", str(dbc), "--out", str(folder / "full.csv")]) == 0
    with open(folder / "full.csv", newline="") as f:
        header, *rows = list(csv.reader(f))
    return dbc, trace, header, rows


def _interrupted(trace: Path, dbc: Path, out: Path, signum: int, ready: Callable[[], bool]) -> tuple[int, str]:
    """Run the decode, send ``signum`` once ``ready()``; (exit code, stderr)."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    # MF4: written every 65,536 samples, so the signal lands while blocks are being appended
    setup = "import hilbench.replay.mf4sink as m; m.FLUSH_CELLS = 1 << 16"
    code = f"{setup}; from hilbench.cli.main import entry; entry()"
    args = [sys.executable, "-c", code, "replay", str(trace), "--decode", "--dbc", str(dbc), "--out", str(out)]
    proc = subprocess.Popen(args, cwd=out.parent, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 300  # a hang guard, not a timing requirement
        while not ready() and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.01)
        proc.send_signal(signum)
        _, err = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return proc.returncode, err


@pytest.mark.slow
@pytest.mark.parametrize("fmt,signum", [("csv", signal.SIGINT), ("parquet", signal.SIGTERM), ("mf4", signal.SIGINT)])
def test_interrupted_decode_keeps_a_whole_partial_output(wide, tmp_path: Path, fmt: str, signum: int) -> None:
    dbc, trace, header, rows = wide
    out = tmp_path / f"s.{fmt}"
    partial = tmp_path / f"s.{fmt}.partial"
    if fmt == "mf4":
        asammdf = pytest.importorskip("asammdf", reason="MF4 output needs asammdf: pip install 'hilbench[mf4]'")
    # once rows were written: CSV lines, a closed part (and an open one), MF4 samples in asammdf's
    # temporary file (beside the output)
    ready = {
        "csv": lambda: partial.exists() and partial.stat().st_size > 1 << 20,
        "parquet": (partial / "part-000000.parquet").exists,
        "mf4": lambda: any(p.stat().st_size > 1 << 18 for p in tmp_path.glob("tmp*")),
    }[fmt]
    rc, err = _interrupted(trace, dbc, out, signum, ready)
    name = signal.Signals(signum).name
    assert rc == 128 + signum, err
    assert f"hilbench: {partial}: the rows decoded before the interrupt, kept\n" in err
    assert err.endswith(f"hilbench: interrupted by {name}\n"), err
    assert not out.exists()
    if fmt == "csv":
        with open(partial, newline="") as f:
            got_header, *got = list(csv.reader(f))
        assert got_header == header and 0 < len(got) < len(rows)
        assert got == rows[: len(got)]
    elif fmt == "parquet":
        import pyarrow.parquet as pq

        assert not list(partial.glob(".*")), "the open part was closed and renamed"
        table = pq.read_table(partial)
        assert table.column_names == header and 0 < table.num_rows < len(rows)
        columns = [table.column(c).to_pylist() for c in header]
        for i, row in enumerate(rows[: table.num_rows]):
            for j, text in enumerate(row):
                assert _same_cell(text, columns[j][i]), (i, header[j], text, columns[j][i])
    else:
        with asammdf.MDF(partial) as mdf:
            n = sum(g.channel_group.cycles_nr for g in mdf.groups)
            assert 0 < n < len(rows)
            assert not list(tmp_path.glob("tmp*")), "asammdf's temporary file removed"
            for g in range(len(mdf.groups)):  # each group's times: the frames of its message, in order
                times = mdf.get_master(g)
                assert list(times) == sorted(times)
