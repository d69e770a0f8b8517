"""Study-engine benchmarks for :data:`hilbench.benchmarks.BENCHMARKS` (figures printed, never asserted).

* ``study.kernel``: the batched closed-loop kernel alone — 64 variants of the blended 45 km/h
  stop stepped together in one compiled call on one core, µs per variant-step (1 ms step),
  beside the single-run kernel (``ClosedLoopRun.run()``) timed in the same benchmark.
* ``study.e2e``: end to end on one core, from reading ``configs/studies/blended_45kmh_lhs.yaml``
  (1,000 LHS variants) to the last Parquet row, in-process after a 2-variant warm-up study:
  simulated s per wall s and per CPU s, and where the time went (variant build, batched
  kernel, metrics, the rest = runner overhead: design, validation, Parquet writes, progress);
  then the same study as a cold ``hilbench study --no-report`` process on that core.
* ``study.dask``: the same study cut to 128 variants on a Dask LocalCluster of 1 and of 2
  workers (both clusters started and every worker warm from one real chunk before the clock;
  every core allowed, the benchmark CLI pins itself to one), run 1, 2, 1, 2 workers: best
  throughput ratio, worker CPU per run, and the share of the compute window the workers
  spend inside their runs (the engine's own dispatch losses).
* ``sim.e2e``: one ``hilbench sim`` of the blended 45 km/h stop end to end in-process (YAML
  load and checks, run, session files) with and without the brake test report, beside its kernel.
"""

from __future__ import annotations

import contextlib
import io
import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING

from hilbench.benchmarks import BenchResult, Figure, pinned_to_one_core
from hilbench.paths import CONFIG_DIR, SCENARIO_DIR

if TYPE_CHECKING:
    from collections.abc import Iterator

    from hilbench.study.chunk import ChunkTask
    from hilbench.study.spec import StudySpec

__all__ = ["bench_sim_e2e", "bench_study_dask", "bench_study_e2e", "bench_study_kernel"]

STUDY = CONFIG_DIR / "studies" / "blended_45kmh_lhs.yaml"
SMOKE_BELOW_S = 1.0
"""``sim_seconds`` below this (the smoke test's tiny size): study.e2e/study.dask run 4/8 variants."""
SCENARIO = SCENARIO_DIR / "ep_compound_45kmh.yaml"
KERNEL_ROUNDS = 5
"""Batched calls per ``study.kernel`` figure (≈ 1.3 s each), the best kept: on this shared
2-vCPU machine one call in two or three runs ±10 % slow."""


def _single_kernel() -> tuple[float, float, int]:
    """(wall s, simulated s, 1 ms steps) of one ClosedLoopRun.run() of the blended stop (best of 3)."""
    wall, sim_s, steps, _ = _single_kernel_times()
    return wall, sim_s, steps


