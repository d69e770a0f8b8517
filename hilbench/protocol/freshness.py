"""Per-message freshness: data is stale after N of the message's cycle times.

Times are integer ns on the session clock (monotonic in real time, virtual in
lock-step).  ``last_ns < 0`` means "never received".
"""

from __future__ import annotations

__all__ = ["Freshness"]


class Freshness:
    """Staleness limit of one message: ``stale_after_cycles × cycle time``."""

    __slots__ = ("limit_ns",)

    def __init__(self, cycle_s: float, stale_after_cycles: int) -> None:
        if cycle_s <= 0:
            raise ValueError(f"cycle_s: expected > 0 s for a supervised message, got {cycle_s}")
        if stale_after_cycles < 1:
            raise ValueError(f"stale_after_cycles: expected >= 1, got {stale_after_cycles}")
        self.limit_ns = round(cycle_s * stale_after_cycles * 1e9)

    def is_fresh(self, last_ns: int, now_ns: int) -> bool:
        """True while ``now - last`` is below the limit (and something was received)."""
        return last_ns >= 0 and now_ns - last_ns < self.limit_ns

    def is_stale(self, last_ns: int, now_ns: int) -> bool:
        return not self.is_fresh(last_ns, now_ns)
