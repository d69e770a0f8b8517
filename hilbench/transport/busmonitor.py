"""Bus load and babbling-node supervision (issue 12 item 10).

Every ``window_cycles`` PC cycles the monitor compares what crossed the bus in that
window with the configured limits:

* **bus load**: Σ frame bits / (window × bitrate), a frame counted as
  1.2 × (47 + 8·DLC) bits (CAN 2.0A with the average stuffing of
  :mod:`hilbench.protocol.busload`'s worst case bound at 1.2);
* **unknown-ID rate**: frames per second with IDs outside the session's DBC.

Counts come from the frames the PC receives and sends (``note_rx``/``note_tx``).  On
SocketCAN the PC's socket has kernel-side filters on the session's IDs, so a
babbling node never reaches Python; the frames the filter dropped are taken from
the kernel's interface counters (``/sys/class/net/CH/statistics/rx_packets``,
``rx_bytes``) — all frames seen on the interface minus those the PC's socket
received — and counted as unknown.  No clock here: the caller passes its time.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["BusMonitor", "frame_bits"]


def frame_bits(dlc: int) -> float:
    return 1.2 * (47 + 8 * dlc)


class BusMonitor:
    __slots__ = (
        "bitrate",
        "max_load",
        "max_unknown_per_s",
        "window_ns",
        "_t0",
        "_bits",
        "_unknown",
        "_frames",
        "_sys",
        "_sys0",
        "peak_load",
        "peak_unknown_per_s",
    )

    def __init__(
        self,
        *,
        bitrate: int,
        max_load: float,
        max_unknown_per_s: float,
        window_s: float,
        sysfs_channel: str | None = None,
    ) -> None:
        self.bitrate = bitrate
        self.max_load = max_load
        self.max_unknown_per_s = max_unknown_per_s
        self.window_ns = round(window_s * 1e9)
        self._t0 = -1
        self._bits = 0.0
        self._unknown = 0
        self._frames = 0
        self._sys = Path("/sys/class/net") / sysfs_channel / "statistics" if sysfs_channel else None
        self._sys0: tuple[int, int] | None = None
        self.peak_load = 0.0
        self.peak_unknown_per_s = 0.0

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
        if not known:
            self._unknown += 1

    def check(self, now_ns: int) -> str | None:
        """At the end of a window: the reason of an alarm (bus load / unknown-ID rate) or None."""
        if self._t0 < 0:
            self._t0 = now_ns
            self._sys0 = self._read_sys()
            return None
        span = now_ns - self._t0
        if span < self.window_ns:
            return None
        bits, unknown = self._bits, float(self._unknown)
        sys1 = self._read_sys()
        if sys1 is not None and self._sys0 is not None:
            packets, nbytes = sys1[0] - self._sys0[0], sys1[1] - self._sys0[1]
            hidden = max(0, packets - self._frames)  # dropped by the kernel filter: not the session's IDs
            if hidden:
                mean_dlc = max(0.0, (nbytes - 0.0) / packets) if packets else 0.0
                bits += hidden * frame_bits(round(mean_dlc))
                unknown += hidden
        self._t0, self._sys0 = now_ns, sys1
        self._bits, self._unknown, self._frames = 0.0, 0, 0
        load = bits / (span * 1e-9 * self.bitrate)
        rate = unknown / (span * 1e-9)
        self.peak_load = max(self.peak_load, load)
        self.peak_unknown_per_s = max(self.peak_unknown_per_s, rate)
        if load > self.max_load:
            return f"bus load {load * 100:.0f} % above the limit {self.max_load * 100:.0f} %"
        if rate > self.max_unknown_per_s:
            return f"unknown-ID rate {rate:.0f} frames/s above the limit {self.max_unknown_per_s:g}/s (babbling node?)"
        return None
