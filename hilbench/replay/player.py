"""Play a trace onto a bus with its original timing, on absolute deadlines.

Frame ``i`` of loop ``k`` is due at ``start + (k * loop_period + t_i - t_0) / speed``
(integer ns on the clock), computed from the trace times each time, never by
adding gaps, so there is no cumulative drift however long the trace: a late
frame makes only itself late, and the following frames go out back to back
until the schedule is met again.  ``t_0`` is the first frame of the file plus
``start_s``.  The clock is :mod:`hilbench.runtime.clock` (absolute
``clock_nanosleep`` in real time; a virtual clock in tests).  Lateness (send
completion minus deadline) goes into a constant-memory histogram.

Error frames are not sent unless asked (as ``can_player``; most controllers
cannot transmit them).  Every frame that is sent is stamped with its send time
(seconds since replay start); a virtual bus opened with
``preserve_timestamps=True`` passes that stamp to receivers.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from itertools import count

import can

from hilbench.errors import ReplayError, TransportError
from hilbench.replay.badinput import BadInput
from hilbench.replay.lateness import LatenessHistogram
from hilbench.replay.selection import Selection, SelectionCounts, select
from hilbench.replay.traces import Trace
from hilbench.runtime.clock import Clock, MonotonicClock
from hilbench.transport.frames import FLAG_ERROR, FLAG_REMOTE, describe, to_message


@dataclass(slots=True)
class ReplayStats:
    sent: int = 0
    loops_done: int = 0
    error_frames_not_sent: int = 0
    lateness: LatenessHistogram = field(default_factory=LatenessHistogram)
    selection: SelectionCounts = field(default_factory=SelectionCounts)
    elapsed_s: float = 0.0
    #: with a DBC: per message name, frames sent shorter / longer than the DBC message (sent as
    #: they are; counted as ``replay --decode`` counts them)
    short: Counter[str] = field(default_factory=Counter)
    long: Counter[str] = field(default_factory=Counter)


@dataclass(frozen=True, slots=True, kw_only=True)
class ReplayOptions:
    speed: float = 1.0
    #: number of passes; 0 = until interrupted
    loops: int = 1
    #: pause between the last frame of a pass and the first of the next (trace seconds);
    #: None = the mean frame spacing of the pass
    loop_gap_s: float | None = None
    send_error_frames: bool = False

    def __post_init__(self) -> None:
        if not self.speed > 0:
            raise ValueError(f"speed: must be > 0, got {self.speed}")
        if self.loops < 0:
            raise ValueError(f"loops: must be >= 0 (0 = forever), got {self.loops}")
        if self.loop_gap_s is not None and self.loop_gap_s < 0:
            raise ValueError(f"loop_gap_s: must be >= 0, got {self.loop_gap_s}")


def replay_to_bus(
    trace: Trace,
    bus: can.BusABC,
    *,
    selection: Selection | None = None,
    options: ReplayOptions | None = None,
    clock: Clock | None = None,
    bad: BadInput | None = None,
    stats: ReplayStats | None = None,
    lengths: dict[tuple[int, bool], tuple[str, int]] | None = None,
) -> ReplayStats:
    """Send the selected frames of ``trace`` on ``bus`` on schedule; returns (and fills) ``stats``.

    ``lengths`` (``(frame id, extended) -> (message name, DBC length)``, from a DBC): data
    frames of another length are counted per message in ``stats.short``/``stats.long``.

    ``stats`` may be passed in so that a caller interrupted by Ctrl-C still has
    the figures so far.

    :raises ReplayError: bad input (strict mode), or nothing left to send.
    :raises TransportError: the bus refused a frame.
    """
    selection = selection or Selection()
    options = options or ReplayOptions()
    clock = clock or MonotonicClock()
    bad = bad or BadInput()
    stats = stats or ReplayStats()
    inv_speed = 1.0 / options.speed
    start_ns = clock.now_ns()
    origin_ns = start_ns
    t0 = 0.0
    period_s = 0.0
    passes = count() if options.loops == 0 else range(options.loops)
    try:
        for k in passes:
            first_t = last_t = None
            n = 0
            t_first, frames = select(trace.frames(bad), selection, stats.selection)
            if t_first is None:
                break
            t0 = t_first + selection.start_s
            for frame in frames:
                t = frame.t_s
                if first_t is None:
                    first_t = t
                last_t, n = t, n + 1
                if frame.flags & FLAG_ERROR and not options.send_error_frames:
                    stats.error_frames_not_sent += 1
                    continue
                deadline = origin_ns + round((t - t0) * inv_speed * 1e9)
                clock.sleep_until_ns(deadline)
                msg = to_message(frame, (clock.now_ns() - start_ns) / 1e9)
                try:
                    bus.send(msg)
                except can.CanError as e:
                    raise TransportError(
                        f"{trace.path}: {trace.where(frame.pos)}: sending {describe(frame)} failed: {e}"
                    ) from e
                stats.lateness.add(clock.now_ns() - deadline)
                stats.sent += 1
                if (
                    lengths is not None
                    and (known := lengths.get((frame.arbitration_id, frame.is_extended_id))) is not None
                    and len(frame.data) != known[1]
                    and not frame.flags & (FLAG_ERROR | FLAG_REMOTE)
                ):
                    (stats.short if len(frame.data) < known[1] else stats.long)[known[0]] += 1
            if first_t is None or last_t is None:
                break
            if k == 0:
                gap = options.loop_gap_s
                if gap is None:
                    gap = (last_t - first_t) / (n - 1) if n > 1 else 0.0
                period_s = (last_t - t0) + gap
            stats.loops_done += 1
            origin_ns = start_ns + round((k + 1) * period_s * inv_speed * 1e9)
    finally:
        stats.elapsed_s = (clock.now_ns() - start_ns) / 1e9
    if stats.sent == 0 and stats.error_frames_not_sent == 0:
        removed = stats.selection.removed
        why = f"all {removed} frames removed by the filters" if removed else "the trace has no frames"
        raise ReplayError(f"{trace.path}: nothing to send: {why}")
    return stats
