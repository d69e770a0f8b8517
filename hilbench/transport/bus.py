"""Open CAN buses from the ``bus`` config through python-can — the only place that does.

``can.Bus(..., ignore_config=True)`` so ``~/.canrc``, ``/etc/can.conf`` and ``CAN_*``
environment variables never change a bench run.  ``virtual`` is python-can's
in-process bus; ``socketcan`` the Linux kernel bus (bitrate set with ``ip link``, so it
is read back and compared instead of passed); any other python-can interface gets
the bitrate as an argument.  Every failure becomes one :class:`TransportError` line.
"""

from __future__ import annotations

import json
import logging
import shutil
import subprocess
from collections.abc import Sequence
from typing import Any

import can

from hilbench.errors import TransportError
from hilbench.transport.config import BusConfig

__all__ = ["open_bus", "socketcan_bitrate", "check_socketcan_bitrate", "frame_filters"]

log = logging.getLogger(__name__)


def frame_filters(frame_ids: Sequence[int]) -> list[dict[str, Any]]:
    """python-can filters that pass exactly these 11-bit IDs (kernel-side on SocketCAN)."""
    return [{"can_id": i, "can_mask": 0x7FF, "extended": False} for i in sorted(set(frame_ids))]


def socketcan_bitrate(ip_json: str) -> int | None:
    """Bitrate from ``ip -details -json link show DEV`` output (None: vcan/no CAN timing)."""
    try:
        links = json.loads(ip_json)
        info = links[0].get("linkinfo", {})
        if info.get("info_kind") != "can":
            return None
        return int(info["info_data"]["bittiming"]["bitrate"])
    except (ValueError, KeyError, IndexError, TypeError):
        return None


def check_socketcan_bitrate(channel: str, bitrate: int) -> None:
    """Compare a real CAN device's bitrate with the config (vcan has none: nothing to do)."""
    ip = shutil.which("ip")
    if ip is None:
        log.warning("cannot verify the bitrate of %s: the 'ip' tool is missing", channel)
        return
    out = subprocess.run(
        [ip, "-details", "-json", "link", "show", channel], capture_output=True, text=True, timeout=5, check=False
    )
    if out.returncode != 0:
        return  # the open below reports the missing device
    actual = socketcan_bitrate(out.stdout)
    if actual is not None and actual != bitrate:
        raise TransportError(
            f"{channel}: bitrate mismatch: the device runs at {actual} bit/s, bus.bitrate is {bitrate} "
            f"(set it with: ip link set {channel} down; ip link set {channel} type can bitrate {bitrate}; "
            f"ip link set {channel} up)"
        )


def open_bus(
    cfg: BusConfig, *, receive_own_messages: bool = False, can_filters: list[dict[str, Any]] | None = None
) -> can.BusABC:
    """Open the configured bus.

    :raises TransportError: channel cannot be opened, unknown interface, bitrate mismatch.
    """
    kwargs: dict[str, Any] = {
        "interface": cfg.interface,
        "channel": cfg.channel,
        "ignore_config": True,
        "receive_own_messages": receive_own_messages,
    }
    if can_filters is not None:
        kwargs["can_filters"] = can_filters
    if cfg.interface == "socketcan":
        check_socketcan_bitrate(cfg.channel, cfg.bitrate)
    elif cfg.interface != "virtual":
        kwargs["bitrate"] = cfg.bitrate
    try:
        return can.Bus(**kwargs)
    except Exception as e:  # backends raise CanError, OSError, ImportError, even NameError
        reason = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise TransportError(
            f"cannot open CAN channel {cfg.channel!r} with interface {cfg.interface!r}: {reason}"
        ) from e
