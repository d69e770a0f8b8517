"""Peak RSS of ``replay --decode --out X.parquet`` on a wide DBC against trace length (issue 14 item 4).

Each probe is its own process and reads its own peak (VmHWM of /proc/self/status, not
RUSAGE_CHILDREN, which is the largest child of the whole pytest run).  pyarrow's
ParquetWriter keeps every row group's column-chunk metadata until it writes the footer
(~0.82 kB per column chunk, ~2 MB per row group of the 2,352-signal DBC), so one file's
writer grows with the number of row groups: before the dataset folder, 257 MiB at 2,000
frames and 384 MiB at 40,000 (row groups of 1,024 rows).  The sink closes a part file every
``PART_CHUNKS`` column chunks (hilbench/replay/parquetsink.py), which bounds it.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from hilbench.replay.synthetic import big_dbc, big_trace_frames
from hilbench.replay.writers import write_trace

#: run in the probe before the CLI: small row groups (1,024 rows), so a short trace has many
#: the candump reader's bulk blocks (512 KiB of text, ~10,000 frames, decoded as one block) made
#: smaller than the short trace, so that both traces reach the reader's and the sink's steady
#: state (with 512 KiB blocks the MF4 peak rose 255 -> 277 -> 287 -> 290 MiB at 5, 20, 50 and
#: 100 thousand frames: the first block's fill, then flat)
SMALL_READS = "import hilbench.replay.candump as c; c.CHUNK_BYTES = 1 << 16"
PARQUET_SETUP = f"import hilbench.replay.parquetsink as p; p.GROUP_CELLS = 1 << 16; {SMALL_READS}"

_PROBE = """
import sys
exec(sys.argv[1])
from hilbench.cli.main import main
rc = main(sys.argv[2:])
hwm = next(line for line in open("/proc/self/status") if line.startswith("VmHWM"))
print(rc, hwm.split()[1])
"""


def peak_kib(setup: str, trace: Path, dbc: Path, out: Path) -> int:
    """Peak RSS (KiB) of one ``replay TRACE --decode --dbc DBC --out OUT`` in a fresh process."""
    args = ["replay", str(trace), "--decode", "--dbc", str(dbc), "--out", str(out)]
    run = subprocess.run([sys.executable, "-c", _PROBE, setup, *args], capture_output=True, text=True, check=True)
    rc, kib = run.stdout.split()[-2:]
    assert rc == "0", run.stderr
    return int(kib)


def short_and_long(tmp_path: Path, short_frames: int, long_frames: int) -> tuple[Path, Path, Path]:
    """The generated 2,352-signal DBC and two traces of it (round robin over its 250 messages)."""
    dbc = tmp_path / "big.dbc"
    big_dbc(dbc)
    short, long = tmp_path / "short.log", tmp_path / "long.log"
    write_trace(short, big_trace_frames(short_frames))
    write_trace(long, big_trace_frames(long_frames))
    return dbc, short, long


@pytest.mark.slow
def test_parquet_peak_rss_independent_of_trace_length(tmp_path: Path) -> None:
    """20x the frames (2 against 40 row groups of 2,353 columns): the peak grows by < 20 %."""
    import pyarrow.parquet as pq

    dbc, short, long = short_and_long(tmp_path, 2_000, 40_000)
    small = peak_kib(PARQUET_SETUP, short, dbc, tmp_path / "s.parquet")
    large = peak_kib(PARQUET_SETUP, long, dbc, tmp_path / "l.parquet")
    assert large < 1.2 * small, f"peak RSS {small / 1024:.0f} MiB at 2,000 frames, {large / 1024:.0f} MiB at 40,000"
    assert pq.read_table(tmp_path / "l.parquet").num_rows == 40_000