def _single_kernel_times() -> tuple[float, float, int, float]:
    """:func:`_single_kernel` and the process CPU s (best of the same 3 runs)."""
    from hilbench.physics.train_layout import X_TIME
    from hilbench.sim.closed_loop import ClosedLoopRun
    from hilbench.sim.scenario import load_scenario
    from hilbench.system import load_system

    sc = load_scenario(SCENARIO)
    system = load_system(sc.config_path)
    ClosedLoopRun(sc, system).run()
    best, cpu, sim_s = float("inf"), float("inf"), 0.0
    for _ in range(3):
        r = ClosedLoopRun(sc, system)
        r.first_row()
        t0, c0 = time.perf_counter(), time.process_time()
        r.run()
        best = min(best, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
        sim_s = float(r.x[X_TIME])
    return best, sim_s, int(round(sim_s / sc.step_s)), cpu


def bench_study_kernel(sim_seconds: float) -> BenchResult:
    del sim_seconds
    from hilbench.sim.closed_loop import ClosedLoopRun
    from hilbench.study.chunk import RecordPool
    from hilbench.study.design import design_values
    from hilbench.study.kernel import step_batch
    from hilbench.study.spec import load_study
    from hilbench.study.variants import VariantBuilder

    pool = RecordPool()  # records reused from call to call, as the study's chunks do (run_chunk)
    with pinned_to_one_core():
        spec = load_study(STUDY)
        b = VariantBuilder(spec)
        values = design_values(spec)[:64]
        t0 = time.perf_counter()
        step_batch([ClosedLoopRun(*b.build(values[0]))])
        warm = time.perf_counter() - t0
        best, cpu, steps = float("inf"), float("inf"), 0
        for _ in range(KERNEL_ROUNDS):
            runners = [ClosedLoopRun(*b.build(v)) for v in values]
            for r in runners:
                pool.lend(r)
                r.first_row()
            t0, c0 = time.perf_counter(), time.process_time()
            step_batch(runners)  # stacking the 64 variants' arrays + the one compiled call
            best = min(best, time.perf_counter() - t0)
            cpu = min(cpu, time.process_time() - c0)
            steps = sum(int(round(float(r.x[_x_time()]) / r.scenario.step_s)) for r in runners)
            for r in runners:
                pool.give_back(r)
        single_s, single_sim, single_steps, single_cpu = _single_kernel_times()
    return BenchResult(
        "study.kernel",
        warm,
        f"64 variants of {SCENARIO.stem} in one batched call (step_batch: stacking + kernel; records reused "
        f"from call to call, as a study's chunks do), one core (best of {KERNEL_ROUNDS}); single run (ClosedLoopRun.run) in the same process; wall clock, then process CPU",
        [
            Figure("batched", best / steps * 1e6, " µs per variant-step", ".2f"),
            Figure("= per variant", steps * 1e-3 / best, "× real time", ".0f"),
            Figure("single-run kernel", single_s / single_steps * 1e6, " µs per step", ".2f"),
            Figure("=", single_sim / single_s, "× real time", ".0f"),
            Figure("CPU: batched", cpu / steps * 1e6, " µs per variant-step", ".2f"),
            Figure("single-run", single_cpu / single_steps * 1e6, " µs per step", ".2f"),
        ],
    )


def _x_time() -> int:
    from hilbench.physics.train_layout import X_TIME

    return X_TIME


def _small_study(tmp: Path, samples: int) -> Path:
    """The e2e study cut to ``samples`` variants, written next to it in ``tmp`` (absolute scenario path)."""
    import yaml

    data = yaml.safe_load(STUDY.read_text(encoding="utf-8"))
    data["scenario"] = str((STUDY.parent / data["scenario"]).resolve())
    data["design"]["samples"] = samples
    out = tmp / f"{STUDY.stem}_{samples}.yaml"
    out.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return out


def _cold_cli(tmp: Path, study: Path) -> tuple[float, float]:
    """(wall s, simulated s) of ``hilbench study STUDY --out DIR --no-report`` as a fresh process on
    this core: interpreter start, imports, JIT cache load, the study, the last Parquet row."""
    import os
    import subprocess
    import sys

    from hilbench.study.results import RESULTS, read_results

    out = tmp / "cold"
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "hilbench.cli.main", "study", str(study), "--out", str(out), "--no-report"],
        check=True,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    wall = time.perf_counter() - t0
    table = read_results(out / RESULTS)
    return wall, float(sum(v or 0.0 for v in table.column("sim_time_s").to_pylist()))


