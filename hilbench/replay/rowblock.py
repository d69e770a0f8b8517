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

import numpy as np

_COMMA = ord(",")
_NL = ord("\n")


class RowBlock:
    """The rows of one batch: heads, and per row its message cells text and their first column."""

    def __init__(self, n_signals: int) -> None:
        self.n_signals = n_signals
        #: per row its head (the caller appends; the row's number is its index)
        self.heads: list[str] = []
        self._blobs: list[np.ndarray] = []  # cells bytes of some rows, one after the other
        self._rows: list[np.ndarray] = []  # per blob: its rows
        self._lengths: list[np.ndarray] = []  # per blob: bytes of each of its rows' cells
        self._first: list[int] = []  # per blob: signal columns before its message's first
        self._inner: list[int] = []  # per blob: commas a row's cells replace (k - 1)
        self._slow: list[tuple[int, int, int, str]] = []  # (row, before, k, cells) given one by one

    def cells(self, row: int, before: int, k: int, cells: str) -> None:
        """The cells ``c1,...,ck`` of one row, its first in signal column ``before``."""
        self._slow.append((row, before, k, cells))

    def fill(self, rows: list[int], before: int, k: int, blob: np.ndarray, lengths: np.ndarray) -> None:
        """The cells of rows of one message (first signal column ``before``), one after the other in ``blob``."""
        self._blobs.append(blob)
        self._rows.append(np.array(rows, dtype=np.int64))
        self._lengths.append(lengths)
        self._first.append(before)
        self._inner.append(k - 1)

    def _cells(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(all cells bytes, and per row: the offset of its cells in them, their length, the signal
        columns before them, the commas they replace)."""
        n_rows = len(self.heads)
        src = np.zeros(n_rows, dtype=np.int64)
        length = np.zeros(n_rows, dtype=np.int64)
        before = np.zeros(n_rows, dtype=np.int64)
        inner = np.zeros(n_rows, dtype=np.int64)
        blobs = list(self._blobs)
        base = sum(blob.size for blob in blobs)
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
        base = 0
        for blob, r, lengths, first, k1 in zip(
            self._blobs, self._rows, self._lengths, self._first, self._inner, strict=True
        ):
            src[r] = base + np.cumsum(lengths) - lengths
            length[r] = lengths
            before[r] = first
            inner[r] = k1
            base += blob.size
        return (np.concatenate(blobs) if blobs else np.zeros(0, dtype=np.uint8)), src, length, before, inner

    def parts(self, max_bytes: int, max_rows: int, canvas: Canvas) -> Iterator[tuple[memoryview, int]]:
        """(CSV bytes, rows) of consecutive parts of the batch, each at most ``max_rows`` rows and
        ``max_bytes`` bytes (or one row); each part is valid until the next is asked for."""
        n_rows = len(self.heads)
        if not n_rows:
            return
        cells, cell_src, cell_len, before, inner = self._cells()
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
