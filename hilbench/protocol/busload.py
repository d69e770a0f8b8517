"""Classic-CAN bus load from frame lengths and cycle times.

Bits on the wire of one data frame with ``s`` data bytes (Davis, Burns, Bril, Lukkien,
"Controller Area Network (CAN) schedulability analysis: Refuted, revisited and
revised", Real-Time Systems 35, 2007, eq. 2):

* standard 11-bit ID: ``47 + 8s`` fixed bits (SOF, ID, RTR, IDE, r0, DLC, CRC-15,
  delimiters, ACK, EOF and the 3-bit interframe space) plus at most
  ``floor((34 + 8s - 1) / 4)`` stuff bits (34 + 8s bits from SOF to the CRC are
  subject to stuffing; the worst case inserts one bit per 4 after the first);
* extended 29-bit ID: ``67 + 8s`` fixed bits, stuffing over ``54 + 8s`` bits.

An 8-byte standard frame is therefore 135 bits worst case (111 without stuffing),
270 µs at 500 kbit/s.  Load = Σ bits / cycle time / bitrate.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

__all__ = ["frame_bits", "BusLoad", "bus_load"]


def frame_bits(dlc: int, *, extended: bool = False, worst_case_stuffing: bool = True) -> int:
    """Bits of one classic CAN data frame with ``dlc`` data bytes (incl. 3-bit IFS)."""
    if not 0 <= dlc <= 8:
        raise ValueError(f"dlc: expected 0..8 for classic CAN, got {dlc}")
    fixed, stuffable = (67, 54) if extended else (47, 34)
    bits = fixed + 8 * dlc
    if worst_case_stuffing:
        bits += (stuffable + 8 * dlc - 1) // 4
    return bits


@dataclass(frozen=True, slots=True, kw_only=True)
class BusLoad:
    bits_per_s: float
    """Worst-case bit rate needed by the frame set."""
    bits_per_s_no_stuffing: float
    bitrate: int
    frames_per_s: float

    @property
    def load(self) -> float:
        """Worst-case bus load as a fraction of the bitrate."""
        return self.bits_per_s / self.bitrate

    @property
    def load_no_stuffing(self) -> float:
        return self.bits_per_s_no_stuffing / self.bitrate


def bus_load(frames: Iterable[tuple[int, float, bool]], bitrate: int) -> BusLoad:
    """Load of periodic frames ``(dlc, cycle_time_s, extended)`` at ``bitrate`` bit/s."""
    if bitrate <= 0:
        raise ValueError(f"bitrate: expected > 0 bit/s, got {bitrate}")
    worst = nominal = fps = 0.0
    for dlc, cycle_s, extended in frames:
        if cycle_s <= 0:
            continue
        rate = 1.0 / cycle_s
        fps += rate
        worst += rate * frame_bits(dlc, extended=extended)
        nominal += rate * frame_bits(dlc, extended=extended, worst_case_stuffing=False)
    return BusLoad(bits_per_s=worst, bits_per_s_no_stuffing=nominal, bitrate=bitrate, frames_per_s=fps)
