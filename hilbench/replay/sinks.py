"""Where decoded rows go: a CSV file, a Parquet dataset or an MF4 file (by ``--out`` suffix).

The decoder builds every row as CSV text (one f-string per frame, the fast path) and hands
batches to a sink.  :class:`CsvRows` writes them as they are.  :class:`TypedBatches` parses
each batch with pyarrow's CSV reader into typed columns (``float64`` for scaled signals,
``int64`` for integer ones, ``string`` for value-table names; an empty cell is a null), every
cell equal to the CSV's by construction (same text, parsed by pyarrow); its subclasses write
the tables: :mod:`hilbench.replay.parquetsink` (Parquet) and :mod:`hilbench.replay.mf4sink` (MF4).
The Parquet sink also takes frame rows of the block decoder as numbers
(:meth:`~hilbench.replay.parquetsink.ParquetParts.put`, no text); the CSV reader is its path for
``--hold``/``--period`` rows.
"""

from __future__ import annotations

import io
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from hilbench import interrupt

#: suffix of ``--out`` -> output format
OUTPUT_FORMATS = {".csv": "csv", ".parquet": "parquet", ".pq": "parquet", ".mf4": "mf4"}


def output_format(path: Path) -> str:
    """``csv``, ``parquet`` or ``mf4`` from the suffix (anything else: csv, as before)."""
    return OUTPUT_FORMATS.get(path.suffix.lower(), "csv")


class CsvRows:
    """Batches CSV rows and writes them in one call per batch."""

    def __init__(self, path: Path, columns: list[str], types: list[str]) -> None:
        self.out = open(path, "wb", buffering=0)  # noqa: SIM115  (blocks are written whole)
        self.out.write((",".join(columns) + "\n").encode())
        self.batch_rows = 4096
        self.part_rows = 1 << 30  # rows per write_block: no limit (the decoder caps its bytes)
        self.buf: list[str] = []
        self.n = 0

    def flush(self) -> None:
        if self.buf:
            self.out.write("".join(self.buf).encode())
        self.n += len(self.buf)
        self.buf.clear()

    def write_block(self, data: bytes | memoryview, n_rows: int) -> None:
        """CSV rows already encoded (after the rows buffered so far)."""
        self.flush()
        self.out.write(data)
        self.n += n_rows

    def close(self) -> None:
        self.out.close()


class TypedBatches:
    """Base of the typed sinks: CSV rows batched and parsed by pyarrow's CSV reader into typed columns
    (``float64``/``int64``/``uint64``/``string``, an empty cell a null); subclasses write the tables."""

    def __init__(self, columns: list[str], types: list[str], batch_cells: int) -> None:
        import pyarrow as pa
        import pyarrow.csv as pa_csv

        self._pa, self._pa_csv = pa, pa_csv
        self.schema = pa.schema([(c, getattr(pa, t)()) for c, t in zip(columns, types, strict=True)])
        self._read = pa_csv.ReadOptions(column_names=columns, use_threads=False, block_size=1 << 26)
        self._convert = pa_csv.ConvertOptions(
            column_types=dict(zip(columns, self.schema.types, strict=True)),
            strings_can_be_null=True,
            quoted_strings_can_be_null=False,
        )
        self.batch_rows = max(1024, batch_cells // max(1, len(columns)))
        self.part_rows = self.batch_rows  # rows per write_block from the decoder
        self.buf: list[str] = []
        self.n = 0
        self.closing = False  # set by close(): a signal during it never stops it

    @contextmanager
    def whole(self) -> Iterator[None]:
        """A write of the subclass's file that must not stop half-way (a row group, an MF4 block):
        a SIGINT/SIGTERM during it is raised after it (not during :meth:`close`, which finishes)."""
        before = interrupt.pending()
        with interrupt.deferred():
            yield
            after = interrupt.pending()
        if after is not None and before is None and not self.closing:
            raise interrupt.Interrupted(after)

    def parse(self, data: bytes | memoryview) -> Any:
        """The Arrow table of CSV rows (no header)."""
        return self._pa_csv.read_csv(io.BytesIO(data), read_options=self._read, convert_options=self._convert)

    def flush(self) -> None:
        if self.buf:
            data = "".join(self.buf).encode()
            self.buf.clear()
            self.write_block(data, -1)

    def write_block(self, data: bytes | memoryview, n_rows: int) -> None:
        raise NotImplementedError

    def close(self) -> None:
        raise NotImplementedError
