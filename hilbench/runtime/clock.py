"""Clocks for the loop: wall-clock monotonic (real time) and virtual (lock-step, tests).

Time is integer nanoseconds.  :class:`MonotonicClock` reads ``time.perf_counter_ns``
(``CLOCK_MONOTONIC`` on Linux) and sleeps to an **absolute** deadline with libc
``clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME)`` (ctypes releases the GIL), so a
late wake-up never shifts later deadlines; where that call is unavailable it falls
back to a relative ``time.sleep`` of the remaining time.  :class:`VirtualClock`
only moves when told to, so lock-step sessions and tests are deterministic.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import logging
import os
import time
from typing import Protocol

__all__ = ["Clock", "MonotonicClock", "VirtualClock"]

log = logging.getLogger(__name__)

_CLOCK_MONOTONIC = 1
_TIMER_ABSTIME = 1
_EINTR = 4


class _Timespec(ctypes.Structure):
    _fields_ = [("tv_sec", ctypes.c_long), ("tv_nsec", ctypes.c_long)]


def _load_nanosleep() -> object | None:
    if not hasattr(time, "CLOCK_MONOTONIC") or os.name != "posix":
        return None
    if time.get_clock_info("perf_counter").implementation != "clock_gettime(CLOCK_MONOTONIC)":
        return None
    name = ctypes.util.find_library("c")
    if name is None:
        return None
    try:
        fn = ctypes.CDLL(name, use_errno=True).clock_nanosleep
    except (OSError, AttributeError):
        return None
    fn.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.POINTER(_Timespec), ctypes.POINTER(_Timespec)]
    fn.restype = ctypes.c_int
    return fn


class Clock(Protocol):
    def now_ns(self) -> int: ...

    def sleep_until_ns(self, t_ns: int) -> None: ...

    @property
    def virtual(self) -> bool: ...


class MonotonicClock:
    """``perf_counter_ns`` + absolute-deadline sleep."""

    virtual = False

    def __init__(self) -> None:
        self._nanosleep = _load_nanosleep()
        self._ts = _Timespec()
        self.absolute = self._nanosleep is not None
        if not self.absolute:
            log.debug("clock_nanosleep(TIMER_ABSTIME) unavailable: relative sleeps")

    def now_ns(self) -> int:
        return time.perf_counter_ns()

    def sleep_until_ns(self, t_ns: int) -> None:
        if self._nanosleep is not None:
            ts = self._ts
            ts.tv_sec, ts.tv_nsec = divmod(t_ns, 1_000_000_000)
            while self._nanosleep(_CLOCK_MONOTONIC, _TIMER_ABSTIME, ctypes.byref(ts), None) == _EINTR:  # type: ignore[operator]  # ctypes foreign function: untyped result
                pass
            return
        delay = t_ns - time.perf_counter_ns()
        if delay > 0:
            time.sleep(delay / 1e9)


class VirtualClock:
    """Virtual time: ``sleep_until_ns`` jumps there at once."""

    virtual = True

    def __init__(self, start_ns: int = 0) -> None:
        self._t = start_ns

    def now_ns(self) -> int:
        return self._t

    def sleep_until_ns(self, t_ns: int) -> None:
        if t_ns > self._t:
            self._t = t_ns

    def advance_ns(self, dt_ns: int) -> None:
        if dt_ns < 0:
            raise ValueError(f"dt_ns: expected >= 0, got {dt_ns}")
        self._t += dt_ns
