"""Live-bus interlocks (issue 12 item 11): nothing goes onto a shared bus without a guard.

* :func:`check_interface`: ``bus.interface`` must be an interface a bench uses
  (:data:`BENCH_INTERFACES`); interfaces that bridge CAN over a network
  (:data:`NETWORK_INTERFACES`) need the explicit opt-in ``bus.allow_network_interface``.
* :func:`listen_before_send`: on every channel that is not python-can's in-process
  ``virtual`` bus (vcan counts: other processes share it), listen for ``window_s`` on
  the IDs this process is about to send (kernel-side filters on SocketCAN) and refuse
  with one line (:class:`~hilbench.errors.BusInUseError`, exit 3) when another node
  already sends any of them — unless ``force``.
"""

from __future__ import annotations

import logging
import time
from collections import Counter
from collections.abc import Collection, Mapping
from typing import Any

import can

from hilbench.errors import BusInUseError, TransportError

__all__ = ["BENCH_INTERFACES", "NETWORK_INTERFACES", "check_interface", "listen_before_send", "is_live"]

log = logging.getLogger(__name__)

BENCH_INTERFACES = frozenset(
    {
        "socketcan",
        "pcan",
        "kvaser",
        "vector",
        "ixxat",
        "virtual",
        "neovi",
        "nican",
        "nixnet",
        "systec",
        "etas",
        "canalystii",
        "gs_usb",
        "slcan",
        "usb2can",
        "cantact",
        "seeedstudio",
        "serial",
        "robotell",
        "iscan",
        "socketcan_native",
        "socketcan_ctypes",
    }
)
"""python-can interfaces of CAN adapters on the bench PC (and the in-process virtual bus)."""
NETWORK_INTERFACES = frozenset({"udp_multicast", "socketcand"})
"""python-can interfaces that carry CAN frames over an IP network: opt-in only."""


def check_interface(interface: str, *, allow_network: bool = False, key: str = "interface") -> None:
    """:raises ValueError: unknown interface, or a network bridge without the opt-in."""
    if interface in NETWORK_INTERFACES:
        if not allow_network:
            raise ValueError(
                f"{key}: {interface!r} bridges CAN over the network; set "
                f"allow_network_interface: true to use it on purpose"
            )
        return
    if interface not in BENCH_INTERFACES:
        raise ValueError(
            f"{key}: expected a bench CAN interface ({', '.join(sorted(BENCH_INTERFACES))}), got {interface!r}"
        )


def is_live(interface: str) -> bool:
    """Whether frames sent on this interface can reach another process or a real node."""
    return interface != "virtual"


def _open(interface: str, channel: str, ids: Collection[int]) -> can.BusABC:
    kwargs: dict[str, Any] = {"interface": interface, "channel": channel, "ignore_config": True}
    if interface == "socketcan":
        kwargs["can_filters"] = [{"can_id": i, "can_mask": 0x7FF, "extended": False} for i in sorted(ids)]
    return can.Bus(**kwargs)


def listen_before_send(
    interface: str,
    channel: str,
    ids: Mapping[int, str],
    *,
    window_s: float,
    force: bool = False,
    what: str = "this process",
) -> Counter[int]:
    """Listen ``window_s`` for frames with the IDs ``ids`` (ID → message name) that ``what`` will send.

    Returns the counts seen (empty on the virtual bus or with ``force``).
    :raises BusInUseError: another node already sends one of these IDs (and not ``force``).
    :raises TransportError: the channel cannot be opened for listening.
    """
    seen: Counter[int] = Counter()
    if not is_live(interface) or force or not ids or window_s <= 0:
        return seen
    try:
        bus = _open(interface, channel, ids)
    except Exception as e:  # backends raise CanError, OSError, ImportError
        reason = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise TransportError(f"cannot open CAN channel {channel!r} with interface {interface!r}: {reason}") from e
    try:
        end = time.monotonic() + window_s
        while (left := end - time.monotonic()) > 0:
            msg = bus.recv(left)
            if msg is None:
                break
            if not msg.is_extended_id and not msg.is_error_frame and msg.arbitration_id in ids:
                seen[msg.arbitration_id] += 1
    finally:
        bus.shutdown()
    if seen:
        busy = ", ".join(f"{ids[i]} ({i:03X}) {n}×" for i, n in sorted(seen.items()))
        raise BusInUseError(
            f"{interface}:{channel}: another node already sends {busy} within {window_s:g} s, "
            f"which {what} is about to send; refusing (--force sends anyway)"
        )
    return seen
