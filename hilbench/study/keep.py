"""Kept runs: a full ``hilbench sim`` session folder regenerated from a run's parameters.

``--keep best:N`` (ranked by the first objective, feasible runs first), ``--keep failed``,
``--keep RUN_ID``: each goes to ``DIR/runs/run-<id>/`` with the two override files it is
loaded from (``study.config.yaml`` extends the base config, ``study.scenario.yaml`` the base
scenario; the values written with Python's round-trip float repr), its signals.csv,
summary.json and brake test report — the same arithmetic as the study's run, so its
summary equals the table's row.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hilbench.sim.batch import BatchJob, run_job
from hilbench.sim.overrides import override_tree, write_override
from hilbench.study.design import design_values
from hilbench.study.spec import StudySpec

__all__ = ["feasible", "keep_runs", "run_folder", "select_runs", "write_run_files"]

RUNS_DIR = "runs"


def run_folder(out: Path, run_id: int) -> Path:
    return out / RUNS_DIR / f"run-{run_id:06d}"


def feasible(spec: StudySpec, row: dict[str, Any]) -> bool:
    """Every constraint met (a metric that could not be computed does not meet it)."""
    for m, lo, hi in spec.constraints:
        v = row.get(m)
        if v is None or (lo is not None and v < lo) or (hi is not None and v > hi):
            return False
    return True


def select_runs(spec: StudySpec, table: Any, keep: list[str]) -> list[int]:
    rows = table.to_pylist() if table is not None else []
    ids: list[int] = []
    for k in keep:
        if k == "failed":
            ids += [r["run_id"] for r in rows if r["status"] != "ok"]
        elif k.startswith("best:"):
            n = int(k.split(":", 1)[1])
            m, sense = spec.objectives[0]
            ok = [r for r in rows if r["status"] == "ok" and r.get(m) is not None]
            ok.sort(key=lambda r: (not feasible(spec, r), r[m] if sense == "minimize" else -r[m]))
            ids += [r["run_id"] for r in ok[:n]]
        else:
            ids.append(int(k))
    return list(dict.fromkeys(ids))


def keep_runs(spec: StudySpec, out: Path, table: Any, keep: list[str]) -> dict[int, Path]:
    """Write the kept runs' folders; returns run id → folder."""
    from hilbench.errors import ConfigError
    from hilbench.study.variants import VariantBuilder

    values = design_values(spec)
    ids = select_runs(spec, table, keep)
    bad = [i for i in ids if not 0 <= i < len(values)]
    if bad:
        raise ConfigError(f"--keep {bad[0]}: expected a run id 0..{len(values) - 1}")
    b = VariantBuilder(spec)
    kept: dict[int, Path] = {}
    for i in ids:
        folder = run_folder(out, i)
        sc_file = write_run_files(b, values[i], folder, header=f"hilbench study {spec.name}: run {i}")
        run_job(BatchJob(i, str(sc_file), str(folder)), spec.requirements, report=True)
        kept[i] = folder
    return kept


def write_run_files(
    b: Any, values: tuple[Any, ...], folder: Path, *, header: str, stem: str = "study", name: str | None = None
) -> Path:
    """A run's two override files in ``folder`` (``<stem>.config.yaml`` only when a config key
    varies); returns the scenario file, the one a ``hilbench sim`` session of the run loads.

    ``b`` is the study's :class:`~hilbench.study.variants.VariantBuilder` (base files read once).
    """
    params = b.spec.params
    cfg_set = [(p.key, x) for p, x in zip(params, values) if not p.in_scenario]
    sc_set = [(p.key, x) for p, x in zip(params, values) if p.in_scenario]
    # the scenario loader resolves ``config:`` relative to the scenario file: the override sits
    # beside it (a bare file name, right for a relative --out too), the base config by its absolute path
    cfg_ref = str(Path(b.config_path).absolute())
    if cfg_set:
        cfg_file = write_override(
            folder / f"{stem}.config.yaml",
            b.config_path,
            override_tree(b.cfg_data, cfg_set, str(b.config_path)),
            header=header,
        )
        cfg_ref = cfg_file.name
    sc_tree = override_tree(b.sc_data, sc_set, str(b.scenario_path))
    named = {"name": name} if name is not None else {}
    return write_override(
        folder / f"{stem}.scenario.yaml", b.scenario_path, {**named, "config": cfg_ref, **sc_tree}, header=header
    )
