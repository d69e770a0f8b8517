"""CAN-session benchmarks for :data:`hilbench.benchmarks.BENCHMARKS` (figures printed, never asserted).

* ``can.pc_cycle``: CPU time of the PC's own work per 10 ms cycle — 10 × 1 ms mechanics, all
  encoding/decoding/E2E, virtual-bus send and receive, trace recording, supervision — in a
  lock-step session of the EP compound stop with six emulated BCUs (the emulators' CPU time is
  measured apart and excluded).  Goal: p99 ≤ 1 ms.  Beside it the same PC work in a 5 s
  *real-time* session (monotonic deadlines, the emulators serving the virtual bus from their
  own thread; CPU time of the loop thread, ``time.thread_time``), so the two can be compared
  (issue 12 item 9: real time cost about twice lock-step).  Third, the lock-step session again
  *paced*: its virtual clock also waits out each 10 ms period on the wall clock, so the loop
  idles between cycles as in real time, with the same work and no emulator thread.  Paced
  lock-step costs what real time costs (measured 2026-12-23): the real-time surplus is the
  idle time itself — caches, TLB and branch predictors cold after other processes (and the
  emulator thread) ran — not work that only real time does.  Busy-waiting instead of
  sleeping does not remove it on a shared machine (measured 2026-12-23, README).
* ``can.lockstep``: a 60 s lock-step session (80 km/h, blended service 0.36 m/s²: about a 60 s
  stop) with six emulated BCUs on the virtual bus; real-time factor on the wall clock and on
  the process CPU time.  Goal: ≥ 10× real time.
"""

from __future__ import annotations

import dataclasses
import json
import tempfile
import time
from pathlib import Path
from typing import Any

from hilbench.benchmarks import BenchResult, Figure, run_length_s
from hilbench.paths import DEFAULT_CONFIG, SCENARIO_DIR
from hilbench.runtime.bench import load_bench
from hilbench.runtime.clock import MonotonicClock, VirtualClock
from hilbench.runtime.command import load_run_spec
from hilbench.runtime.session import TIMING_JSON, RunSpec, Session

__all__ = ["bench_pc_cycle", "bench_lockstep"]


class _PacedVirtualClock(VirtualClock):
    """Virtual (lock-step) time whose waits also last until the same deadline on the wall clock."""

    def __init__(self) -> None:
        super().__init__()
        self._wall = MonotonicClock()
        self._t0: int | None = None

    def sleep_until_ns(self, t_ns: int) -> None:
        if self._t0 is None:
            self._t0 = self._wall.now_ns() - t_ns
        self._wall.sleep_until_ns(self._t0 + t_ns)
        super().sleep_until_ns(t_ns)


def _session(
    spec: RunSpec, config: Path, lockstep: bool = True, paced: bool = False
) -> tuple[dict[str, Any], float, float]:
    bench = load_bench(config)
    with tempfile.TemporaryDirectory() as d:
        c0 = time.process_time()
        session = Session(bench, spec, lockstep=lockstep, out_dir=d)
        if paced:
            session.clock = _PacedVirtualClock()
        session.run()
        cpu = time.process_time() - c0
        timing = json.loads((Path(d) / TIMING_JSON).read_text())
    return timing, cpu, timing["simulated_time_s"]


def bench_pc_cycle(sim_seconds: float) -> BenchResult:
    path = SCENARIO_DIR / "ep_compound_45kmh.yaml"  # to standstill, at most sim_seconds
    bench = load_bench(DEFAULT_CONFIG)
    spec = load_run_spec(path, bench.control)
    spec = dataclasses.replace(
        spec, time_limit_s=run_length_s(spec.time_limit_s, spec.brake_initiation_time_s, sim_seconds)
    )
    t0 = time.perf_counter()
    _session(spec, DEFAULT_CONFIG)  # JIT cache load / compile
    warm = time.perf_counter() - t0
    timing, _, sim_s = _session(spec, DEFAULT_CONFIG)
    pc = timing["pc_cpu_per_cycle_us"]
    rt_spec = RunSpec(**{**{f: getattr(spec, f) for f in spec.__dataclass_fields__}, "time_limit_s": 5.0})
    rt, _, rt_s = _session(rt_spec, DEFAULT_CONFIG, lockstep=False)
    rpc = rt["pc_cpu_per_cycle_us"]
    paced = _session(rt_spec, DEFAULT_CONFIG, paced=True)[0]["pc_cpu_per_cycle_us"]
    return BenchResult(
        "can.pc_cycle",
        warm,
        f"{spec.name}, {timing['cycles']} cycles ({sim_s:.1f} s) lock-step; "
        f"{rt['cycles']} cycles ({rt_s:.1f} s) real time, {rt['overruns']} overruns",
        [
            Figure("PC CPU per 10 ms cycle, lock-step p50", pc["p50"], " µs", ".0f"),
            Figure("p99", pc["p99"], " µs", ".0f"),
            Figure("max", pc["max"], " µs", ".0f"),
            Figure("real time p50", rpc["p50"], " µs", ".0f"),
            Figure("p99", rpc["p99"], " µs", ".0f"),
            Figure("max", rpc["max"], " µs", ".0f"),
            Figure("lock-step paced at real time (5 s) p50", paced["p50"], " µs", ".0f"),
            Figure("p99", paced["p99"], " µs", ".0f"),
        ],
    )


def bench_lockstep(sim_seconds: float) -> BenchResult:
    dur = max(1.0, sim_seconds)
    spec = RunSpec(
        name="blended_80kmh_60s",
        initial_speed_m_s=80 / 3.6,
        brake_initiation_time_s=1.0,
        time_limit_s=dur,
        stop_at_standstill=False,
        mode="service, ep_compound",
        command=lambda t: (1.0, 0.36, 1.0) if t >= 1.0 - 1e-9 else (0.0, 0.0, 1.0),
    )
    t0 = time.perf_counter()
    _session(
        RunSpec(**{**{f: getattr(spec, f) for f in spec.__dataclass_fields__}, "time_limit_s": 0.5}), DEFAULT_CONFIG
    )
    warm = time.perf_counter() - t0
    w0 = time.perf_counter()
    timing, cpu, sim_s = _session(spec, DEFAULT_CONFIG)
    wall = time.perf_counter() - w0
    return BenchResult(
        "can.lockstep",
        warm,
        f"{sim_s:.0f} s simulated, six emulated BCUs, virtual bus",
        [
            Figure("real-time factor", sim_s / wall, "× (wall, incl. set-up)", ".1f"),
            Figure("", sim_s / timing["wall_time_s"], "× (wall, loop)", ".1f"),
            Figure("", sim_s / cpu, "× (process CPU)", ".1f"),
            Figure("cycle CPU p50", timing["cpu_per_cycle_us"]["p50"], " µs", ".0f"),
        ],
    )
