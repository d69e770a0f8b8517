"""``hilbench bench`` entries for production-size decoding and start-up cost (issue 14).

``replay.big_dbc``: a generated production-size DBC (:func:`big_dbc`: 2,000+ signals,
half the messages big-endian, signed and scaled signals, value tables; deterministic), a
trace of its messages with random payloads written as candump ``.log``, Vector ASC and BLF
and PEAK TRC, each decoded to CSV by ``hilbench replay --decode`` in a child process
(end to end: interpreter start, DBC load, read, decode, write); rates per CPU second of
the child.  Side by side in the same run on the same candump input: ``python -m cantools
decode`` (output to /dev/null), and the ratio.  Memory: peak RSS of the candump decode of
N and of 10 N frames (bounded memory: the ratio stays near 1).

``cli.startup``: ``hilbench --help`` (wall and CPU, best of 5, bytecode cached as in an installed copy) and decoding a 100-frame
trace with the bench DBC (CPU and peak RSS of the whole process, best of 5).
"""

from __future__ import annotations

import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

from hilbench.benchmarks import BenchResult, Figure
from hilbench.replay.synthetic import N_MESSAGES, big_dbc, big_trace_frames

if TYPE_CHECKING:
    from hilbench.transport.frames import Frame

N_FRAMES = 100_000
# peak RSS from VmHWM: ru_maxrss survives exec on Linux (it would be the bench process's own peak)
_PROBE = (
    "import resource, sys; from hilbench.cli.main import main; rc = main(sys.argv[1:]); "
    "r = resource.getrusage(resource.RUSAGE_SELF); "
    "hwm = [int(l.split()[1]) for l in open('/proc/self/status') if l.startswith('VmHWM:')] or [r.ru_maxrss]; "
    "print(r.ru_utime + r.ru_stime, hwm[0], rc, file=sys.stderr)"
)


def _write_log(path: Path, frames: Iterator[Frame]) -> None:
    from hilbench.transport.frames import format_frame

    with open(path, "w", encoding="ascii") as f:
        f.writelines(format_frame(frame, "can0") for frame in frames)


_DBC_CACHE: dict[str, str] = {}  # HILBENCH_DBC_CACHE of the children (a temporary dir per benchmark)


