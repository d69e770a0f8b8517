"""Per-BCU supervision of received messages → alarm with BCU, message and reason.

A supervised message is in fault when it has had no usable frame (right DLC, CRC,
counter continuity, not rejected by its validator such as the cycle-echo check) for
``stale_after_cycles`` of its cycle times.  The alarm's reason is the last reason a
frame was refused (``CRC error``, ``counter frozen``, ``counter skipped``,
``wrong DLC``, ``delayed ...``) or ``timeout`` when nothing arrived.  With the
default 3 cycles an alarm is raised at most 3 cycle times after the last usable
frame.  Each node alarms once; its messages stay supervised for the statistics.

Supervision starts when :meth:`Supervisor.arm` is called (start of the loop), so a
node has ``stale_after_cycles`` cycle times to send its first frame.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

from hilbench.protocol.codec import RxFrame

__all__ = ["Alarm", "Supervisor"]


@dataclass(frozen=True, slots=True)
class Alarm:
    node: str
    message: str
    reason: str
    t_s: float
    """Session time of detection."""
    cycle: int
    last_valid_t_s: float | None
    """Session time of the message's last usable frame (None: never received)."""

    def text(self) -> str:
        return f"{self.node}: {self.message}: {self.reason} (t = {self.t_s:.3f} s, cycle {self.cycle})"

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


class Supervisor:
    """Watches the messages of each node; :meth:`check` once per cycle."""

    def __init__(self, watched: Mapping[str, Sequence[RxFrame]]) -> None:
        for node, frames in watched.items():
            for rx in frames:
                if rx.freshness is None:
                    raise ValueError(f"{node}: {rx.info.name}: event messages cannot be supervised by cycle time")
        self.watched = {node: tuple(frames) for node, frames in watched.items()}
        self.armed_ns = -1
        self.t0_ns = 0
        self.failed: dict[str, Alarm] = {}
        self.alarms: list[Alarm] = []

    def arm(self, now_ns: int, t0_ns: int | None = None) -> None:
        """Start supervision at ``now_ns`` (``t0_ns``: session time origin for reports)."""
        self.armed_ns = now_ns
        self.t0_ns = now_ns if t0_ns is None else t0_ns

    def check(self, now_ns: int, cycle: int) -> list[Alarm]:
        """New alarms at ``now_ns`` (each node at most once)."""
        if self.armed_ns < 0:
            return []
        new: list[Alarm] = []
        for node, frames in self.watched.items():
            if node in self.failed:
                continue
            for rx in frames:
                ref = max(rx.last_valid_ns, self.armed_ns)
                if now_ns - ref >= rx.freshness.limit_ns:  # type: ignore[union-attr]  # frames here are the supervised ones: freshness set
                    last = None if rx.last_valid_ns < 0 else (rx.last_valid_ns - self.t0_ns) / 1e9
                    alarm = Alarm(node=node, message=rx.info.name, reason=rx.last_fault or "timeout",
                                  t_s=(now_ns - self.t0_ns) / 1e9, cycle=cycle, last_valid_t_s=last)
                    self.failed[node] = alarm
                    new.append(alarm)
                    break
        self.alarms.extend(new)
        return new

    def ok(self, node: str) -> bool:
        return node not in self.failed
