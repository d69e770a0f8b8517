"""Fixed-period loop on absolute deadlines with per-tick timing evidence.

Deadline of cycle k: ``t0 + k·period`` (never ``sleep(period)``, so no drift).  Per
cycle the loop records the wake-up lateness, the CPU time of the loop thread
(``time.thread_time_ns``) and whether the work ran past the next deadline (overrun).
``work`` is the wall time of the step (also in lock-step).  A late loop does not skip cycles: each cycle is one period of model time, so it
catches up by running the missed cycles back to back (each counted as late).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from hilbench.runtime.clock import Clock

__all__ = ["TickLog", "Scheduler", "percentiles_us"]

_PCTS = (50.0, 90.0, 99.0, 99.9)


def percentiles_us(values_ns: np.ndarray) -> dict[str, float]:
    """p50/p90/p99/p99.9/max/mean of ns values, in µs (empty → {})."""
    if values_ns.size == 0:
        return {}
    us = values_ns.astype(np.float64) / 1e3
    out = {f"p{p:g}": float(np.percentile(us, p)) for p in _PCTS}
    out["max"] = float(us.max())
    out["mean"] = float(us.mean())
    return out


class TickLog:
    """Preallocated per-cycle records (grows by doubling outside the steady state)."""

    def __init__(self, capacity: int = 1024) -> None:
        capacity = max(16, capacity)
        self.lateness_ns = np.zeros(capacity, np.int64)
        self.cpu_ns = np.zeros(capacity, np.int64)
        self.work_ns = np.zeros(capacity, np.int64)
        self.overrun = np.zeros(capacity, np.bool_)
        self.n = 0
        self.overruns = 0
        """Cycles with ``overrun`` set so far (kept as they are added)."""

    def _grow(self) -> None:
        for name in ("lateness_ns", "cpu_ns", "work_ns", "overrun"):
            a = getattr(self, name)
            b = np.zeros(a.size * 2, a.dtype)
            b[: a.size] = a
            setattr(self, name, b)

    def add(self, lateness_ns: int, cpu_ns: int, work_ns: int, overrun: bool) -> None:
        if self.n == self.lateness_ns.size:
            self._grow()
        i = self.n
        self.lateness_ns[i] = lateness_ns
        self.cpu_ns[i] = cpu_ns
        self.work_ns[i] = work_ns
        self.overrun[i] = overrun
        self.overruns += bool(overrun)
        self.n = i + 1

    def summary(self, period_s: float, virtual: bool) -> dict[str, Any]:
        n = self.n
        return {
            "clock": "virtual (lock-step)" if virtual else "monotonic (real time)",
            "period_s": period_s,
            "cycles": n,
            "overruns": int(self.overrun[:n].sum()),
            "lateness_us": percentiles_us(self.lateness_ns[:n]),
            "cpu_per_cycle_us": percentiles_us(self.cpu_ns[:n]),
            "work_per_cycle_us": percentiles_us(self.work_ns[:n]),
        }


@dataclass(slots=True)
class Scheduler:
    """Runs ``step(k, deadline_ns) -> bool`` once per period until it returns False or stop."""

    clock: Clock
    period_ns: int
    log: TickLog
    stop_requested: Callable[[], bool] = lambda: False

    def run(self, step: Callable[[int, int], bool], max_cycles: int | None = None) -> int:
        """Returns the number of cycles run."""
        clock = self.clock
        period = self.period_ns
        thread_ns = time.thread_time_ns
        wall_ns = time.perf_counter_ns
        log = self.log
        t0 = clock.now_ns()
        k = 0
        while (max_cycles is None or k < max_cycles) and not self.stop_requested():
            deadline = t0 + k * period
            clock.sleep_until_ns(deadline)
            wake = clock.now_ns()
            c0 = thread_ns()
            w0 = wall_ns()
            go_on = step(k, deadline)
            w1 = wall_ns()
            c1 = thread_ns()
            end = clock.now_ns()
            log.add(wake - deadline, c1 - c0, w1 - w0, end > deadline + period)
            k += 1
            if not go_on:
                break
        return k
