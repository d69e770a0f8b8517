"""``hilbench sweep``: the quick form of a study, one run per combination of ``--set KEY.PATH=V1,V2,...``.

Each axis is a key path of the scenario's configuration (``ep_brake.inlet_valve.orifice.
diameter_m``, ``ep_brake.output_chamber.volume_m3``, ``control.valves.error_band_kpa``,
``train....``) or, prefixed ``scenario.``, of the scenario file itself
(``scenario.initial_speed_kmh``, ``scenario.brake.steps[0].demand_m_s2``); the same key paths
as a study file's ``parameters:`` (:mod:`hilbench.sim.key_targets`).  Values are YAML scalars.

The sweep is a grid study (:func:`sweep_spec` writes it as ``DIR/sweep.study.yaml``): the
study engine steps every combination through the batched kernel into ``DIR/results.parquet``,
then keeps every run as a ``hilbench sim`` session folder ``DIR/<name>=<value>,<name>=<value>``
(``name`` = the shortest tail of the key path that tells the axes apart; axes with a single
value are left out of the name), regenerated from the run's parameters, with its report.
Every run folder holds the two override files the run is loaded from (``sweep.config.yaml``
extends the scenario's config, ``sweep.scenario.yaml`` extends the scenario).

:func:`plan_runs` writes the override files and validates every combination through the
strict loader and the runner's own checks before the first run, so a bad key path or value
stops the sweep with one line ``FILE: key.path: ...``.
"""

from __future__ import annotations

import csv
import io
import itertools
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from hilbench.atomicio import write_text_atomic
from hilbench.errors import ConfigError
from hilbench.sim.batch import VERDICT_STATUSES, BatchJob, Outcome, folder_name, validate_scenario
from hilbench.sim.key_targets import CONFIG_SECTIONS, first_overlap, parse_target
from hilbench.sim.overrides import Key
from hilbench.sim.scenario import MODEL_ONLY_RUNNER, load_scenario

if TYPE_CHECKING:
    from hilbench.study.spec import StudySpec

__all__ = [
    "SweepAxis",
    "SweepRun",
    "parse_set",
    "plan_runs",
    "plan_sweep",
    "sweep_spec",
    "write_sweep_csv",
    "CSV_METRICS",
    "SWEEP_CSV",
    "CONFIG_OVERRIDE",
    "SCENARIO_OVERRIDE",
    "STUDY_FILE",
]

SWEEP_CSV = "sweep.csv"
OVERRIDE_STEM = "sweep"
CONFIG_OVERRIDE = f"{OVERRIDE_STEM}.config.yaml"
SCENARIO_OVERRIDE = f"{OVERRIDE_STEM}.scenario.yaml"
STUDY_FILE = "sweep.study.yaml"
SECTIONS_BY_RUNNER: dict[str, tuple[str, ...]] = {
    "hilbench.sim.closed_loop:ClosedLoopRun": CONFIG_SECTIONS,
    MODEL_ONLY_RUNNER: ("train",),
}
CSV_METRICS = (
    "stopping_distance_m",
    "mean_deceleration_m_s2",
    "equivalent_response_time_s",
    "max_jerk_m_s3",
    "bc_build_up_time_s_3",
)
"""summary.json figures in sweep.csv (after the swept values), then stopped and the verdict counts."""
_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")


@dataclass(frozen=True, slots=True)
class SweepAxis:
    text: str
    """The key path as given (``scenario.`` prefix included)."""
    key: Key
    """The key path inside its file (``scenario.`` stripped)."""
    in_scenario: bool
    values: tuple[Any, ...]
    labels: tuple[str, ...]
    """Each value as written on the command line (folder-safe)."""


@dataclass(frozen=True, slots=True)
class SweepRun:
    index: int
    label: str
    folder: Path
    values: tuple[Any, ...]
    scenario_file: Path

    def job(self) -> BatchJob:
        return BatchJob(self.index, str(self.scenario_file), str(self.folder))


def _set_error(text: str, msg: str) -> ConfigError:
    return ConfigError(f"--set {text}: {msg}")


