"""Per-message cycle-time statistics against the DBC (CANoe TSL ``MsgRelCycleTimeViolation`` style).

Every frame the PC sends or receives is noted with its session time (virtual in
lock-step, monotonic in real time).  For each message: frame count, interval
percentiles, and violations — intervals outside [0.5, 1.5] × ``GenMsgCycleTime``.
"""

from __future__ import annotations

from array import array
from collections import defaultdict
from typing import Any

import numpy as np

from hilbench.protocol.dbc import BenchDbc

__all__ = ["CycleTimeStats"]

LOW, HIGH = 0.5, 1.5


class CycleTimeStats:
    def __init__(self, dbc: BenchDbc) -> None:
        self.dbc = dbc
        # machine ints (8 bytes a frame, no object each): a long real-time session notes ~2000 frames/s
        self._times: defaultdict[int, array[int]] = defaultdict(lambda: array("q"))

    def note(self, frame_id: int, t_ns: int) -> None:
        self._times[frame_id].append(t_ns)

    def summary(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for fid in sorted(self._times):
            info = self.dbc.by_id.get(fid)
            if info is None:
                continue
            t = np.array(self._times[fid], np.int64)
            entry: dict[str, Any] = {"frames": int(t.size), "dbc_cycle_ms": info.cycle_s * 1e3}
            if t.size >= 2:
                dt_ms = np.diff(t) / 1e6
                entry.update(
                    mean_ms=float(dt_ms.mean()),
                    min_ms=float(dt_ms.min()),
                    max_ms=float(dt_ms.max()),
                    p50_ms=float(np.percentile(dt_ms, 50)),
                    p99_ms=float(np.percentile(dt_ms, 99)),
                )
                if info.cycle_s > 0:
                    c = info.cycle_s * 1e3
                    entry["violations"] = int(np.count_nonzero((dt_ms < LOW * c) | (dt_ms > HIGH * c)))
            out[info.name] = entry
        return out
