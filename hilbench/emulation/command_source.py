"""Which ``PC_TrainCmd`` frames may trigger a BCU cycle, and when the command source conflicts.

The cycle/sync frame is the BCU's clock in the emulators: one usable frame, one
controller cycle.  Two kinds of frame must not step a BCU (issue 12 item 8):

* **garbage**: a bad CRC, a wrong DLC or an undecodable frame on the sync ID (one
  garbage frame per cycle used to step every BCU an extra time);
* **out of sequence**: a CRC-valid frame whose alive counter continues neither the
  sequence the BCU follows (the last frame that stepped it, +1 .. +max_delta: up to
  max_delta − 1 lost frames) nor the frame received just before it.

An out-of-sequence frame is an *anomaly*.  A second node sending valid ``PC_TrainCmd``
frames (its own counter sequence interleaved with the PC's) produces one anomaly
per frame; ``limit`` anomalies within the last ``window`` sync frames mean a
**conflicting command source**: the BCU latches its own safe reaction (emergency,
ignoring every command, :class:`~hilbench.emulation.node.EmulatedBcu`).  A PC that
restarts its counter (a new session on the same emulators) costs one anomaly: the
second frame of the new sequence continues the frame before it, and the BCU follows
the new sequence.
"""

from __future__ import annotations

from collections import deque

__all__ = ["CommandSource", "GARBAGE"]

GARBAGE = frozenset({"CRC error", "wrong DLC", "undecodable"})
_MOD = 16


class CommandSource:
    __slots__ = ("max_delta", "limit", "stepped", "previous", "recent", "anomalies", "conflict", "ignored")

    def __init__(self, max_delta: int = 1, *, window: int = 16, limit: int = 2) -> None:
        self.max_delta = max_delta
        self.limit = limit
        self.stepped = -1
        self.previous = -1
        self.recent: deque[bool] = deque(maxlen=window)
        self.anomalies = 0
        self.conflict = False
        self.ignored = 0

    def _follows(self, last: int, counter: int) -> bool:
        return last >= 0 and 1 <= (counter - last) % _MOD <= self.max_delta

    def admit(self, counter: int) -> bool:
        """A CRC-valid sync frame with alive counter ``counter``: True = step the BCU."""
        ok = self.stepped < 0 or self._follows(self.stepped, counter) or self._follows(self.previous, counter)
        self.previous = counter
        self.recent.append(not ok)
        if ok:
            self.stepped = counter
            return True
        self.anomalies += 1
        self.ignored += 1
        if sum(self.recent) >= self.limit:
            self.conflict = True
        return False

    def garbage(self) -> None:
        """A garbage frame on the sync ID: never a trigger, not an anomaly of the sequence."""
        self.ignored += 1