def _child_env() -> dict[str, str]:
    """The environment of the children: bytecode caching on (PYTHONDONTWRITEBYTECODE would make every
    start compile hilbench from source, ~0.2 s, which no installed copy does); the parsed-DBC cache
    in the benchmark's own temporary dir (cold at its first decode, as a new DBC is)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env.update(_DBC_CACHE)
    return env


def _run_child(args: list[str], stdin_path: Path | None = None) -> tuple[float, float, int]:
    """(wall s, CPU s, peak RSS KiB) of one child process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    with open(stdin_path or "/dev/null", "rb") as stdin:
        run = subprocess.run(
            args, stdin=stdin, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=_child_env()
        )
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if run.returncode != 0:
        raise RuntimeError(f"{' '.join(args[:4])}...: exit {run.returncode}: {run.stderr.strip()[-300:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, 0


def _hilbench(args: list[str]) -> tuple[float, int]:
    """(CPU s, peak RSS KiB) of ``hilbench ARGS`` in a child measuring itself.  An ``--out`` file (or
    Parquet folder) is removed afterwards (so no child pays for unlinking an earlier output of hundreds of MB)."""
    run = subprocess.run(
        [sys.executable, "-c", _PROBE, *args],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env=_child_env(),
    )
    if "--out" in args:
        out = Path(args[args.index("--out") + 1])
        if out.is_dir():  # a Parquet dataset folder
            shutil.rmtree(out)
        else:
            out.unlink(missing_ok=True)
    cpu, rss, rc = run.stderr.strip().splitlines()[-1].split()
    if int(rc) != 0:
        raise RuntimeError(f"hilbench {' '.join(args)}: exit {rc}: {run.stderr.strip()[-300:]}")
    return float(cpu), int(rss)


def bench_big_dbc(sim_seconds: float, n_frames: int = N_FRAMES) -> BenchResult:
    """Registered in :data:`hilbench.benchmarks.BENCHMARKS`; ``sim_seconds`` is not used."""
    from hilbench.replay.writers import write_trace

    with tempfile.TemporaryDirectory() as tmp_dir:
        tmp = Path(tmp_dir)
        dbc = tmp / "big.dbc"
        t0 = time.perf_counter()
        n_signals = big_dbc(dbc)
        log = tmp / "big.log"
        _write_log(log, big_trace_frames(n_frames))
        for suffix in (".asc", ".blf", ".trc"):
            write_trace(tmp / f"big{suffix}", big_trace_frames(n_frames // 4))
        _write_log(tmp / "big10.log", big_trace_frames(10 * n_frames))
        _write_log(tmp / "big100.log", big_trace_frames(100))
        prep_s = time.perf_counter() - t0
        _DBC_CACHE["HILBENCH_DBC_CACHE"] = str(tmp / "dbc-cache")
        small = ["replay", str(tmp / "big100.log"), "--decode", "--dbc", str(dbc), "--out", str(tmp / "s.csv")]
        cold_s, _ = _hilbench(small)  # parses the DBC and caches it
        warm_s, small_rss = _hilbench(small)
        figures = []
        cpu, rss = _hilbench(["replay", str(log), "--decode", "--dbc", str(dbc), "--out", str(tmp / "o.csv")])
        hb_rate = n_frames / cpu
        figures.append(Figure("candump", hb_rate, " frames/CPU-s", ".3g"))
        for suffix in (".asc", ".blf", ".trc"):
            c, _ = _hilbench(
                ["replay", str(tmp / f"big{suffix}"), "--decode", "--dbc", str(dbc), "--out", str(tmp / "o.csv")]
            )
            figures.append(Figure(suffix[1:].upper(), (n_frames // 4) / c, " frames/CPU-s", ".3g"))
        cpu_pq, rss_pq = _hilbench(["replay", str(log), "--decode", "--dbc", str(dbc), "--out", str(tmp / "o.parquet")])
        figures.append(Figure("candump->parquet", n_frames / cpu_pq, " frames/CPU-s", ".3g"))
        figures.append(Figure("its peak RSS", rss_pq / 1024, " MiB", ".0f"))
        _, cpu_ct, _ = _run_child([sys.executable, "-m", "cantools", "decode", str(dbc)], stdin_path=log)
        ct_rate = n_frames / cpu_ct
        figures.append(Figure("cantools decode", ct_rate, " frames/CPU-s", ".3g"))
        figures.append(Figure("ratio", hb_rate / ct_rate, "x", ".1f"))
        cpu10, rss10 = _hilbench(
            ["replay", str(tmp / "big10.log"), "--decode", "--dbc", str(dbc), "--out", str(tmp / "o.csv")]
        )
        figures.append(
            Figure("candump marginal (10N - N)", 9 * n_frames / max(cpu10 - cpu, 1e-3), " frames/CPU-s", ".3g")
        )
        figures.append(Figure("peak RSS", rss / 1024, " MiB", ".0f"))
        figures.append(Figure("at 10x frames", rss10 / 1024, " MiB", ".0f"))
        figures.append(Figure("100 frames: cold DBC cache", cold_s, " s CPU", ".3f"))
        figures.append(Figure("cached", warm_s, " s CPU", ".3f"))
        figures.append(Figure("", small_rss / 1024, " MiB", ".0f"))
    _DBC_CACHE.clear()
    what = (
        f"{n_frames} frames, generated DBC of {N_MESSAGES} messages / {n_signals} signals -> CSV, "
        "end to end per CPU s of the child (ASC/BLF/TRC: a quarter of the frames; parquet: all of them; marginal: the "
        "extra CPU of 10N frames over N, i.e. without start-up; the DBC parsed once, then from the "
        "parsed-DBC cache; 100 frames: the whole process with the DBC parsed (cold) and cached; "
        "warm-up = writing the files)"
    )
    return BenchResult(name="replay.big_dbc", warmup_s=prep_s, what=what, figures=figures)


def bench_startup(sim_seconds: float) -> BenchResult:
    """Registered in :data:`hilbench.benchmarks.BENCHMARKS`; ``sim_seconds`` is not used."""
    from hilbench.replay.dbcfile import default_dbc

    dbc = default_dbc() or Path(__file__).resolve().parents[2] / "tests" / "data" / "traces" / "fixture.dbc"
    with tempfile.TemporaryDirectory() as tmp_dir:
        tmp = Path(tmp_dir)
        from hilbench.benchmarks.replay_decode import write_bench_trace

        t0 = time.perf_counter()
        write_bench_trace(dbc, tmp / "t.log", 100)
        prep_s = time.perf_counter() - t0
        _DBC_CACHE["HILBENCH_DBC_CACHE"] = str(tmp / "dbc-cache")
        bare_runs = [_run_child([sys.executable, "-c", "pass"]) for _ in range(5)]
        help_runs = [_run_child([sys.executable, "-m", "hilbench", "--help"]) for _ in range(5)]
        decode_runs = [
            _hilbench(["replay", str(tmp / "t.log"), "--decode", "--dbc", str(dbc), "--out", str(tmp / "o.csv")])
            for _ in range(5)
        ]
    _DBC_CACHE.clear()
    figures = [
        Figure("bare interpreter (python -c pass)", min(c for _, c, _ in bare_runs), " s CPU", ".3f"),
        Figure("--help", min(w for w, _, _ in help_runs), " s wall", ".3f"),
        Figure("", min(c for _, c, _ in help_runs), " s CPU", ".3f"),
        Figure("decode 100 frames", min(c for c, _ in decode_runs), " s CPU", ".3f"),
        Figure("peak RSS", min(r for _, r in decode_runs) / 1024, " MiB", ".0f"),
    ]
    return BenchResult(
        name="cli.startup",
        warmup_s=prep_s,
        what=f"whole processes (interpreter start included), best of 5, {dbc.name} (parsed-DBC cache warm "
        "after the first)",
        figures=figures,
    )
