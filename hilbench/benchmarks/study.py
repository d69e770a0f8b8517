"""Study-engine benchmarks for :data:`hilbench.benchmarks.BENCHMARKS` (figures printed, never asserted).

* ``study.kernel``: the batched closed-loop kernel alone — 64 variants of the blended 45 km/h
  stop stepped together in one compiled call on one core, µs per variant-step (1 ms step),
  beside the single-run kernel (``ClosedLoopRun.run()``) timed in the same benchmark.
* ``study.e2e``: end to end on one core, from reading ``configs/studies/blended_45kmh_lhs.yaml``
  (1,000 LHS variants) to the last Parquet row: simulated s per wall s, and where the time
  went (variant build, batched kernel, metrics, the rest = runner overhead: design,
  validation, Parquet writes, progress).
* ``study.dask``: the same study cut to 128 variants on a Dask LocalCluster of 1 and of 2
  workers (cluster started and every worker's kernels loaded before the clock starts):
  throughput ratio.
* ``sim.e2e``: one ``hilbench sim`` of the blended 45 km/h stop end to end in-process (YAML
  load and checks, run, session files) with and without the brake test report, beside its kernel.
"""

from __future__ import annotations

import io
import tempfile
import time
from pathlib import Path

from hilbench.benchmarks import BenchResult, Figure, pinned_to_one_core
from hilbench.paths import CONFIG_DIR, SCENARIO_DIR

__all__ = ["bench_sim_e2e", "bench_study_dask", "bench_study_e2e", "bench_study_kernel"]

STUDY = CONFIG_DIR / "studies" / "blended_45kmh_lhs.yaml"
SCENARIO = SCENARIO_DIR / "ep_compound_45kmh.yaml"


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
    from hilbench.study.design import design_values
    from hilbench.study.kernel import step_batch
    from hilbench.study.spec import load_study
    from hilbench.study.variants import VariantBuilder

    with pinned_to_one_core():
        spec = load_study(STUDY)
        b = VariantBuilder(spec)
        values = design_values(spec)[:64]
        t0 = time.perf_counter()
        step_batch([ClosedLoopRun(*b.build(values[0]))])
        warm = time.perf_counter() - t0
        best, cpu, steps = float("inf"), float("inf"), 0
        for _ in range(2):
            runners = [ClosedLoopRun(*b.build(v)) for v in values]
            for r in runners:
                r.first_row()
            t0, c0 = time.perf_counter(), time.process_time()
            step_batch(runners)  # stacking the 64 variants' arrays + the one compiled call
            best = min(best, time.perf_counter() - t0)
            cpu = min(cpu, time.process_time() - c0)
            steps = sum(int(round(float(r.x[_x_time()]) / r.scenario.step_s)) for r in runners)
        single_s, single_sim, single_steps, single_cpu = _single_kernel_times()
    return BenchResult(
        "study.kernel",
        warm,
        f"64 variants of {SCENARIO.stem} in one batched call (step_batch: stacking + kernel), one core "
        "(best of 2); single run (ClosedLoopRun.run) in the same process; wall clock, then process CPU",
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


def bench_study_e2e(sim_seconds: float) -> BenchResult:
    del sim_seconds
    from hilbench.study.engine import run_study
    from hilbench.study.spec import load_study

    with pinned_to_one_core(), tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        single_s, single_sim, single_steps = _single_kernel()  # also the JIT warm-up of the kernels
        warm = time.perf_counter() - t0
        t0 = time.perf_counter()
        spec = load_study(STUDY)
        res = run_study(spec, Path(tmp) / "out", progress=io.StringIO(), local_parallel=False)
        wall = time.perf_counter() - t0
    tm = res.timing
    rest = wall - tm["build_s"] - tm["kernel_s"] - tm["metrics_s"]
    return BenchResult(
        "study.e2e",
        warm,
        f"{res.n_runs} variants of {SCENARIO.stem}, one core, study file to "
        f"last Parquet row ({res.sim_s:.0f} s simulated, {wall:.1f} s wall)",
        [
            Figure("end to end", res.sim_s / wall, "× real time", ".0f"),
            Figure("kernel", 100 * tm["kernel_s"] / wall, " %", ".1f"),
            Figure("variant build", 100 * tm["build_s"] / wall, " %", ".1f"),
            Figure("metrics", 100 * tm["metrics_s"] / wall, " %", ".1f"),
            Figure("runner overhead", 100 * rest / wall, " %", ".1f"),
            Figure("single-run kernel", single_sim / single_s, "× real time", ".0f"),
        ],
    )


def bench_study_dask(sim_seconds: float) -> BenchResult:
    del sim_seconds
    import dataclasses
    import logging

    from distributed import Client, LocalCluster

    from hilbench.study.engine import run_study
    from hilbench.study.spec import DesignSpec, load_study

    spec = load_study(STUDY)
    spec = dataclasses.replace(spec, design=DesignSpec("lhs", 128, spec.design.seed), chunk_size=16)
    rates: dict[int, float] = {}
    warm = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        for n in (1, 2):
            t0 = time.perf_counter()
            with (
                LocalCluster(
                    n_workers=n,
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",
                    dashboard_address=None,
                    silence_logs=logging.ERROR,
                ) as cluster,
                Client(cluster) as c,
            ):
                c.run(_warm_worker)
                warm = max(warm, time.perf_counter() - t0)
                res = run_study(spec, Path(tmp) / f"w{n}", scheduler=cluster.scheduler_address, progress=io.StringIO())
            rates[n] = res.n_new / res.timing["compute_s"]
    return BenchResult(
        "study.dask",
        warm,
        "128 variants of the blended 45 km/h stop in chunks of 16, LocalCluster "
        "on loopback (workers warm; first submit to last result)",
        [
            Figure("1 worker", rates[1], " runs/s", ".1f"),
            Figure("2 workers", rates[2], " runs/s", ".1f"),
            Figure("speed-up", rates[2] / rates[1], "×", ".2f"),
        ],
    )


def _warm_worker() -> None:
    from hilbench.sim.closed_loop import ClosedLoopRun
    from hilbench.sim.scenario import load_scenario
    from hilbench.study.kernel import step_batch

    step_batch([ClosedLoopRun(load_scenario(SCENARIO))])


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
