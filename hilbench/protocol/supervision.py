"""Per-BCU supervision of received messages → alarm with BCU, message, reason and kind.

**Timeout, aged against the PC's own schedule** (issue 12 item 7).  A supervised message
is in fault when it has had no usable frame (right DLC, CRC, counter continuity, not
rejected by its validator such as the cycle-echo check) for ``limit`` = N of its cycle
times (``bus.freshness_cycles``, default ``stale_after_cycles``), counted in PC cycles
*in which the PC was on time*: a BCU answers the PC's ``PC_TrainCmd``, so a frame that
is missing after a PC cycle that started late (or overran) is the PC's overrun, not the
BCU's fault.  Such a miss is counted and reported (kind ``pc_overrun``:
:attr:`Supervisor.overrun_events`) and does not age the message: the message's age
counts only the time between checks in which the PC was on time, so a BCU timeout
needs the BCU silent for ``limit`` across PC cycles that were on time.  As a
backstop a message older than ``backstop_factor`` × its limit alarms whatever the PC's
timing.  In lock-step (the PC is always on time) an alarm is raised at the first check
at least ``limit`` after the last usable frame — 3 cycles with the defaults.

The alarm's reason is the last reason a frame was refused (``CRC error``, ``counter
frozen``, ``counter skipped``, ``wrong DLC``, ``delayed ...``) or ``timeout`` when nothing
arrived.

**Two senders on one ID** (item 8): a message that arrives markedly more often than its
cycle time allows (more than expected + max(2, expected/2) frames over the last
``window`` PC cycles) *and* shows counter anomalies (repeated or out-of-sequence
counters) has a second sender: alarm ``two senders on BCU3_Status``.  A frame with an ID
the PC itself sends (:meth:`Supervisor.foreign`) is a second sender on the PC's ID.

Each node alarms once; its messages stay supervised for the statistics.  Supervision
starts when :meth:`Supervisor.arm` is called (start of the loop).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

from hilbench.errors import DbcError
from hilbench.protocol.codec import RxFrame

__all__ = ["Alarm", "Supervisor", "KINDS"]

KINDS = ("timeout", "e2e", "two_senders", "foreign_sender", "bus_load", "babbling", "pc_overrun")
_ANOMALIES = ("counter frozen", "counter skipped")
_FROZEN, _SKIPPED = _ANOMALIES
MAX_EVENTS = 1000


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
    kind: str = "timeout"
    """timeout (nothing usable: silent, or refused frames: ``reason``), two_senders, foreign_sender."""
    age_s: float | None = None
    """Age of the message's data at detection (None: never received)."""
    lateness_s: float = 0.0
    """The PC loop's lateness in the cycle of detection."""

    def text(self) -> str:
        return f"{self.node}: {self.message}: {self.reason} (t = {self.t_s:.3f} s, cycle {self.cycle})"

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


class _Watch:
    __slots__ = (
        "node",
        "rx",
        "expected",
        "usable",
        "frames",
        "anomalies",
        "silent_ns",
        "last_check_ns",
        "hist_frames",
        "hist_anomalies",
    )

    def __init__(self, node: str, rx: RxFrame, cycle_ns: int, window: int) -> None:
        if rx.freshness is None:
            raise DbcError(f"{node}: {rx.info.name}: supervised but without a cycle time (no freshness limit)")
        self.node = node
        self.rx = rx
        self.expected = window * cycle_ns / (rx.info.cycle_s * 1e9)
        self.usable = 0
        self.frames = 0
        self.anomalies = 0
        self.silent_ns = 0
        self.last_check_ns = -1
        self.hist_frames: deque[int] = deque(maxlen=window)
        self.hist_anomalies: deque[int] = deque(maxlen=window)


