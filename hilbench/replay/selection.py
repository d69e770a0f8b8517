"""Which frames of a trace take part: time window, channels, ID rules, excluded IDs.

ID rules (``--id``/``--exclude-id``, several comma-separated or repeated):
``0x123`` one ID, ``0x100-0x1FF`` an inclusive range, ``0x100/0x700`` value/mask
(matches when ``id & mask == value & mask``); decimal numbers work too.  Rules
match the numeric arbitration ID of 11- and 29-bit frames alike.  Times are
seconds from the first frame of the file.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from itertools import chain

from hilbench.transport.frames import Frame


@dataclass(frozen=True, slots=True)
class IdRule:
    """``low <= id <= high`` and ``id & mask == value``."""

    low: int = 0
    high: int = 0x1FFFFFFF
    mask: int = 0
    value: int = 0
    text: str = ""

    def matches(self, arbitration_id: int) -> bool:
        return self.low <= arbitration_id <= self.high and arbitration_id & self.mask == self.value


def parse_id_rules(text: str) -> tuple[IdRule, ...]:
    """Parse ``"0x100-0x1FF,0x7E0/0x7F0,42"``; raises ValueError with the bad item."""
    rules: list[IdRule] = []
    for item in (part.strip() for part in text.split(",")):
        if not item:
            continue
        try:
            if "/" in item:
                value_text, mask_text = item.split("/", 1)
                mask = int(mask_text, 0)
                rules.append(IdRule(mask=mask, value=int(value_text, 0) & mask, text=item))
            elif "-" in item[1:]:
                low_text, high_text = item.split("-", 1)
                low, high = int(low_text, 0), int(high_text, 0)
                if high < low:
                    raise ValueError
                rules.append(IdRule(low=low, high=high, text=item))
            else:
                ident = int(item, 0)
                rules.append(IdRule(low=ident, high=ident, text=item))
        except ValueError:
            raise ValueError(f"bad ID rule {item!r} (expected 0x123, 0x100-0x1FF or 0x100/0x700)") from None
    return tuple(rules)


@dataclass(slots=True)
class SelectionCounts:
    """What the selection let through or removed (filled while streaming)."""

    seen: int = 0
    outside_time: int = 0
    other_channel: int = 0
    id_filtered: int = 0
    excluded_id: int = 0

    @property
    def removed(self) -> int:
        return self.outside_time + self.other_channel + self.id_filtered + self.excluded_id


@dataclass(frozen=True, slots=True, kw_only=True)
class Selection:
    start_s: float = 0.0
    stop_s: float | None = None
    #: channel names as ``str(channel)`` of the reader; empty = all
    channels: frozenset[str] = frozenset()
    include: tuple[IdRule, ...] = ()
    exclude: tuple[IdRule, ...] = ()
    #: exact (arbitration id, is extended) pairs, e.g. the frames a DBC node sends
    exclude_ids: frozenset[tuple[int, bool]] = field(default_factory=frozenset)

    def __post_init__(self) -> None:
        if self.start_s < 0:
            raise ValueError(f"start_s: must be >= 0, got {self.start_s}")
        if self.stop_s is not None and self.stop_s < self.start_s:
            raise ValueError(f"stop_s: must be >= start_s ({self.start_s}), got {self.stop_s}")

    @property
    def trivial(self) -> bool:
        return (
            self.start_s == 0.0
            and self.stop_s is None
            and not (self.channels or self.include or self.exclude or self.exclude_ids)
        )

    def apply(self, frames: Iterable[Frame], t_first_s: float, counts: SelectionCounts) -> Iterator[Frame]:
        """The selected frames; stops reading once past ``stop_s``."""
        t_start = t_first_s + self.start_s
        t_stop = None if self.stop_s is None else t_first_s + self.stop_s
        channels, include, exclude, exclude_ids = (
            self.channels,
            self.include,
            self.exclude,
            self.exclude_ids,
        )
        for frame in frames:
            counts.seen += 1
            t = frame.t_s
            if t < t_start:
                counts.outside_time += 1
                continue
            if t_stop is not None and t > t_stop:
                counts.outside_time += 1
                return
            if channels and str(frame.channel) not in channels:
                counts.other_channel += 1
                continue
            aid = frame.arbitration_id
            if (include and not any(r.matches(aid) for r in include)) or any(r.matches(aid) for r in exclude):
                counts.id_filtered += 1
                continue
            if exclude_ids and (aid, frame.is_extended_id) in exclude_ids:
                counts.excluded_id += 1
                continue
            yield frame


def select(
    frames: Iterator[Frame], selection: Selection | None, counts: SelectionCounts
) -> tuple[float | None, Iterator[Frame]]:
    """(time of the file's first frame or None if empty, the selected frames)."""
    first = next(frames, None)
    if first is None:
        return None, iter(())
    frames = chain((first,), frames)
    if selection is None or selection.trivial:
        return first[0], frames
    return first[0], selection.apply(frames, first[0], counts)
