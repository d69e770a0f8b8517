"""A block of frames as numpy columns, for the decoder's per-block (not per-frame) work.

:class:`FrameBlock` holds time, ID, frame format, flags, data length and the first 8 data
bytes (zero-padded) of every frame of a block, and the frames themselves where a row needs
the per-frame path (unknown IDs, remote/error frames, other lengths, CAN FD).  It is built
from frame tuples (:meth:`FrameBlock.of`, any trace format) or directly by a bulk reader
(:func:`hilbench.replay.candump.candump_blocks`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hilbench.transport.frames import Frame


@dataclass(slots=True)
class FrameBlock:
    t: np.ndarray  # float64 seconds
    aid: np.ndarray  # int64 arbitration ID
    ext: np.ndarray  # bool: 29-bit ID
    flags: np.ndarray  # int64 FLAG_* bits
    length: np.ndarray  # int64 data bytes
    data: np.ndarray  # (n, 8) uint8: the first 8 data bytes, zero-padded
    tuples: list[Frame] | None = None  # every frame, when built from them
    special: dict[int, Frame] | None = None  # else the frames a row cannot be rebuilt from (over 8 bytes)
    pos: np.ndarray | None = None  # else per frame its position (line number)

    def __len__(self) -> int:
        return len(self.t)

    def frame(self, i: int) -> Frame:
        """Frame ``i`` as a tuple.  A block read in bulk keeps no channel (nothing the decoder
        uses): frames rebuilt from its columns have channel ``""``."""
        if self.tuples is not None:
            return self.tuples[i]
        if self.special and i in self.special:
            return self.special[i]
        n = int(self.length[i])
        pos = -1 if self.pos is None else int(self.pos[i])
        return tuple.__new__(
            Frame,
            (
                float(self.t[i]),
                int(self.aid[i]),
                bool(self.ext[i]),
                int(self.flags[i]),
                self.data[i, :n].tobytes(),
                n,
                "",
                pos,
            ),
        )

    def select(self, rows: np.ndarray) -> FrameBlock:
        """The block of frames ``rows`` (increasing indices)."""
        special = None
        if self.special:
            new = {int(old): j for j, old in enumerate(rows.tolist()) if old in self.special}
            special = {j: self.special[old] for old, j in new.items()}
        return FrameBlock(
            t=self.t[rows],
            aid=self.aid[rows],
            ext=self.ext[rows],
            flags=self.flags[rows],
            length=self.length[rows],
            data=self.data[rows],
            tuples=None if self.tuples is None else [self.tuples[i] for i in rows.tolist()],
            special=special,
            pos=None if self.pos is None else self.pos[rows],
        )

    @classmethod
    def of(cls, frames: list[Frame]) -> FrameBlock:
        """The columns of a list of frames (kept for :meth:`frame`)."""
        n = len(frames)
        t, aid, ext, flags, data, *_ = zip(*frames, strict=True) if n else ((),) * 8
        length = np.fromiter(map(len, data), dtype=np.int64, count=n)
        if n and int(length.min()) == 8 == int(length.max()):
            raw = np.frombuffer(b"".join(data), dtype=np.uint8).reshape(n, 8)
        else:
            clipped = np.minimum(length, 8)
            flat = np.frombuffer(b"".join(d[:8] for d in data), dtype=np.uint8)
            raw = np.zeros((n, 8), dtype=np.uint8)
            row = np.repeat(np.arange(n), clipped)
            col = np.arange(flat.size) - np.repeat(np.cumsum(clipped) - clipped, clipped)
            raw[row, col] = flat
        return cls(
            t=np.array(t, dtype=np.float64),
            aid=np.array(aid, dtype=np.int64),
            ext=np.array(ext, dtype=bool),
            flags=np.array(flags, dtype=np.int64),
            length=length,
            data=raw,
            tuples=frames,
        )