def parse_set(text: str) -> SweepAxis:
    """``KEY.PATH=V1,V2,...`` → a :class:`SweepAxis`.

    :raises ConfigError: ``--set TEXT: expected ..., got ...``.
    """
    path, eq, rhs = text.partition("=")
    path = path.strip()
    if not eq or not path:
        raise _set_error(text, "expected KEY.PATH=V1,V2,...")
    try:
        key, in_scenario = parse_target(path, "the sweep")
    except ValueError as e:
        raise _set_error(text, str(e)) from None
    texts = [v.strip() for v in rhs.split(",")]
    if not rhs.strip() or any(not t for t in texts):
        raise _set_error(text, f"expected one or more comma-separated values, got {rhs!r}")
    values = [_scalar(text, t) for t in texts]
    labels = [folder_name(t) for t in texts]
    for i, (t, v, lab) in enumerate(zip(texts, values, labels)):
        for t2, v2, lab2 in zip(texts[:i], values[:i], labels[:i]):
            if lab == lab2 or _same(v, v2):
                raise _set_error(text, f"expected distinct values, got {t2!r} and {t!r}")
    return SweepAxis(path, key, in_scenario, tuple(values), tuple(labels))


def _scalar(text: str, t: str) -> Any:
    """A value as YAML reads it; numbers YAML 1.1 leaves as strings (``1e-4``) become floats."""
    try:
        v = yaml.safe_load(t)
    except yaml.YAMLError:
        raise _set_error(text, f"expected a YAML scalar, got {t!r}") from None
    if isinstance(v, (dict, list)):
        raise _set_error(text, f"expected a scalar value, got {t!r}")
    return float(v) if isinstance(v, str) and _NUMBER.fullmatch(v) else v


def _same(a: Any, b: Any) -> bool:
    def num(x: Any) -> bool:
        return isinstance(x, (int, float)) and not isinstance(x, bool)

    return a == b if num(a) and num(b) else (type(a) is type(b) and a == b)


def _short_names(axes: Sequence[SweepAxis]) -> list[str]:
    """The shortest dotted tail of each key path that no other axis shares."""
    dotted = [a.text.split(".") for a in axes]
    names = []
    for i, parts in enumerate(dotted):
        for n in range(1, len(parts) + 1):
            tail = parts[-n:]
            if all(other[-n:] != tail for j, other in enumerate(dotted) if j != i):
                break
        names.append(".".join(tail))
    return names


def _check_axes(axes: Sequence[SweepAxis]) -> None:
    if not axes:
        raise ConfigError("--set: expected at least one KEY.PATH=V1,V2,...")
    clash = first_overlap([(a.key, a.in_scenario) for a in axes])
    if clash is not None:
        a, b = axes[clash[0]], axes[clash[1]]
        raise _set_error(a.text, f"overlaps --set {b.text} (each key once)")


