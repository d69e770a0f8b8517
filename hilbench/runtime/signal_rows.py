"""One signals.csv line per cycle, cheaply: the row map of :class:`~hilbench.runtime.session.Samples`.

``Samples.columns`` takes each column from one stored value as ``x``, ``x·k`` or ``(x − P)·k``
(unit scales, gauge offsets), so it is probed once — a zero row and one unit row per stored
value — for each column's source, ``k`` and ``P``; the row is then computed with the same
operations in the same order, so the line is identical to what ``columns`` gives.
Formatting one row per cycle (instead of building every column every flush) keeps the
loop's cost per cycle flat, no spike at each flush.  The line is printed by the compiled
:func:`~hilbench.runtime.row_kernels.row_text` (the characters of ``%.9g``, a few µs a row
instead of ≈ 45 µs for ``%`` over 117 columns); the rare cell it refuses (a value next to a
rounding tie or of extreme magnitude) by ``%`` in Python, spliced in at its place.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hilbench.runtime.row_kernels import CELL_MAX, row_text

__all__ = ["RowFormatter"]


class RowFormatter:
    """``line(i)``: row ``i`` of ``samples`` as a signals.csv line (``%.9g``, comma-separated)."""

    def __init__(self, samples: Any) -> None:
        ny, ne = samples.y.shape[1], samples.extra.shape[1]
        probe = type(samples)(1 + ny + ne)
        probe.y[:] = 0.0
        probe.extra[:] = 0.0
        probe.y[1 : 1 + ny] = np.eye(ny)
        probe.extra[1 + ny :] = np.eye(ne)
        probe.n = 1 + ny + ne
        self.names, out = probe.columns()
        b = out[0]
        slope = out[1:] - b
        self.src = np.argmax(np.abs(slope), axis=0)
        cols = np.arange(slope.shape[1])
        self.k = slope[self.src, cols]
        if np.any(self.k == 0.0) or np.count_nonzero(slope, axis=0).max() > 1:
            raise ValueError("signals row map: a column that is not one scaled stored value")
        self.p = np.where(b == 0.0, 0.0, np.round(-b / self.k, 6))  # the gauge offset (P_ATM_PA), +0 else
        self.scaled = self.k != 1.0
        self.samples = samples
        self._fmt = ",".join(["%.9g"] * len(self.names)) + "\n"
        self._out = np.zeros(CELL_MAX * len(self.names), np.uint8)
        self._digits = np.zeros(9, np.uint8)
        self._refused = np.zeros(1 + 2 * len(self.names), np.int64)

    def warm_up(self) -> None:
        """Compile/load the line kernel (on a zero row: nothing stored changes)."""
        zero_y, zero_e = np.zeros_like(self.samples.y[0]), np.zeros_like(self.samples.extra[0])
        row_text(zero_y, zero_e, self.src, self.p, self.k, self._out, 0, self._digits, self._refused)

    def line(self, i: int) -> str:
        s = self.samples
        y, e = s.y[i], s.extra[i]
        n = row_text(y, e, self.src, self.p, self.k, self._out, 0, self._digits, self._refused)
        text = self._out[:n].tobytes().decode("ascii")
        count = int(self._refused[0])
        if not count:
            return text
        # the cells the kernel left out (next to a rounding tie, extreme magnitudes): printed by %
        ref = self._refused[1 : 1 + 2 * count].tolist()
        ny = y.shape[0]
        parts, at = [], 0
        for r in range(count):
            pos, c = ref[2 * r], ref[2 * r + 1]
            src = int(self.src[c])
            x = float(y[src]) if src < ny else float(e[src - ny])
            parts += [text[at:pos], "%.9g" % ((x - float(self.p[c])) * float(self.k[c]))]
            at = pos
        parts.append(text[at:])
        return "".join(parts)

    def py_line(self, i: int) -> str:
        """:meth:`line` by ``%`` in Python (the reference; the rows the kernel refuses)."""
        s = self.samples
        x = np.concatenate((s.y[i], s.extra[i]))[self.src]
        row = (x - self.p) * self.k  # k is exactly 1.0 where not scaled: the same numbers as x - p there
        return self._fmt % tuple(row.tolist())
