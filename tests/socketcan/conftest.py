"""Fixtures of the socketcan tier: real SocketCAN buses on vcan0 and can-utils peers.

Every test here carries ``@pytest.mark.socketcan``; the root conftest skips them with a
reason where the kernel has no AF_CAN/vcan0, and ``scripts/test`` runs them inside
``scripts/vcan-vm`` on such hosts.  Timeouts are generous (the VM runs ~20x slower than
the host); nothing here asserts wall-clock timing.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import can
import pytest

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
