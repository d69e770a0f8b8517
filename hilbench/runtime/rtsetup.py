"""Optional real-time set-up of the loop process: affinity, SCHED_FIFO, mlockall, GC.

Each step is attempted only when configured; a step that is not permitted (no
CAP_SYS_NICE, memlock limit, ...) logs a warning and is listed in the returned
notes, never fails the run.  :func:`realtime_setup` is a context manager that
restores the garbage collector (and the scheduler, when it was changed) on exit.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import gc
import logging
import os
from collections.abc import Iterator
from contextlib import contextmanager

from hilbench.transport.config import RealtimeConfig

__all__ = ["realtime_setup"]

log = logging.getLogger(__name__)

_MCL_CURRENT = 1
_MCL_FUTURE = 2


def _mlockall() -> str | None:
    name = ctypes.util.find_library("c")
    if name is None:
        return "mlockall: libc not found"
    libc = ctypes.CDLL(name, use_errno=True)
    if libc.mlockall(_MCL_CURRENT | _MCL_FUTURE) != 0:
        return f"mlockall: {os.strerror(ctypes.get_errno())} (raise the memlock limit, e.g. ulimit -l unlimited)"
    return None


@contextmanager
def realtime_setup(cfg: RealtimeConfig) -> Iterator[list[str]]:
    """Apply ``cfg``; yields the list of what was applied or refused (for timing.json)."""
    notes: list[str] = []
    old_policy: tuple[int, os.sched_param] | None = None
    if cfg.cpu >= 0:
        try:
            os.sched_setaffinity(0, {cfg.cpu})
            notes.append(f"affinity: CPU {cfg.cpu}")
        except (OSError, ValueError) as e:
            notes.append(f"affinity CPU {cfg.cpu} not applied: {e}")
    if cfg.fifo_priority > 0:
        try:
            old_policy = (os.sched_getscheduler(0), os.sched_getparam(0))
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(cfg.fifo_priority))
            notes.append(f"SCHED_FIFO priority {cfg.fifo_priority}")
        except (OSError, AttributeError) as e:
            old_policy = None
            notes.append(f"SCHED_FIFO not applied: {e} (needs CAP_SYS_NICE or an rtprio limit)")
    if cfg.lock_memory:
        err = _mlockall()
        notes.append(err or "mlockall(MCL_CURRENT|MCL_FUTURE)")
    gc_was_enabled = gc.isenabled()
    if cfg.freeze_gc:
        gc.collect()
        gc.freeze()
        gc.disable()
        notes.append("gc frozen and disabled in the loop")
    for n in notes:
        if "not applied" in n or n.startswith("mlockall:"):
            log.warning("real-time set-up: %s", n)
    try:
        yield notes
    finally:
        if cfg.freeze_gc:
            gc.unfreeze()
            if gc_was_enabled:
                gc.enable()
        if old_policy is not None:
            try:
                os.sched_setscheduler(0, old_policy[0], old_policy[1])
            except OSError:
                pass
