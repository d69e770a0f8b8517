"""Constant-memory lateness histogram with percentiles (for hour-long replays).

Bins are 1 µs wide below 1 ms, 10 µs below 10 ms, 100 µs below 100 ms, 1 ms
below 1 s and 10 ms up to 10 s (~4 600 bins); anything later goes into the last
bin and the exact maximum is kept separately.  A percentile is reported as the
upper edge of its bin, i.e. never optimistic by more than one bin width.
"""

from __future__ import annotations

from dataclasses import dataclass, field

# (upper limit of the decade in ns, bin width in ns)
_DECADES: tuple[tuple[int, int], ...] = (
    (1_000_000, 1_000),
    (10_000_000, 10_000),
    (100_000_000, 100_000),
    (1_000_000_000, 1_000_000),
    (10_000_000_000, 10_000_000),
)


def _layout() -> tuple[list[int], list[int]]:
    """(first bin index of each decade, lower edge ns of each decade)."""
    starts, lows = [], []
    index, low = 0, 0
    for high, width in _DECADES:
        starts.append(index)
        lows.append(low)
        index += (high - low) // width
        low = high
    return starts, lows


_STARTS, _LOWS = _layout()
N_BINS = _STARTS[-1] + (_DECADES[-1][0] - _LOWS[-1]) // _DECADES[-1][1] + 1


def bin_of(late_ns: int) -> int:
    if late_ns < 0:
        return 0
    for (high, width), start, low in zip(_DECADES, _STARTS, _LOWS, strict=True):
        if late_ns < high:
            return start + (late_ns - low) // width
    return N_BINS - 1


def upper_edge_ns(index: int) -> int:
    for d in range(len(_DECADES) - 1, -1, -1):
        if index >= _STARTS[d]:
            high, width = _DECADES[d]
            return min(_LOWS[d] + (index - _STARTS[d] + 1) * width, high)
    return 0  # pragma: no cover


@dataclass(slots=True)
class LatenessHistogram:
    counts: list[int] = field(default_factory=lambda: [0] * N_BINS)
    n: int = 0
    max_ns: int = 0

    def add(self, late_ns: int) -> None:
        self.counts[bin_of(late_ns)] += 1
        self.n += 1
        if late_ns > self.max_ns:
            self.max_ns = late_ns

    def percentile_ns(self, q: float) -> int:
        """Upper bin edge below which a fraction ``q`` (0..1) of the samples lie."""
        if self.n == 0:
            return 0
        rank = max(1, round(q * self.n))
        seen = 0
        for index, c in enumerate(self.counts):
            seen += c
            if seen >= rank:
                return min(upper_edge_ns(index), self.max_ns)
        return self.max_ns  # pragma: no cover


def format_ns(t_ns: int) -> str:
    if t_ns < 1_000_000:
        return f"{t_ns / 1e3:.0f} us"
    if t_ns < 1_000_000_000:
        return f"{t_ns / 1e6:.2f} ms"
    return f"{t_ns / 1e9:.3f} s"