class Supervisor:
    """Watches the messages of each node; :meth:`check` once per PC cycle."""

    def __init__(
        self,
        watched: Mapping[str, Sequence[RxFrame]],
        *,
        cycle_ns: int = 10_000_000,
        window: int = 4,
        backstop_factor: float = 10.0,
    ) -> None:
        for node, frames in watched.items():
            for rx in frames:
                if rx.freshness is None:
                    raise ValueError(f"{node}: {rx.info.name}: event messages cannot be supervised by cycle time")
        self.watched = {node: tuple(frames) for node, frames in watched.items()}
        self.cycle_ns = cycle_ns
        self.window = window
        self.backstop_factor = backstop_factor
        self._watch = {node: [_Watch(node, rx, cycle_ns, window) for rx in frames] for node, frames in watched.items()}
        self.armed_ns = -1
        self.t0_ns = 0
        self.failed: dict[str, Alarm] = {}
        self.alarms: list[Alarm] = []
        self.overrun_misses = 0
        """Supervised frames missing after a late PC cycle (the PC's overrun, not a node fault)."""
        self.overrun_events: list[dict[str, Any]] = []
        """The first MAX_EVENTS of them: cycle, message, age_s, lateness_s, kind."""
        self._foreign: dict[str, int] = {}

    def arm(self, now_ns: int, t0_ns: int | None = None) -> None:
        """Start supervision at ``now_ns`` (``t0_ns``: session time origin for reports)."""
        self.armed_ns = now_ns
        self.t0_ns = now_ns if t0_ns is None else t0_ns

    def limits(self) -> dict[str, float]:
        """Freshness limit (s) per supervised message."""
        return {
            rx.info.name: rx.freshness.limit_ns / 1e9  # type: ignore[union-attr]
            for frames in self.watched.values()
            for rx in frames
        }

    def foreign(self, message: str) -> None:
        """A frame with an ID the PC sends arrived from another node."""
        self._foreign[message] = self._foreign.get(message, 0) + 1

    def _alarm(
        self,
        node: str,
        rx: RxFrame | None,
        message: str,
        reason: str,
        kind: str,
        now_ns: int,
        cycle: int,
        lateness_ns: int,
    ) -> Alarm:
        last = None if rx is None or rx.last_valid_ns < 0 else (rx.last_valid_ns - self.t0_ns) / 1e9
        age = None if rx is None or rx.last_valid_ns < 0 else (now_ns - rx.last_valid_ns) / 1e9
        return Alarm(
            node=node,
            message=message,
            reason=reason,
            t_s=(now_ns - self.t0_ns) / 1e9,
            cycle=cycle,
            last_valid_t_s=last,
            kind=kind,
            age_s=age,
            lateness_s=lateness_ns / 1e9,
        )

    def check(self, now_ns: int, cycle: int, *, on_time: bool = True, lateness_ns: int = 0) -> list[Alarm]:
        """New alarms at ``now_ns`` (each node at most once).

        ``on_time``: the PC's previous and current cycle started on time (lock-step: always).
        """
        if self.armed_ns < 0:
            return []
        new: list[Alarm] = []
        for message, n in self._foreign.items():
            if "PC" not in self.failed and n > 0:
                a = self._alarm(
                    "PC",
                    None,
                    message,
                    f"two senders on {message} (another node sends the PC's ID)",
                    "foreign_sender",
                    now_ns,
                    cycle,
                    lateness_ns,
                )
                self.failed["PC"] = a
                new.append(a)
        for node, watches in self._watch.items():
            for w in watches:
                rx = w.rx
                got_usable = rx.usable - w.usable
                got_frames = rx.frames - w.frames
                faults = rx.faults
                anomalies = faults.get(_FROZEN, 0) + faults.get(_SKIPPED, 0)  # the _ANOMALIES counts
                w.hist_frames.append(got_frames)
                w.hist_anomalies.append(anomalies - w.anomalies)
                w.usable, w.frames, w.anomalies = rx.usable, rx.frames, anomalies
                ref = max(rx.last_valid_ns, self.armed_ns)
                age_ns = now_ns - ref
                since = now_ns - (w.last_check_ns if w.last_check_ns >= 0 else self.armed_ns)
                w.last_check_ns = now_ns
                if got_usable:
                    w.silent_ns = age_ns
                elif on_time:
                    w.silent_ns += since
                elif age_ns >= rx.info.cycle_s * 1e9:  # a frame was due: the PC's overrun
                    self.overrun_misses += 1
                    if len(self.overrun_events) < MAX_EVENTS:
                        self.overrun_events.append(
                            {
                                "cycle": cycle,
                                "message": rx.info.name,
                                "age_s": age_ns / 1e9,
                                "lateness_s": lateness_ns / 1e9,
                                "kind": "pc_overrun",
                            }
                        )
                if node in self.failed:
                    continue
                alarm = None
                limit_ns = rx.freshness.limit_ns  # type: ignore[union-attr]
                if (
                    len(w.hist_frames) == self.window
                    and sum(w.hist_anomalies) > 0
                    and sum(w.hist_frames) > w.expected + max(2.0, w.expected / 2)
                ):
                    # before the timeout: interleaved sequences also make the frames unusable
                    alarm = self._alarm(
                        node,
                        rx,
                        rx.info.name,
                        f"two senders on {rx.info.name}",
                        "two_senders",
                        now_ns,
                        cycle,
                        lateness_ns,
                    )
                elif w.silent_ns >= limit_ns or age_ns >= self.backstop_factor * limit_ns:
                    reason = rx.last_fault or "timeout"
                    alarm = self._alarm(
                        node,
                        rx,
                        rx.info.name,
                        reason,
                        "timeout" if reason == "timeout" else "e2e",
                        now_ns,
                        cycle,
                        lateness_ns,
                    )
                if alarm is not None:
                    self.failed[node] = alarm
                    new.append(alarm)
        self.alarms.extend(new)
        return new

    def external(
        self, node: str, message: str, reason: str, kind: str, now_ns: int, cycle: int, lateness_ns: int = 0
    ) -> Alarm | None:
        """An alarm found outside the per-message checks (bus load, babbling node); once per node."""
        if node in self.failed or self.armed_ns < 0:
            return None
        a = self._alarm(node, None, message, reason, kind, now_ns, cycle, lateness_ns)
        self.failed[node] = a
        self.alarms.append(a)
        return a

    def ok(self, node: str) -> bool:
        return node not in self.failed
