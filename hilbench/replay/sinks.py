"""Where decoded rows go: a CSV file, or a Parquet file with typed columns (by ``--out`` suffix).

The decoder builds every row as CSV text (one f-string per frame, the fast path) and hands
batches to a sink.  :class:`CsvRows` writes them as they are.  :class:`ParquetRows` parses
each batch with pyarrow's CSV reader into typed columns (``float64`` for scaled signals,
``int64`` for integer ones, ``string`` for value-table names; an empty cell is a null) and
writes it as one row group: streaming, memory bounded by one batch, and every cell equal to
the CSV's by construction (same text, parsed by pyarrow).
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

#: suffix of ``--out`` -> output format
OUTPUT_FORMATS = {".csv": "csv", ".parquet": "parquet", ".pq": "parquet"}
_GROUP_CELLS = 1 << 22  # cells per Parquet row group (rows = this / columns, at least 1024)


def output_format(path: Path) -> str:
    """``csv`` or ``parquet`` from the suffix (anything else: csv, as before)."""
    return OUTPUT_FORMATS.get(path.suffix.lower(), "csv")


class CsvRows:
    """Batches CSV rows and writes them in one call per batch."""

    def __init__(self, path: Path, columns: list[str], types: list[str]) -> None:
        self.out = open(path, "w", encoding="utf-8", newline="", buffering=1 << 20)  # noqa: SIM115
        self.out.write(",".join(columns) + "\n")
        self.batch_rows = 4096
        self.buf: list[str] = []
        self.n = 0

    def flush(self) -> None:
        self.out.write("".join(self.buf))
        self.n += len(self.buf)
        self.buf.clear()

    def close(self) -> None:
        self.out.close()


class ParquetRows:
    """Batches CSV rows, converts each batch to an Arrow table and writes it as one row group."""

    def __init__(self, path: Path, columns: list[str], types: list[str]) -> None:
        import pyarrow as pa
        import pyarrow.csv as pa_csv
        import pyarrow.parquet as pq

        self._pa_csv = pa_csv
        schema = pa.schema([(c, getattr(pa, t)()) for c, t in zip(columns, types, strict=True)])
        self.writer = pq.ParquetWriter(path, schema)
        self._read = pa_csv.ReadOptions(column_names=columns, use_threads=False, block_size=1 << 26)
        self._convert = pa_csv.ConvertOptions(
            column_types=dict(zip(columns, schema.types, strict=True)),
            strings_can_be_null=True,
            quoted_strings_can_be_null=False,
        )
        self.batch_rows = max(1024, _GROUP_CELLS // max(1, len(columns)))
        self.buf: list[str] = []
        self.n = 0

    def flush(self) -> None:
        if not self.buf:
            return
        table: Any = self._pa_csv.read_csv(
            io.BytesIO("".join(self.buf).encode()), read_options=self._read, convert_options=self._convert
        )
        self.writer.write_table(table, row_group_size=len(self.buf))
        self.n += len(self.buf)
        self.buf.clear()

    def close(self) -> None:
        self.writer.close()


def open_rows(path: Path, columns: list[str], types: list[str], fmt: str) -> CsvRows | ParquetRows:
    return ParquetRows(path, columns, types) if fmt == "parquet" else CsvRows(path, columns, types)
