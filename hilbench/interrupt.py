"""Turn SIGINT/SIGTERM into a clean stop of the loop (files closed in ``finally``).

The first signal sets the :class:`StopFlag`; the loop finishes its cycle and ends,
so the trace and the signals written so far are complete.  A second SIGINT raises
``KeyboardInterrupt`` (an escape hatch if the loop is stuck).  Handlers are only
installed from the main thread and restored on exit.
"""

from __future__ import annotations

import logging
import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType

__all__ = ["StopFlag", "stop_on_signals"]

log = logging.getLogger(__name__)


class StopFlag:
    __slots__ = ("requested", "reason")

    def __init__(self) -> None:
        self.requested = False
        self.reason: str | None = None

    def request(self, reason: str) -> None:
        if not self.requested:
            self.requested = True
            self.reason = reason

    def __call__(self) -> bool:
        return self.requested


@contextmanager
def stop_on_signals(flag: StopFlag) -> Iterator[StopFlag]:
    if threading.current_thread() is not threading.main_thread():
        yield flag
        return

    def handler(signum: int, frame: FrameType | None) -> None:
        name = signal.Signals(signum).name
        if flag.requested and signum == signal.SIGINT:
            raise KeyboardInterrupt
        log.warning("%s: stopping at the end of this cycle", name)
        flag.request(name)

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield flag
    finally:
        for s, h in old.items():
            signal.signal(s, h)
