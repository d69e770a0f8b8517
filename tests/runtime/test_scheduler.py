"""Scheduler and clocks on virtual time: absolute deadlines, lateness, overruns, no drift."""

from __future__ import annotations

import time

from hilbench.interrupt import StopFlag
from hilbench.runtime.clock import MonotonicClock, VirtualClock
from hilbench.runtime.scheduler import Scheduler, TickLog, percentiles_us

P = 10_000_000


class LateClock(VirtualClock):
    """Virtual clock whose wake-ups are late by a scripted amount (a loaded machine)."""

    def __init__(self, late_ns):
        super().__init__(1_000)
        self.late = list(late_ns)

    def sleep_until_ns(self, t_ns):
        super().sleep_until_ns(t_ns)
        self.advance_ns(self.late.pop(0) if self.late else 0)


def test_deadlines_are_absolute_and_lateness_is_recorded():
    late = [0, 3_000_000, 25_000_000, 0, 0, 0]
    clock = LateClock(late)
    log = TickLog()
    seen = []

    def step(k, deadline):
        seen.append((k, deadline))
        return True

    n = Scheduler(clock, P, log).run(step, max_cycles=6)
    assert n == 6
    assert [d for _, d in seen] == [1_000 + k * P for k in range(6)]  # t0 + k·P, never shifted
    # cycle 2 wakes 25 ms late (at 45 ms); cycles 3 and 4 run back to back at once (15, 5 ms late):
    # catch-up without skipping, and cycle 5 is on time again at t0 + 5P
    assert list(log.lateness_ns[:6]) == [0, 3_000_000, 25_000_000, 15_000_000, 5_000_000, 0]


def test_overrun_when_work_exceeds_the_period():
    clock = VirtualClock()
    log = TickLog()

    def step(k, deadline):
        clock.advance_ns(P + 1 if k == 2 else P // 2)
        return True

    Scheduler(clock, P, log).run(step, max_cycles=5)
    assert list(log.overrun[:5]) == [False, False, True, False, False]
    assert log.summary(0.01, True)["overruns"] == 1 == log.overruns


def test_stop_flag_and_step_return_end_the_loop():
    flag = StopFlag()

    def step(k, deadline):
        if k == 3:
            flag.request("SIGTERM")
        return True

    assert Scheduler(VirtualClock(), P, TickLog(), flag).run(step) == 4
    assert Scheduler(VirtualClock(), P, TickLog()).run(lambda k, d: k < 7) == 8
    assert flag.reason == "SIGTERM"


def test_ticklog_grows_and_percentiles():
    log = TickLog(16)
    for i in range(100):
        log.add(i * 1000, 0, 0, False)
    s = percentiles_us(log.lateness_ns[: log.n])
    assert log.n == 100 and s["max"] == 99.0 and s["p50"] == 49.5


def test_monotonic_clock_never_wakes_early():
    clock = MonotonicClock()
    for delay in (0, 200_000, -5_000_000):
        target = time.perf_counter_ns() + delay
        clock.sleep_until_ns(target)
        assert time.perf_counter_ns() >= target