def bench_study_e2e(sim_seconds: float) -> BenchResult:
    import os

    from hilbench.study.engine import run_study
    from hilbench.study.spec import load_study

    with pinned_to_one_core(), tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        single_s, single_sim, single_steps = _single_kernel()  # also the JIT warm-up of the kernels
        # the batched kernel, the metric pass, pyarrow, scipy's LHS: loaded before the clock
        run_study(
            load_study(_small_study(Path(tmp), 2)), Path(tmp) / "warm", progress=io.StringIO(), local_parallel=False
        )
        warm = time.perf_counter() - t0
        load0 = os.getloadavg()[0]
        t0, c0 = time.perf_counter(), time.process_time()
        study = STUDY if sim_seconds >= SMOKE_BELOW_S else _small_study(Path(tmp), 4)
        spec = load_study(study)
        res = run_study(spec, Path(tmp) / "out", progress=io.StringIO(), local_parallel=False)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        cold_wall, cold_sim = _cold_cli(Path(tmp), study)
        load1 = os.getloadavg()[0]
    tm = res.timing
    rest = wall - tm["build_s"] - tm["kernel_s"] - tm["metrics_s"]
    return BenchResult(
        "study.e2e",
        warm,
        f"{res.n_runs} variants of {SCENARIO.stem}, one core, study file to last Parquet row "
        f"({res.sim_s:.0f} s simulated, {wall:.1f} s wall, {cpu:.1f} s CPU; load average {load0:.1f} → {load1:.1f})",
        [
            Figure("end to end", res.sim_s / wall, "× real time", ".0f"),
            Figure("per CPU s", res.sim_s / cpu, "× real time", ".0f"),
            Figure("kernel", 100 * tm["kernel_s"] / wall, " %", ".1f"),
            Figure("kernel CPU", 100 * tm["kernel_cpu_s"] / cpu, " % of CPU", ".1f"),
            Figure("variant build", 100 * tm["build_s"] / wall, " %", ".1f"),
            Figure("metrics", 100 * tm["metrics_s"] / wall, " %", ".1f"),
            Figure("runner overhead", 100 * rest / wall, " %", ".1f"),
            Figure("single-run kernel", single_sim / single_s, "× real time", ".0f"),
            Figure("cold `hilbench study --no-report` process", cold_sim / cold_wall, "× real time", ".0f"),
        ],
    )


def bench_study_dask(sim_seconds: float) -> BenchResult:
    import dataclasses

    from hilbench.study.chunk import ChunkTask
    from hilbench.study.design import design_values
    from hilbench.study.spec import DesignSpec, load_study

    spec = load_study(STUDY)
    n, chunk = (128, 16) if sim_seconds >= SMOKE_BELOW_S else (8, 2)
    spec = dataclasses.replace(spec, design=DesignSpec("lhs", n, spec.design.seed), chunk_size=chunk)
    warm_task = ChunkTask(spec, ((0, design_values(spec)[0]),))
    with _all_cores():  # `hilbench benchmark` pins itself to one core, and worker processes inherit it
        return _dask_rates(spec, warm_task)


@contextlib.contextmanager
def _all_cores() -> Iterator[None]:
    """Every CPU of the machine allowed for the block (and the processes it starts)."""
    import os

    if not hasattr(os, "sched_setaffinity"):
        yield
        return
    old = os.sched_getaffinity(0)
    try:
        os.sched_setaffinity(0, set(range(os.cpu_count() or 1)))
    except OSError:
        pass
    try:
        yield
    finally:
        os.sched_setaffinity(0, old)


