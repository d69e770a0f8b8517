"""Bus load and babbling-node supervision (issue 12 item 10).

Every ``window_s`` the monitor compares what crossed the bus in that window with the
configured limits:

* **bus load**: Σ frame bits / (window × bitrate), a frame counted as
  1.2 × (47 + 8·DLC) bits (CAN 2.0A with the average stuffing of
  :mod:`hilbench.protocol.busload`'s worst case bound at 1.2);
* **unknown-ID rate**: frames per second with IDs outside the session's DBC.

Counts come from the frames the PC receives and sends (:meth:`BusMonitor.note`).  On
SocketCAN the PC's socket has kernel-side filters on the session's IDs, so a babbling
node never reaches Python; the frames the filter dropped are taken from the kernel's
interface counters (``/sys/class/net/CH/statistics/rx_packets``, ``rx_bytes``: on vcan
and CAN drivers every frame on the interface, the PC's own sends included) minus the
frames the PC noted, as a running balance whose rise is counted as unknown (a known frame
counted by the kernel but not yet drained by the PC makes it rise at most once: the base
is its high-water mark).  In real time the caller reads the counters with
:meth:`BusMonitor.sample` *before* it drains its socket, so every known frame the
kernel counted is also noted by the time of :meth:`BusMonitor.check`.

The window's length is the longer of its wall time and its scheduled time (the PC's
cycle deadlines it covers): a PC catching up after a stall sends several cycles' frames
back to back, which is not a bus overload (on a real bus the controller queues them).
No clock here: the caller passes its times.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["BusMonitor", "frame_bits", "SYSFS_NET"]

SYSFS_NET = Path("/sys/class/net")
_BITS_PER_FRAME = 1.2 * 47
_BITS_PER_BYTE = 1.2 * 8


def frame_bits(dlc: int) -> float:
    return _BITS_PER_FRAME + _BITS_PER_BYTE * dlc


class BusMonitor:
    __slots__ = (
        "bitrate",
        "max_load",
        "max_unknown_per_s",
        "window_ns",
        "_t0",
        "_s0",
        "_bits",
        "_unknown",
        "_frames",
        "_bytes",
        "_sys",
        "_sampled",
        "_hidden",
        "peak_load",
        "peak_unknown_per_s",
        "kernel_unknown_frames",
    )

    def __init__(
        self,
        *,
        bitrate: int,
        max_load: float,
        max_unknown_per_s: float,
        window_s: float,
        sysfs_channel: str | None = None,
        sysfs_root: Path = SYSFS_NET,
    ) -> None:
        self.bitrate = bitrate
        self.max_load = max_load
        self.max_unknown_per_s = max_unknown_per_s
        self.window_ns = round(window_s * 1e9)
        self._t0 = -1
        self._s0 = -1
        self._bits = 0.0
        self._unknown = 0
        self._frames = 0
        """Frames noted since the start (cumulative: the balance against the kernel's counters)."""
        self._bytes = 0
        self._sys = sysfs_root / sysfs_channel / "statistics" if sysfs_channel else None
        self._sampled: tuple[int, int] | None = None
        self._hidden: tuple[int, int] | None = None
        """(frames, bytes) the kernel counted beyond the noted ones: high-water mark at window ends."""
        self.peak_load = 0.0
        self.peak_unknown_per_s = 0.0
        self.kernel_unknown_frames = 0
        """Frames the kernel counted on the interface that never reached the PC's socket."""

    def _read_sys(self) -> tuple[int, int] | None:
        if self._sys is None:
            return None
        try:
            return (int((self._sys / "rx_packets").read_text()), int((self._sys / "rx_bytes").read_text()))
        except (OSError, ValueError):
            self._sys = None
            return None

    def note(self, dlc: int, known: bool) -> None:
        """One frame the PC received or sent."""
        self._bits += frame_bits(dlc)
        self._frames += 1
        self._bytes += dlc
        if not known:
            self._unknown += 1

    def sample(self, now_ns: int | None = None, scheduled_ns: int | None = None) -> None:
        """Read the kernel's interface counters now (before the PC drains its socket); with the
        cycle's times, only where :meth:`check` will then close a window (two file reads per
        window, not per cycle)."""
        if self._sys is None:
            return
        if now_ns is not None and self._t0 >= 0:
            sched = now_ns if scheduled_ns is None else scheduled_ns
            if max(now_ns - self._t0, sched - self._s0) < self.window_ns:
                return
        self._sampled = self._read_sys()

    def _kernel_hidden(self) -> tuple[int, int] | None:
        """(frames, bytes) on the interface minus those noted: the kernel filter's drops."""
        sys1, self._sampled = (self._sampled if self._sampled is not None else self._read_sys()), None
        if sys1 is None:
            return None
        return sys1[0] - self._frames, sys1[1] - self._bytes

    def check(self, now_ns: int, scheduled_ns: int | None = None) -> str | None:
        """At the end of a window: the reason of an alarm (bus load / unknown-ID rate) or None.

        ``scheduled_ns``: the deadline of the PC cycle that ``now_ns`` belongs to (real time;
        None: ``now_ns``)."""
        sched = now_ns if scheduled_ns is None else scheduled_ns
        if self._t0 < 0:
            self._t0, self._s0 = now_ns, sched
            self._hidden = self._kernel_hidden()
            self._bits, self._unknown = 0.0, 0
            return None
        span = max(now_ns - self._t0, sched - self._s0)
        if span < self.window_ns:
            self._sampled = None
            return None
        bits, unknown = self._bits, float(self._unknown)
        hidden = self._kernel_hidden()
        if hidden is not None and self._hidden is not None:
            frames = max(0, hidden[0] - self._hidden[0])
            if frames:
                nbytes = max(0, hidden[1] - self._hidden[1])
                bits += frames * _BITS_PER_FRAME + nbytes * _BITS_PER_BYTE
                unknown += frames
                self.kernel_unknown_frames += frames
            # the high-water mark is the base of the next window: a known frame in flight now
            # (counted by the kernel, drained by the PC later) is counted at most once, ever
            hidden = (max(hidden[0], self._hidden[0]), max(hidden[1], self._hidden[1]))
        self._t0, self._s0, self._hidden = now_ns, sched, hidden
        self._bits, self._unknown = 0.0, 0
        load = bits / (span * 1e-9 * self.bitrate)
        rate = unknown / (span * 1e-9)
        self.peak_load = max(self.peak_load, load)
        self.peak_unknown_per_s = max(self.peak_unknown_per_s, rate)
        if load > self.max_load:
            return f"bus load {load * 100:.0f} % above the limit {self.max_load * 100:.0f} %"
        if rate > self.max_unknown_per_s:
            return f"unknown-ID rate {rate:.0f} frames/s above the limit {self.max_unknown_per_s:g}/s (babbling node?)"
        return None
