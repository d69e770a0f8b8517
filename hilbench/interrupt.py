"""SIGINT/SIGTERM for the whole process: never lost, never tearing a file.

:func:`install` (called first thing by the CLI's ``main``) sets one handler for SIGINT
and SIGTERM.  The first signal is remembered (:func:`pending`) whatever happens next —
an exception raised from the handler can be swallowed by a library callback (numba's
cache callback prints ``Exception ignored ... KeyboardInterrupt`` and carries on), the
remembered signal cannot: the next :func:`stop_on_signals` stops its loop at once and
``main`` exits with 128 + the signal number.  What the handler does depends on the
innermost active mode:

* no mode (start-up, plain work): raise :class:`Interrupted` (a ``KeyboardInterrupt``);
* a session (:func:`stop_on_signals`): set the session's :class:`StopFlag` — the loop
  finishes its cycle, the folder is written, a second SIGINT raises (escape hatch, while
  ``escape`` is on; a session turns it off before its write-out);
* :func:`deferred` (write-out): only remember the signal, so a file being written is
  finished; the caller's exit code still says 128 + signal.

Handlers are only installed from the main thread.  Used without :func:`install` (tests,
library callers), :func:`stop_on_signals` installs the handler for its duration.
"""

from __future__ import annotations

import logging
import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType
from typing import Any

__all__ = ["StopFlag", "Interrupted", "stop_on_signals", "deferred", "install", "pending", "pending_name",
           "exit_code", "checkpoint", "reset_in_child", "SIGNALS"]

log = logging.getLogger(__name__)

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Interrupted(KeyboardInterrupt):
    """Raised by the handler outside a session loop; ``signum`` is the signal."""

    def __init__(self, signum: int) -> None:
        self.signum = int(signum)
        self.name = signal.Signals(signum).name
        super().__init__(self.name)


class StopFlag:
    __slots__ = ("requested", "reason", "escape")

    def __init__(self) -> None:
        self.requested = False
        self.reason: str | None = None
        self.escape = True
        """A second SIGINT raises (while on); off during write-out."""

    def request(self, reason: str) -> None:
        if not self.requested:
            self.requested = True
            self.reason = reason

    def __call__(self) -> bool:
        return self.requested


_DEFER = object()


class _State:
    def __init__(self) -> None:
        self.pending: int | None = None
        self.modes: list[Any] = []  # StopFlag or _DEFER, innermost last
        self.installed = False


_state = _State()


def _handler(signum: int, frame: FrameType | None) -> None:
    st = _state
    if st.pending is None:
        st.pending = signum
    mode = st.modes[-1] if st.modes else None
    name = signal.Signals(signum).name
    if mode is _DEFER:
        log.warning("%s: finishing the files being written first", name)
        return
    if isinstance(mode, StopFlag):
        if mode.requested and signum == signal.SIGINT and mode.escape:
            raise Interrupted(signum)
        if not mode.requested:
            log.warning("%s: stopping at the end of this cycle", name)
        mode.request(name)
        return
    raise Interrupted(signum)


def pending() -> int | None:
    """The first signal received since :func:`install` (None: none)."""
    return _state.pending


def pending_name() -> str | None:
    return None if _state.pending is None else signal.Signals(_state.pending).name


def exit_code() -> int | None:
    """128 + the pending signal's number, or None."""
    return None if _state.pending is None else 128 + _state.pending


def checkpoint() -> None:
    """Raise :class:`Interrupted` now if a signal arrived (and was swallowed somewhere)."""
    if _state.pending is not None:
        raise Interrupted(_state.pending)


def _main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


def reset_in_child(sigint: Any = signal.SIG_IGN) -> None:
    """In a forked worker: forget the parent's state; SIGINT ``sigint``, SIGTERM default while idle.

    A session in the worker (:func:`stop_on_signals`) then installs the handler for its run.
    """
    _state.installed = False
    _state.pending = None
    _state.modes.clear()
    signal.signal(signal.SIGINT, sigint)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


@contextmanager
def install() -> Iterator[None]:
    """Process-wide handler for SIGINT/SIGTERM (the CLI's whole lifetime); restores the old ones."""
    if not _main_thread() or _state.installed:
        yield
        return
    old = {s: signal.signal(s, _handler) for s in SIGNALS}
    _state.installed = True
    _state.pending = None
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        _state.installed = False
        _state.pending = None
        _state.modes.clear()


@contextmanager
def _mode(mode: Any) -> Iterator[None]:
    if not _main_thread():
        yield
        return
    own = not _state.installed
    old = {s: signal.signal(s, _handler) for s in SIGNALS} if own else {}
    _state.modes.append(mode)
    try:
        yield
    finally:
        _state.modes.pop()
        if own:
            for s, h in old.items():
                signal.signal(s, h)
            if not _state.modes:
                _state.pending = None


@contextmanager
def stop_on_signals(flag: StopFlag) -> Iterator[StopFlag]:
    """A session: signals set ``flag`` (also a signal that arrived before, under :func:`install`)."""
    if _state.pending is not None:
        flag.request(signal.Signals(_state.pending).name)
    with _mode(flag):
        yield flag


@contextmanager
def deferred() -> Iterator[None]:
    """Write-out: a signal is only remembered until the block ends."""
    with _mode(_DEFER):
        yield