def _dask_rates(spec: StudySpec, warm_task: ChunkTask) -> BenchResult:
    """Both clusters started and warm, then the study on 1, 2, 1, 2 workers: best of 2 each
    (interleaved, so a change of the machine's load hits both)."""
    import logging
    import os

    from distributed import Client, LocalCluster

    from hilbench.study.engine import run_study
    from hilbench.study.results import RESULTS, read_results

    logging.getLogger("distributed").setLevel(logging.WARNING)  # the cluster's start/stop chatter
    rates: dict[int, list[float]] = {1: [], 2: []}
    cpu_per_run: dict[int, list[float]] = {1: [], 2: []}
    busy: dict[int, list[float]] = {1: [], 2: []}  # runs' own wall time / (workers × compute time)
    loads: list[float] = []
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp, contextlib.ExitStack() as stack:
        clusters = {}
        for n in (1, 2):
            cluster = stack.enter_context(
                LocalCluster(
                    n_workers=n,
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",
                    dashboard_address=None,
                    silence_logs=logging.ERROR,
                )
            )
            client = stack.enter_context(Client(cluster))
            client.run(_warm_worker, warm_task)  # kernels, metric pass, the study's base files: loaded
            clusters[n] = (cluster, client)
        warm = time.perf_counter() - t0
        for rep in range(2):
            for n, (cluster, client) in clusters.items():
                loads.append(os.getloadavg()[0])
                cpu0 = client.run(time.process_time)
                res = run_study(
                    spec, Path(tmp) / f"w{n}-{rep}", scheduler=cluster.scheduler_address, progress=io.StringIO()
                )
                cpu1 = client.run(time.process_time)
                rates[n].append(res.n_new / res.timing["compute_s"])
                cpu_per_run[n].append(sum(cpu1[w] - cpu0[w] for w in cpu1) / res.n_new)
                table = read_results(Path(tmp) / f"w{n}-{rep}" / RESULTS)
                busy[n].append(
                    sum(v or 0.0 for v in table.column("wall_time_s").to_pylist()) / (n * res.timing["compute_s"])
                )
        loads.append(os.getloadavg()[0])
    best = {n: max(v) for n, v in rates.items()}
    runs = "; ".join(f"{n} worker{'s' if n > 1 else ''} " + ", ".join(f"{r:.1f}" for r in v) for n, v in rates.items())
    return BenchResult(
        "study.dask",
        warm,
        f"{spec.design.samples} variants of the blended 45 km/h stop in chunks of {spec.chunk_size}, "
        "LocalCluster on loopback, every core allowed "
        f"({len(os.sched_getaffinity(0)) if hasattr(os, 'sched_getaffinity') else '?'} CPUs; workers warm: "
        "kernels, metric pass and base files loaded; first submit to last result; runs 1, 2, 1, 2 workers, "
        f"best of 2 each; all runs/s: {runs}; load average {min(loads):.1f}–{max(loads):.1f})",
        [
            Figure("1 worker", best[1], " runs/s", ".1f"),
            Figure("2 workers", best[2], " runs/s", ".1f"),
            Figure("speed-up", best[2] / best[1], "×", ".2f"),
            Figure("worker CPU per run, 1 worker", min(cpu_per_run[1]) * 1e3, " ms", ".1f"),
            Figure("2 workers", min(cpu_per_run[2]) * 1e3, " ms", ".1f"),
            Figure("workers busy in their runs, 1 worker", 100 * max(busy[1]), " %", ".1f"),
            Figure("2 workers", 100 * max(busy[2]), " %", ".1f"),
        ],
    )


def _warm_worker(task: ChunkTask) -> None:
    from hilbench.study.chunk import run_chunk

    run_chunk(task)


def bench_sim_e2e(sim_seconds: float) -> BenchResult:
    del sim_seconds
    from hilbench.report import write_report
    from hilbench.sim.session import run_scenario

    with pinned_to_one_core(), tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        single_s, single_sim, _ = _single_kernel()
        warm = time.perf_counter() - t0
        walls: dict[bool, float] = {}
        for report in (False, True):
            best = float("inf")
            for i in range(2):
                out = Path(tmp) / f"r{int(report)}{i}"
                t0 = time.perf_counter()
                run_scenario(SCENARIO, out)  # what `hilbench sim` does: load, check, run, session files
                if report:
                    write_report(out)
                best = min(best, time.perf_counter() - t0)
            walls[report] = best
    return BenchResult(
        "sim.e2e",
        warm,
        f"hilbench sim {SCENARIO.name} in-process: load + run + session files "
        f"(+ brake test report), {single_sim:.1f} s simulated, best of 2",
        [
            Figure("kernel", single_sim / single_s, "× real time", ".0f"),
            Figure("end to end, no report", single_sim / walls[False], "× real time", ".0f"),
            Figure("with report", single_sim / walls[True], "× real time", ".1f"),
            Figure("no report = kernel ×", walls[False] / single_s, "", ".0f"),
            Figure("with report = kernel ×", walls[True] / single_s, "", ".0f"),
        ],
    )
