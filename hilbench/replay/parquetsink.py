"""``--out FILE.parquet``: decoded rows as a Parquet dataset folder, written in bounded memory.

``FILE.parquet`` is a folder of part files ``part-000000.parquet``, ``part-000001.parquet``
… in trace order, every part with the full schema (``time_s``, [``sa``, ``priority``,]
one typed column per DBC signal), so ``pyarrow.parquet.read_table(FILE.parquet)``,
``pandas.read_parquet(FILE.parquet)`` and ``pyarrow.dataset.dataset(FILE.parquet)`` read
it as one table, rows in the CSV's order (pyarrow discovers the parts sorted by name),
and any tool reading a folder of same-schema Parquet files can read it too.

Why a folder: pyarrow's ``ParquetWriter`` keeps the metadata of every column chunk it has
written until it writes the file's footer (measured ~0.82 kB of RSS per column chunk,
whatever the statistics/dictionary/compression options: ~2 MB per row group of a
2,352-signal DBC), so one file's writer grows with the trace.  Here a part is closed
(footer written, fsync'ed, renamed from ``.part-NNNNNN.parquet.tmp``) once it holds
:data:`PART_CHUNKS` column chunks (row groups × columns, at least one row group), which
bounds the writer's metadata to ~13 MB whatever the trace length.  A part that is cut
off (SIGKILL) stays a hidden ``.tmp`` file, which pyarrow's dataset discovery ignores:
the folder holds whole parts only.  Statistics are written for ``time_s`` only (a
filter on time skips row groups); on a wide DBC they would be most of the footer.

Frame rows (the decoder's block path) arrive as numbers, never as text: per block the cells
``(row, column, value)`` of its frames (:meth:`ParquetParts.put`), scattered into one
column-major buffer per value type (``float64``/``int64``/``uint64``; value-table names as
Python strings) with a validity mask, a row group of :data:`GROUP_CELLS` cells at a time;
each column is an Arrow array over its row of the buffer (zero copy, the mask packed to
Arrow's validity bitmap), the buffers reused for the next row group.  Every value is the
one of the CSV cell's text (see :meth:`~hilbench.replay.vecdecode.CellTable.values`).
Rows with ``--hold`` or ``--period`` (every cell filled, from the per-frame decoder's text) are
parsed from that CSV text by pyarrow's CSV reader (:class:`~hilbench.replay.sinks.TypedBatches`).

Writer options (measured on a row group the decoder built: 3,565 rows of the 2,352-signal
DBC, 99.6 % nulls): dictionary encoding only for the string columns (value-table names
repeat; on the numbers it cost 69 -> 87 ms per row group and made the file 16 % larger),
snappy compression (``none``: 3 % faster, 55 % larger; ``zstd``: 23 % slower, no smaller).
Row groups of :data:`GROUP_CELLS` = 2**23 cells: the writer's cost per row falls with their
size (32, 19, 16 µs per row of that DBC at 1,782, 3,565, 7,128 rows) and the buffers grow
with it (9 bytes per cell: peak RSS 185, 221, 295 MiB end to end at 2**22, 2**23, 2**24).
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from hilbench.errors import ReplayError
from hilbench.replay.sinks import TypedBatches

__all__ = ["GROUP_CELLS", "PART_CHUNKS", "ParquetParts", "is_dataset", "part_files", "replace_output"]

GROUP_CELLS = 1 << 23  # cells per row group (rows = this / columns, at least 1024)
PART_CHUNKS = 1 << 14  # column chunks per part file (its footer metadata, held until the part closes)
PART_GLOB = "part-*.parquet"


def part_files(folder: Path) -> list[Path]:
    """The whole parts of a dataset folder, in row order."""
    return sorted(folder.glob(PART_GLOB))


def is_dataset(folder: Path) -> bool:
    """``folder`` holds nothing but parts (whole or cut off) of a decode: it may be replaced."""
    return all(p.match(PART_GLOB) or p.match(".part-*.parquet.tmp") for p in folder.iterdir())


def replace_output(tmp: Path, out: Path) -> None:
    """Move the finished output ``tmp`` (a file or a dataset folder) to ``out``, replacing what was
    there (a file; a dataset folder is moved aside first, then removed)."""
    if not tmp.is_dir():
        os.replace(tmp, out)
        return
    old = None
    if out.is_dir():
        if not is_dataset(out):  # never removes a folder of other files (the CLI refuses it first)
            raise ReplayError(f"{out}: is a folder of other files than a decode's parts; not replaced")
        old = out.with_name(f".{out.name}.{os.getpid()}.old")
        os.replace(out, old)
    elif out.exists():
        out.unlink()
    os.replace(tmp, out)
    if old is not None:
        shutil.rmtree(old)


def discard_output(tmp: Path) -> None:
    """Remove an unfinished output (file or folder) if there is one."""
    if tmp.is_dir():
        shutil.rmtree(tmp)
    elif tmp.exists():
        tmp.unlink()


class ParquetParts(TypedBatches):
    """Row groups of ``batch_rows`` rows, at most ``groups_per_part`` per part file of ``folder``."""

    def __init__(self, folder: Path, columns: list[str], types: list[str]) -> None:
        import pyarrow.parquet as pq

        super().__init__(columns, types, GROUP_CELLS)
        self._pq = pq
        if folder.is_dir() and is_dataset(folder):  # left by an interrupted run
            shutil.rmtree(folder)
        folder.mkdir()
        self.folder = folder
        self.groups_per_part = max(1, PART_CHUNKS // len(columns))
        self.parts = 0  # part files finished
        self._writer: Any = None
        self._groups = 0  # row groups in the open part
        self._pending: list[Any] = []  # tables not yet written (fewer than batch_rows rows)
        self._pending_rows = 0
        self._cells = _CellBuffer(self._pa, self.schema, self.batch_rows)

    def _part(self, n: int) -> Path:
        return self.folder / f"part-{n:06d}.parquet"

    def _tmp(self) -> Path:
        return self.folder / f".{self._part(self.parts).name}.tmp"

    def put(self, n_rows: int, cells: Sequence[Cells]) -> None:
        """The next ``n_rows`` rows, given as their cells (every other cell is empty): per source
        ``(rows, columns, ints, floats)``, rows numbered from 0 in this block, the value of a cell
        ``ints[i]`` in an integer or string column, ``floats[i]`` in a float one."""
        if self.buf or self._pending:
            self.flush()
            if self._pending:
                self._group(self._pending_rows)  # the text rows before these, in order
        buffer = self._cells
        a = 0
        while a < n_rows:
            b = min(n_rows, a + buffer.cap - buffer.fill)
            for rows, cols, ints, floats in cells:
                sel = (rows >= a) & (rows < b) if (a, b) != (0, n_rows) else slice(None)
                buffer.scatter(rows[sel] - a, cols[sel], ints[sel], floats[sel])
            buffer.fill += b - a
            self.n += b - a
            a = b
            if buffer.fill == buffer.cap:
                self._write_buffer()

    def _write_buffer(self) -> None:
        buffer = self._cells
        with self.whole():  # written and taken off the buffer together
            if self._writer is None:
                self._open()
            self._writer.write_table(buffer.table(), row_group_size=buffer.fill)
            buffer.clear()
            self._groups += 1
            if self._groups >= self.groups_per_part:
                self._close_part()

    def write_block(self, data: bytes | memoryview, n_rows: int) -> None:
        """CSV rows already encoded (after the rows buffered so far); row groups of ``batch_rows``."""
        if self.buf:
            self.flush()
        if self._cells.fill:
            self._write_buffer()  # the typed rows before these, in order
        table = self.parse(data)
        self._pending.append(table)
        self._pending_rows += table.num_rows
        self.n += table.num_rows
        while self._pending_rows >= self.batch_rows:
            self._group(self.batch_rows)

    def _group(self, n_rows: int) -> None:
        """Write the first ``n_rows`` pending rows as one row group (of the open part, or a new one)."""
        table = self._pa.concat_tables(self._pending)
        with self.whole():  # written and taken off the pending rows together
            if self._writer is None:
                self._open()
            self._writer.write_table(table.slice(0, n_rows), row_group_size=n_rows)
            self._groups += 1
            rest = table.slice(n_rows)
            self._pending = [rest] if rest.num_rows else []
            self._pending_rows = rest.num_rows
            if self._groups >= self.groups_per_part:
                self._close_part()

    def _open(self) -> None:
        strings = [f.name for f in self.schema if self._pa.types.is_string(f.type)]
        self._writer = self._pq.ParquetWriter(
            self._tmp(), self.schema, write_statistics=["time_s"], use_dictionary=strings, compression="snappy"
        )
        self._groups = 0

    def _close_part(self) -> None:
        writer, self._writer = self._writer, None
        writer.close()
        tmp = self._tmp()
        with open(tmp, "rb") as f:
            os.fsync(f.fileno())
        os.replace(tmp, self._part(self.parts))
        self.parts += 1

    def close(self) -> None:
        """The rest as the last, shorter row group; the open part finished (an empty part with the
        schema when no row was written, so the folder reads as a table of 0 rows)."""
        self.closing = True
        try:
            if self._pending:
                self._group(self._pending_rows)
            if self._cells.fill:
                self._write_buffer()
        finally:
            if self._writer is None and not self.parts:
                self._open()
            if self._writer is not None:
                self._close_part()


#: cells of rows handed to :meth:`ParquetParts.put`: (rows, columns, ints, floats), numpy arrays of
#: one length (``ints``/``floats`` may be the same array, e.g. of Python objects)
Cells = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]

_KINDS = {"double": np.float64, "int64": np.int64, "uint64": np.uint64, "string": object}


class _CellBuffer:
    """``cap`` rows of every column: one column-major matrix per value type and a validity mask."""

    def __init__(self, pa: Any, schema: Any, cap: int) -> None:
        self._pa = pa
        self.schema = schema
        self.cap = cap
        self.fill = 0
        kinds = [str(f.type) for f in schema]
        self.valid = np.zeros((len(kinds), cap), dtype=bool)
        #: per type: its matrix, and per column of that type (in schema order) its column index
        self.mats: dict[str, np.ndarray] = {}
        self.members: dict[str, np.ndarray] = {}
        self.kind = np.zeros(len(kinds), dtype=np.int64)  # per column: index of its type in mats
        self.slot = np.zeros(len(kinds), dtype=np.int64)  # per column: its row in its type's matrix
        for t, (name, dtype) in enumerate(_KINDS.items()):
            cols = np.array([c for c, k in enumerate(kinds) if k == name], dtype=np.int64)
            self.kind[cols] = t
            self.slot[cols] = np.arange(cols.size)
            self.members[name] = cols
            self.mats[name] = (
                np.full((cols.size, cap), None, dtype=object) if dtype is object else np.zeros((cols.size, cap), dtype)
            )

    def scatter(self, rows: np.ndarray, cols: np.ndarray, ints: np.ndarray, floats: np.ndarray) -> None:
        """Cells at ``rows`` (from :attr:`fill`) of ``cols``: ``floats`` in float columns, else ``ints``."""
        if not rows.size:
            return
        r = rows + self.fill
        self.valid[cols, r] = True
        kind = self.kind[cols]
        for t, name in enumerate(self.mats):
            if not self.members[name].size:
                continue
            sel = kind == t
            if sel.all():
                self.mats[name][self.slot[cols], r] = floats if name == "double" else ints
            elif sel.any():
                self.mats[name][self.slot[cols[sel]], r[sel]] = (floats if name == "double" else ints)[sel]

    def table(self) -> Any:
        """The :attr:`fill` rows as an Arrow table (numeric columns over the matrices, no copy)."""
        pa, n = self._pa, self.fill
        valid = self.valid[:, :n]
        full: list[bool] = np.asarray(valid.all(axis=1)).tolist()
        bits = np.packbits(valid, axis=1, bitorder="little")  # (columns, bytes): row c is column c's bitmap
        bitmaps, step = pa.py_buffer(bits), bits.shape[1]
        arrays: list[Any] = [None] * len(self.kind)
        for name, mat in self.mats.items():
            members = self.members[name].tolist()
            if name == "string":
                for j, c in enumerate(members):
                    arrays[c] = pa.array(mat[j, :n], type=pa.string(), mask=~valid[c])
                continue
            kind = self.schema.field(members[0]).type if members else None
            data, width = pa.py_buffer(mat), mat.dtype.itemsize * self.cap  # row j: column members[j]
            for j, c in enumerate(members):
                validity = None if full[c] else bitmaps.slice(c * step, step)
                arrays[c] = pa.Array.from_buffers(kind, n, [validity, data.slice(j * width, n * mat.dtype.itemsize)])
        return pa.Table.from_arrays(arrays, schema=self.schema)

    def clear(self) -> None:
        self.valid[:, : self.fill] = False
        if self.members["string"].size:
            self.mats["string"][:, : self.fill] = None
        self.fill = 0
