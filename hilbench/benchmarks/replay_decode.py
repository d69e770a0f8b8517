"""``hilbench bench`` entry ``replay.decode``: candump .log -> signal CSV, frames/s and peak memory.

Generates a bench-like trace (every cyclic message of the DBC at its
``GenMsgCycleTime``, random payloads that the DBC decodes) of ``N_FRAMES``
frames, then decodes it in a child process (so the memory figure is the
decoder's own: peak resident set size before and after) in the default frame
rows and in 10 ms rows.  Rates are given per wall second and per CPU second of
the child (the machine is shared; the CPU figure is the steadier one).  The DBC is the bench's ``dbc/hilbench.dbc`` when the
checkout has one.
"""

from __future__ import annotations

import json
import random
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING

from hilbench.benchmarks import BenchResult, Figure
from hilbench.replay.pycan import import_can

import_can()  # before python-can is imported, as the replay verb does (asammdf, with pandas, only for MF4)
from hilbench.protocol.dbc import load_trace_dbc  # noqa: E402
from hilbench.replay.dbcfile import default_dbc  # noqa: E402
from hilbench.transport.frames import FLAG_FD, FLAG_RX, Frame, format_frame  # noqa: E402

N_FRAMES = 1_000_000
FRAMES_PER_S = N_FRAMES / 60.0  # --sim-seconds 60 (the default): all of them

if TYPE_CHECKING:
    from cantools.database.can import Message


def write_bench_trace(dbc_path: Path, path: Path, n_frames: int, seed: int = 1) -> None:
    """``n_frames`` frames of the DBC's cyclic messages on their cycle times (1 ms steps)."""
    db = load_trace_dbc(dbc_path)
    rng = random.Random(seed)
    cyclic = [m for m in db.messages if m.cycle_time] or list(db.messages)
    pools: list[tuple[int, Message, list[bytes]]] = []
    for m in cyclic:
        payloads = []
        for _ in range(2000):
            data = rng.randbytes(m.length)
            try:
                m.decode(data)
            except Exception:  # undefined multiplexer value
                continue
            payloads.append(data)
            if len(payloads) == 64:
                break
        if payloads:
            pools.append((m.cycle_time or 10, m, payloads))
    n, t_ms = 0, 0
    with open(path, "w", encoding="ascii") as out:
        while n < n_frames:
            lines = []
            for cycle_ms, m, payloads in pools:
                if t_ms % cycle_ms == 0 and n < n_frames:
                    data = payloads[n % len(payloads)]
                    flags = FLAG_RX | (FLAG_FD if m.is_fd else 0)
                    frame = Frame(
                        1.7e9 + t_ms / 1000, m.frame_id, m.is_extended_frame, flags, data, len(data), "can0", 0
                    )
                    lines.append(format_frame(frame, "can0"))
                    n += 1
            out.writelines(lines)
            t_ms += 1


def peak_rss_kib() -> int:
    """This process's peak resident set size (``VmHWM``: reset by exec, unlike ``ru_maxrss``)."""
    try:
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


def _child(trace: str, dbc: str, period: str) -> None:
    """Runs in the child: decode once, print the figures as JSON."""
    from hilbench.replay.decode import decode_trace
    from hilbench.replay.traces import open_trace

    db = load_trace_dbc(dbc)
    before_kib = peak_rss_kib()
    t0, cpu0 = time.perf_counter(), time.process_time()
    stats = decode_trace(
        open_trace(trace), db, Path(trace + ".csv"), dbc_path=dbc, period_s=float(period) if period != "-" else None
    )
    elapsed_s, cpu_s = time.perf_counter() - t0, time.process_time() - cpu0
    after_kib = peak_rss_kib()
    print(
        json.dumps(
            {
                "frames": stats.frames,
                "decoded": stats.decoded,
                "rows": stats.rows,
                "elapsed_s": elapsed_s,
                "cpu_s": cpu_s,
                "before_kib": before_kib,
                "after_kib": after_kib,
            }
        )
    )


def _decode_in_child(trace: Path, dbc: Path, period: str) -> dict[str, float]:
    out = subprocess.run(
        [sys.executable, "-m", "hilbench.benchmarks.replay_decode", str(trace), str(dbc), period],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    result: dict[str, float] = json.loads(out)
    return result


def bench_decode(sim_seconds: float) -> BenchResult:
    """Registered in :data:`hilbench.benchmarks.BENCHMARKS`: ``N_FRAMES`` frames, fewer for
    ``sim_seconds`` < 60 (``FRAMES_PER_S`` per second; a smoke run)."""
    n_frames = min(N_FRAMES, max(1_000, int(sim_seconds * FRAMES_PER_S)))
    dbc = default_dbc() or Path(__file__).resolve().parents[2] / "tests" / "data" / "traces" / "fixture.dbc"
    with tempfile.TemporaryDirectory() as tmp:
        trace = Path(tmp) / "bench.log"
        t0 = time.perf_counter()
        write_bench_trace(dbc, trace, n_frames)
        generate_s = time.perf_counter() - t0
        frame_rows = _decode_in_child(trace, dbc, "-")
        grid_rows = _decode_in_child(trace, dbc, "0.01")
    figures = [
        Figure("frame rows", frame_rows["frames"] / frame_rows["elapsed_s"], " frames/s", ".3g"),
        Figure("(per CPU s", frame_rows["frames"] / frame_rows["cpu_s"], ")", ".3g"),
        Figure("10 ms rows", grid_rows["frames"] / grid_rows["elapsed_s"], " frames/s", ".3g"),
        Figure("(per CPU s", grid_rows["frames"] / grid_rows["cpu_s"], ")", ".3g"),
        Figure("peak RSS", frame_rows["after_kib"] / 1024, " MiB", ".0f"),
        Figure("growth while decoding", (frame_rows["after_kib"] - frame_rows["before_kib"]) / 1024, " MiB", ".1f"),
    ]
    return BenchResult(
        name="replay.decode",
        warmup_s=generate_s,
        what=f"{n_frames} frames candump .log -> CSV, {dbc.name} (warm-up = writing the trace)",
        figures=figures,
    )


if __name__ == "__main__":
    _child(*sys.argv[1:4])
