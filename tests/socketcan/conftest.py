"""Fixtures of the socketcan tier: real SocketCAN buses on vcan0 and can-utils peers.

Every test here carries ``@pytest.mark.socketcan``; the root conftest skips them with a
reason where the kernel has no AF_CAN/vcan0, and ``scripts/test`` runs them inside
``scripts/vcan-vm`` on such hosts.  Timeouts are generous (the VM runs ~20x slower than
the host); nothing here asserts wall-clock timing.

Inside the VM nothing may be compiled: ``scripts/test`` compiles every kernel on the host
for the "generic" CPU first, and a compile under tcg costs minutes.  numba's
``numba:compile`` event fires only on a cache miss; every one seen in this process fails
the run, naming the kernels.  (Forked children inherit this process's kernels.)
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator

import can
import pytest
from numba.core import event as numba_event

from hilbench.transport.bus import open_bus
from hilbench.transport.config import BusConfig

from .peers import require_can_utils

CHANNEL = "vcan0"
OpenVcan = Callable[..., can.BusABC]


@pytest.fixture
def open_vcan() -> Iterator[OpenVcan]:
    """Opens python-can socketcan buses on vcan0 through hilbench's transport; closes them after."""
    buses: list[can.BusABC] = []

    def _open(**kwargs: object) -> can.BusABC:
        bus = open_bus(BusConfig(interface="socketcan", channel=CHANNEL), **kwargs)  # type: ignore[arg-type]
        buses.append(bus)
        return bus

    yield _open
    for bus in buses:
        bus.shutdown()


@pytest.fixture
def can_utils() -> None:
    require_can_utils()


class _CompileWatch(numba_event.Listener):
    """Names of the kernels numba compiled (cache misses) in this process."""

    def __init__(self) -> None:
        self.compiled: list[str] = []

    def on_start(self, ev: numba_event.Event) -> None:
        disp = ev.data.get("dispatcher") if isinstance(ev.data, dict) else None
        self.compiled.append(getattr(getattr(disp, "py_func", None), "__qualname__", repr(disp)))

    def on_end(self, ev: numba_event.Event) -> None:
        pass


IN_VM = os.environ.get("HILBENCH_IN_VCAN_VM") == "1"
_watch = _CompileWatch()
if IN_VM:
    numba_event.register("numba:compile", _watch)


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    if IN_VM and _watch.compiled:
        names = ", ".join(sorted(set(_watch.compiled)))
        tr = session.config.pluginmanager.get_plugin("terminalreporter")
        if tr is not None:
            tr.write_line(
                f"numba compiled {len(_watch.compiled)} kernel(s) inside the VM (cache misses: warm the cache "
                f"on the host with NUMBA_CPU_NAME=generic, see scripts/test): {names}",
                red=True,
            )
        session.exitstatus = pytest.ExitCode.TESTS_FAILED
