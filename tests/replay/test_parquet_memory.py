"""Peak RSS of ``replay --decode --out X.parquet`` on a wide DBC against trace length (issue 14 item 2).

Each probe is its own process and reads its own peak (VmHWM of /proc/self/status, not
RUSAGE_CHILDREN, which is the largest child of the whole pytest run).  Open: pyarrow's
ParquetWriter keeps every row group's column-chunk metadata until the footer is written
(measured 2026-12-16: ~0.85 kB per column chunk, ~2 MB per row group of the 2,352-signal
DBC), so the peak grows with the number of row groups; strict xfail until the sink bounds it.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from hilbench.replay.synthetic import big_dbc, big_trace_frames
from hilbench.replay.writers import write_trace

_PROBE = """
import sys
import hilbench.replay.sinks as sinks
sinks._GROUP_CELLS = 1 << 16  # row groups of 1024 rows: many groups from a short trace
from hilbench.cli.main import main
rc = main(sys.argv[1:])
hwm = next(line for line in open("/proc/self/status") if line.startswith("VmHWM"))
print(rc, hwm.split()[1])
"""


def _peak_kib(trace: Path, dbc: Path, out: Path) -> int:
    run = subprocess.run(
        [sys.executable, "-c", _PROBE, "replay", str(trace), "--decode", "--dbc", str(dbc), "--out", str(out)],
        capture_output=True,
        text=True,
        check=True,
    )
    rc, kib = run.stdout.split()[-2:]
    assert rc == "0", run.stderr
    return int(kib)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="ParquetWriter holds the metadata of every row group until close (open)")
def test_parquet_peak_rss_independent_of_trace_length(tmp_path: Path) -> None:
    dbc = tmp_path / "big.dbc"
    big_dbc(dbc)
    short, long = tmp_path / "short.log", tmp_path / "long.log"
    write_trace(short, big_trace_frames(2_000))
    write_trace(long, big_trace_frames(40_000))
    small = _peak_kib(short, dbc, tmp_path / "s.parquet")
    large = _peak_kib(long, dbc, tmp_path / "l.parquet")
    assert large < 1.2 * small, f"peak RSS {small / 1024:.0f} MiB at 2,000 frames, {large / 1024:.0f} MiB at 40,000"
