"""Wide CSV frame rows of a batch assembled in numpy buffers (no per-row 2 KB Python string).

A frame row of a DBC of ``n`` signals is ``head`` (time, J1939 ids) followed by ``n``
cells each after a comma, of which only the frame's message's ``k`` are filled: with a
production DBC that is ~2,400 commas around ~40 characters of values.  Building every
row as a Python string copies it three times (f-string, join, encode); here a buffer is
filled with commas once, and only the heads, the message cells (``c1,...,ck``, placed
over the ``k - 1`` commas between them) and the line ends are scattered into it
(``np.repeat`` of the segment offsets) and put back to commas after the part is written
(:class:`Canvas`, reused): the cost per row is its head and cells, plus the write of its
width.  The batch is written in parts of a bounded number of bytes (:meth:`RowBlock.parts`).
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np

_COMMA = ord(",")
_NL = ord("\n")


class RowBlock:
    """The rows of one batch: heads, and per row its message cells text and their first column."""

    def __init__(self, n_signals: int, heads: list[str] | tuple[np.ndarray, np.ndarray] | None = None) -> None:
        self.n_signals = n_signals
        #: per row its head (the caller appends; the row's number is its index), unless given as
        #: (bytes of every head one after the other, length of each)
        self.heads: list[str] = heads if isinstance(heads, list) else []
        self._head_blob = heads if isinstance(heads, tuple) else None
        # per blob: (cells bytes, its rows, offset of each row's cells in it, their length,
        # signal columns before them, commas they replace: k - 1)
        self._fills: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, Any, Any]] = []
        self._slow: list[tuple[int, int, int, str]] = []  # (row, before, k, cells) given one by one

    @property
    def n_rows(self) -> int:
        return len(self.heads) if self._head_blob is None else len(self._head_blob[1])

    def cells(self, row: int, before: int, k: int, cells: str) -> None:
        """The cells ``c1,...,ck`` of one row, its first in signal column ``before``."""
        self._slow.append((row, before, k, cells))

    def fill(
        self,
        rows: list[int] | np.ndarray,
        before: int | np.ndarray,
        k: int | np.ndarray,
        blob: np.ndarray,
        lengths: np.ndarray,
        offsets: np.ndarray | None = None,
    ) -> None:
        """The cells of rows (first signal column ``before``, ``k`` cells: per row or for all) in
        ``blob``, at ``offsets`` (default: one after the other)."""
        lengths = np.asarray(lengths, dtype=np.int64)
        if offsets is None:
            offsets = np.cumsum(lengths) - lengths
        self._fills.append((blob, np.asarray(rows, dtype=np.int64), offsets, lengths, before, np.asarray(k) - 1))

    def _cells(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(all cells bytes, and per row: the offset of its cells in them, their length, the signal
        columns before them, the commas they replace)."""
        n_rows = self.n_rows
        src = np.zeros(n_rows, dtype=np.int64)
        length = np.zeros(n_rows, dtype=np.int64)
        before = np.zeros(n_rows, dtype=np.int64)
        inner = np.zeros(n_rows, dtype=np.int64)
        blobs = [f[0] for f in self._fills]
        base = 0
        for blob, r, offsets, lengths, first, k1 in self._fills:
            src[r] = base + offsets
            length[r] = lengths
            before[r] = first
            inner[r] = k1
            base += blob.size
        if self._slow:
            rows, firsts, ks, texts = zip(*self._slow, strict=True)
            encoded = [t.encode() for t in texts]
            r = np.array(rows, dtype=np.int64)
            lengths = np.fromiter(map(len, encoded), dtype=np.int64, count=len(encoded))
            src[r] = base + np.cumsum(lengths) - lengths
            length[r] = lengths
            before[r] = firsts
            inner[r] = np.array(ks, dtype=np.int64) - 1
            blobs.append(np.frombuffer(b"".join(encoded), dtype=np.uint8))
        return (np.concatenate(blobs) if blobs else np.zeros(0, dtype=np.uint8)), src, length, before, inner

    def parts(self, max_bytes: int, max_rows: int, canvas: Canvas) -> Iterator[tuple[memoryview, int]]:
        """(CSV bytes, rows) of consecutive parts of the batch, each at most ``max_rows`` rows and
        ``max_bytes`` bytes (or one row); each part is valid until the next is asked for."""
        n_rows = self.n_rows
        if not n_rows:
            return
        cells, cell_src, cell_len, before, inner = self._cells()
        if self._head_blob is not None:
            heads, head_len = self._head_blob
        else:
            heads = np.frombuffer("".join(self.heads).encode(), dtype=np.uint8)
            head_len = np.fromiter(map(len, self.heads), dtype=np.int64, count=n_rows)
        head_src = np.cumsum(head_len) - head_len
        row_len = head_len + self.n_signals + 1 + cell_len - inner
        cell_col = head_len + 1 + before  # cells' offset in the row
        per_part = max(1, min(max_rows, max_bytes // max(1, int(row_len.max()))))
        for a in range(0, n_rows, per_part):
            b = min(n_rows, a + per_part)
            lengths = row_len[a:b]
            ends = np.cumsum(lengths)
            starts = ends - lengths
            buf = canvas.commas(int(ends[-1]))
            buf[ends - 1] = _NL
            written = [ends - 1]
            written.append(_scatter(buf, starts, heads, head_src[a:b], head_len[a:b]))
            written.append(_scatter(buf, starts + cell_col[a:b], cells, cell_src[a:b], cell_len[a:b]))
            try:
                yield buf.data, b - a
            finally:
                for index in written:
                    buf[index] = _COMMA  # all commas again for the next part


class Canvas:
    """A reusable buffer of commas (grown as needed): a part of rows is its values scattered over it."""

    def __init__(self) -> None:
        self._buf = np.empty(0, dtype=np.uint8)

    def commas(self, n: int) -> np.ndarray:
        """The first ``n`` bytes, all commas (the caller restores what it overwrites)."""
        if n > self._buf.size:
            self._buf = np.full(max(n, 2 * self._buf.size), _COMMA, dtype=np.uint8)
        part: np.ndarray = self._buf[:n]
        return part


def _scatter(
    buf: np.ndarray, dst: np.ndarray, src: np.ndarray, src_start: np.ndarray, length: np.ndarray
) -> np.ndarray:
    """``buf[dst[i]:dst[i] + length[i]] = src[src_start[i]:...]`` for every i; returns the indices written."""
    total = int(length.sum())
    first = np.cumsum(length) - length  # offset of segment i in the gathered bytes
    step = np.arange(total, dtype=np.int64) - np.repeat(first, length)
    index: np.ndarray = np.repeat(dst, length) + step
    buf[index] = src[np.repeat(src_start, length) + step]
    return index
