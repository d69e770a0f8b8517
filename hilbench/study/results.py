"""``DIR/results.parquet``: the study's table, one row per run, appended chunk by chunk.

It is a Parquet dataset folder: each finished chunk is one file ``part-<first run>-<n>.parquet``
written to a temporary name and renamed (atomic on POSIX), so a study killed at any moment
leaves only whole chunks; ``pyarrow.parquet.read_table(DIR/results.parquet)`` (or pandas'
``read_parquet``) reads them as one table.  Schema (:func:`schema`):

=================  =======  ===========================================================
run_id             int64    row of the design (same study file + seed → same runs)
label              string   campaigns only: the run's matrix cell, e.g. ``AW3 80 km/h emergency wet``
<parameter>        float64  one column per parameter, named by its key path (string
                            when a grid/list gives non-numeric values)
<metric>           float64  one column per requested metric; null when not computable
status             string   ``ok`` or ``failed``
error              string   why a run failed (null when ok)
wall_time_s        float64  the run's share of its chunk's wall time (own set-up and
                            metrics + kernel time in proportion to its simulated steps)
sim_time_s         float64  simulated time of the run, s (to standstill or time limit)
worker             string   ``local`` or the Dask worker address
attempt            int64    1, or 2 when the chunk was retried after its worker died
verdict            string   campaign/requirements only: worst status of the run's verdicts
n_pass … n_skipped int64    campaign/requirements only: verdict counts
margin:<criterion> float64  campaign/requirements only: the run's worst margin of that criterion
                            (over its per-bogie/per-car verdicts; null when not applicable)
=================  =======  ===========================================================
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

__all__ = ["FIXED_COLUMNS", "RESULTS", "done_run_ids", "read_results", "schema", "write_part"]

RESULTS = "results.parquet"
FIXED_COLUMNS = ("status", "error", "wall_time_s", "sim_time_s", "worker", "attempt")
VERDICT_COLUMNS = ("verdict", "n_pass", "n_marginal", "n_fail", "n_skipped")


def schema(
    param_names: Sequence[str],
    param_numeric: Sequence[bool],
    metrics: Sequence[str],
    verdicts: bool = False,
    margins: Sequence[str] = (),
    labels: bool = False,
) -> Any:
    import pyarrow as pa

    fields = [pa.field("run_id", pa.int64())] + ([pa.field("label", pa.string())] if labels else [])
    fields += [pa.field(n, pa.float64() if num else pa.string()) for n, num in zip(param_names, param_numeric)]
    fields += [pa.field(m, pa.float64()) for m in metrics]
    fields += [
        pa.field("status", pa.string()),
        pa.field("error", pa.string()),
        pa.field("wall_time_s", pa.float64()),
        pa.field("sim_time_s", pa.float64()),
        pa.field("worker", pa.string()),
        pa.field("attempt", pa.int64()),
    ]
    if verdicts:
        fields += [pa.field("verdict", pa.string())] + [pa.field(c, pa.int64()) for c in VERDICT_COLUMNS[1:]]
        fields += [pa.field(f"margin:{c}", pa.float64()) for c in margins]
    return pa.schema(fields)


def write_part(folder: Path, rows: Sequence[dict[str, Any]], sch: Any) -> Path:
    """Write one chunk's rows as a new part file (temporary name + rename)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    folder.mkdir(parents=True, exist_ok=True)
    first = min(r["run_id"] for r in rows)
    cols = {f.name: [_cell(r.get(f.name), f.type) for r in rows] for f in sch}
    table = pa.table(cols, schema=sch)
    final = folder / f"part-{first:09d}-{len(rows):05d}.parquet"
    tmp = folder / f".{final.name}.tmp"
    pq.write_table(table, tmp)
    with open(tmp, "rb") as f:
        os.fsync(f.fileno())
    os.replace(tmp, final)
    return final


def _cell(v: Any, tp: Any) -> Any:
    import pyarrow as pa

    if v is None:
        return None
    if pa.types.is_string(tp):
        return str(v)
    if pa.types.is_floating(tp):
        return float(v)
    if pa.types.is_integer(tp):
        return int(v)
    return v


def _parts(folder: Path) -> list[Path]:
    return sorted(p for p in folder.glob("part-*.parquet")) if folder.is_dir() else []


def read_results(folder: Path) -> Any:
    """The whole table (pyarrow.Table) sorted by run_id, or None if nothing was written yet."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    parts = _parts(folder)
    if not parts:
        return None
    table = pa.concat_tables([pq.read_table(p) for p in parts], promote_options="default")
    return table.sort_by("run_id")


def done_run_ids(folder: Path) -> set[int]:
    """Run ids already in the table (ok or failed): a resumed study skips them."""
    import pyarrow.parquet as pq

    out: set[int] = set()
    for p in _parts(folder):
        out.update(int(i) for i in pq.read_table(p, columns=["run_id"]).column("run_id").to_pylist())
    for tmp in folder.glob(".part-*.tmp") if folder.is_dir() else ():
        tmp.unlink(missing_ok=True)  # a chunk cut off mid-write: its runs are redone
    return out


def iter_rows(table: Any) -> Iterable[dict[str, Any]]:
    rows: list[dict[str, Any]] = table.to_pylist()
    return rows