def sweep_spec(
    scenario_path: str | Path,
    axes: Sequence[SweepAxis],
    out_dir: str | Path,
    *,
    requirements: str | Path | None = None,
    jobs: int = 1,
) -> StudySpec:
    """The sweep as a study: ``DIR/sweep.study.yaml`` (a grid design over the ``--set`` values, the
    :data:`CSV_METRICS`, the verdicts of ``requirements``), written and loaded as ``hilbench study``
    would; ``hilbench study DIR/sweep.study.yaml`` runs the same runs.

    :raises ConfigError: the base scenario does not load (one line naming its file and key).
    """
    from hilbench.report.build import DEFAULT_REQUIREMENTS
    from hilbench.study.spec import load_study

    _check_axes(axes)
    base_path = Path(scenario_path).absolute()
    base = load_scenario(base_path)  # the scenario's own one-line errors, before anything is written
    n_runs = math.prod(len(a.values) for a in axes)
    data = {
        "name": f"sweep {base.name}",
        "scenario": str(base_path),
        "design": {"kind": "grid"},
        "parameters": {a.text: {"values": list(a.values)} for a in axes},
        "metrics": [*CSV_METRICS, "stopped"],
        # one chunk per worker (a Dask worker per --jobs), at most 64 variants stepped together
        "chunk_size": max(1, min(64, -(-n_runs // max(jobs, 1)))),
        "requirements": str(Path(DEFAULT_REQUIREMENTS if requirements is None else requirements).absolute()),
    }
    path = Path(out_dir) / STUDY_FILE
    path.parent.mkdir(parents=True, exist_ok=True)
    header = f"# hilbench sweep {base_path} " + " ".join(f"--set {a.text}=..." for a in axes) + "\n"
    write_text_atomic(path, header + yaml.safe_dump(data, sort_keys=False, allow_unicode=True))
    return load_study(path)


def plan_runs(spec: StudySpec, axes: Sequence[SweepAxis], out_dir: str | Path) -> list[SweepRun]:
    """Write every combination's override files (through the study engine's kept-run files) under
    ``out_dir`` and validate each one through the strict loader and the runner's own checks.

    :raises ConfigError: the first bad combination (one line naming file and key path).
    """
    from hilbench.study.design import design_values
    from hilbench.study.keep import write_run_files
    from hilbench.study.variants import VariantBuilder

    builder = VariantBuilder(spec)
    names = _short_names(axes)
    # constant axes (one value) stay out of the folder names unless nothing varies
    shown = [i for i, a in enumerate(axes) if len(a.values) > 1] or list(range(len(axes)))
    out = Path(out_dir)
    runs = []
    combos = itertools.product(*(range(len(a.values)) for a in axes))
    for index, (combo, values) in enumerate(zip(combos, design_values(spec), strict=True)):
        label = ",".join(f"{folder_name(names[i])}={axes[i].labels[combo[i]]}" for i in shown)
        folder = out / label
        sc_file = write_run_files(
            builder,
            values,
            folder,
            header=f"hilbench sweep run {index + 1}: {label}",
            stem=OVERRIDE_STEM,
            name=f"{builder.base_scenario.name}[{label}]",
        )
        runs.append(SweepRun(index, label, folder, values, sc_file))
    for run in runs:
        _validate(run, axes)
    return runs


def plan_sweep(scenario_path: str | Path, axes: Sequence[SweepAxis], out_dir: str | Path) -> list[SweepRun]:
    """:func:`sweep_spec` then :func:`plan_runs` (default requirements, one job)."""
    return plan_runs(sweep_spec(scenario_path, axes, out_dir), axes, out_dir)


def _validate(run: SweepRun, axes: Sequence[SweepAxis]) -> None:
    scenario = load_scenario(run.scenario_file)
    ref = type(scenario.brake).RUNNER
    sections = SECTIONS_BY_RUNNER.get(ref, CONFIG_SECTIONS)
    for a in axes:
        if not a.in_scenario and a.key[0] not in sections:
            raise _set_error(
                a.text,
                f"a brake.kind {type(scenario.brake).KIND} scenario reads only "
                f"{', '.join(sections)} of its config, so this key changes nothing",
            )
    validate_scenario(scenario)


def _cell(v: Any) -> Any:
    return "" if v is None else v


def write_sweep_csv(
    path: str | Path, axes: Sequence[SweepAxis], runs: Sequence[SweepRun], outcomes: dict[int, Outcome]
) -> Path:
    """One row per kept run (its folder written), in combination order: run, swept values, the figures
    of its summary.json, verdict counts of its report (the study's own figures: ``results.parquet``)."""
    p = Path(path)
    f = io.StringIO()  # the whole table, then one atomic replace (never half a file)
    w = csv.writer(f, lineterminator="\n")
    w.writerow(["run", *(a.text for a in axes), *CSV_METRICS, "stopped", *VERDICT_STATUSES])
    for run in runs:
        o = outcomes.get(run.index)
        if o is None:
            continue
        counts = o.counts or {}
        w.writerow(
            [
                run.label,
                *(_cell(v) for v in run.values),
                *(_cell(o.summary.get(m)) for m in CSV_METRICS),
                o.summary.get("stopped"),
                *(_cell(counts.get(s)) for s in VERDICT_STATUSES),
            ]
        )
    write_text_atomic(p, f.getvalue())
    return p
