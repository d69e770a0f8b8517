"""A production-size DBC and a trace for it, generated deterministically (benchmarks and tests).

:func:`big_dbc` writes 250 messages with 2,000+ signals (half big-endian, signed and scaled
signals, value tables); :func:`big_trace_frames` yields frames for it.  Here, not in the
benchmarks, because cantools is owned by protocol and replay.
"""

from __future__ import annotations

import random
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from hilbench.transport.frames import Frame

__all__ = ["N_MESSAGES", "big_dbc", "big_trace_frames"]

N_MESSAGES = 250


def big_dbc(path: Path, n_messages: int = N_MESSAGES, seed: int = 2000) -> int:
    """Write a deterministic production-size DBC; returns its number of signals.

    Every message has 8 bytes filled with signals of 1-16 bits; even messages little-endian,
    odd ones big-endian; a third of the signals signed, half scaled (0.1/0.5/0.01, offsets),
    every fourth with a value table.
    """
    from cantools.database.can import Database, Message, Signal
    from cantools.database.conversion import BaseConversion

    rng = random.Random(seed)
    messages = []
    n_signals = 0
    for i in range(n_messages):
        big = i % 2 == 1
        signals, pos, k = [], 0, 0
        while pos < 64:
            length = min(rng.choice((1, 2, 4, 8, 8, 12, 16)), 64 - pos)
            signed = length > 1 and rng.random() < 1 / 3
            scale, offset = rng.choice(((1, 0), (1, 0), (0.1, 0), (0.5, -40), (0.01, 0), (2, 100)))
            choices: Any = (
                {v: f"STATE_{v}" for v in range(min(4, 1 << length))}
                if k % 4 == 3 and not signed and scale == 1 and offset == 0
                else None
            )
            # big-endian: the MSB's network bit is `pos` (byte pos // 8, bit 7 - pos % 8)
            start = 8 * (pos // 8) + 7 - pos % 8 if big else pos
            signals.append(
                Signal(
                    f"S{i}_{k}",
                    start=start,
                    length=length,
                    byte_order="big_endian" if big else "little_endian",
                    is_signed=signed,
                    conversion=BaseConversion.factory(scale=scale, offset=offset, choices=choices, is_float=False),
                )
            )
            pos += length
            k += 1
        n_signals += len(signals)
        messages.append(
            Message(
                frame_id=0x100 + i,
                name=f"M{i:03d}",
                length=8,
                signals=signals,
                cycle_time=rng.choice((10, 20, 50, 100)),
            )
        )
    db = Database(messages=messages)
    db.refresh()
    path.write_text(db.as_dbc_string())
    return n_signals


def big_trace_frames(n_frames: int, n_messages: int = N_MESSAGES, seed: int = 1) -> Iterator[Frame]:
    """``n_frames`` frames (round robin over the messages, 100 µs apart, random payloads)."""
    from hilbench.transport.frames import FLAG_RX

    rng = random.Random(seed)
    pool = [rng.randbytes(8) for _ in range(997)]
    for i in range(n_frames):
        yield tuple.__new__(
            Frame, (1.7e9 + i * 1e-4, 0x100 + i % n_messages, False, FLAG_RX, pool[i % 997], 8, "can0", 0)
        )
