"""Parameter study: one session per combination of ``--set KEY.PATH=V1,V2,...`` values.

Each axis is a key path of the scenario's configuration (``ep_brake.inlet_valve.orifice.
diameter_m``, ``ep_brake.output_chamber.volume_m3``, ``control.valves.error_band_kpa``,
``train....``) or, prefixed ``scenario.``, of the scenario file itself
(``scenario.initial_speed_kmh``, ``scenario.brake.steps[0].demand_m_s2``).  Values are YAML
scalars.  The cartesian product of the axes runs one session each in
``DIR/<name>=<value>,<name>=<value>`` (``name`` = the shortest tail of the key path that
tells the axes apart; axes with a single value are left out of the name).  Every run folder holds the two override files the run was loaded
from (``sweep.config.yaml`` extends the scenario's config, ``sweep.scenario.yaml`` extends
the scenario) beside its session files and report.

:func:`plan_sweep` writes the override files and validates every combination through the
strict loader and the runner's own checks before the first run, so a bad key path or value
stops the sweep with one line ``FILE: key.path: ...``.
"""

from __future__ import annotations

import csv
import io
import itertools
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from hilbench.atomicio import write_text_atomic
from hilbench.config.loader import load_yaml
from hilbench.errors import ConfigError
from hilbench.sim.batch import VERDICT_STATUSES, BatchJob, Outcome, folder_name, validate_scenario
from hilbench.sim.overrides import Key, override_tree, parse_key_path, write_override
from hilbench.sim.scenario import MODEL_ONLY_RUNNER, load_scenario

__all__ = [
    "SweepAxis",
    "SweepRun",
    "parse_set",
    "plan_sweep",
    "write_sweep_csv",
    "CSV_METRICS",
    "SWEEP_CSV",
    "CONFIG_OVERRIDE",
    "SCENARIO_OVERRIDE",
]

SWEEP_CSV = "sweep.csv"
CONFIG_OVERRIDE = "sweep.config.yaml"
SCENARIO_OVERRIDE = "sweep.scenario.yaml"
SCENARIO_PREFIX = "scenario"
CONFIG_SECTIONS = ("train", "ep_brake", "control")
"""Config sections a sweep may change: the ones ``hilbench sim`` reads."""
SECTIONS_BY_RUNNER: dict[str, tuple[str, ...]] = {
    "hilbench.sim.closed_loop:ClosedLoopRun": CONFIG_SECTIONS,
    MODEL_ONLY_RUNNER: ("train",),
}
RESERVED_SCENARIO_KEYS = ("name", "config")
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
        key = parse_key_path(path)
    except ValueError as e:
        raise _set_error(text, str(e)) from None
    in_scenario = key[0] == SCENARIO_PREFIX
    if in_scenario:
        key = key[1:]
        if not key:
            raise _set_error(text, "expected a key after scenario., such as scenario.initial_speed_kmh")
        if key[0] in RESERVED_SCENARIO_KEYS:
            raise _set_error(text, f"scenario.{key[0]} is set per run by the sweep, expected another key")
    elif key[0] not in CONFIG_SECTIONS:
        raise _set_error(
            text,
            f"expected a key path under {', '.join(CONFIG_SECTIONS)} (config) or "
            f"{SCENARIO_PREFIX} (scenario file), got {key[0]!r}",
        )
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
    for i, a in enumerate(axes):
        for b in axes[:i]:
            n = min(len(a.key), len(b.key))
            if a.in_scenario == b.in_scenario and a.key[:n] == b.key[:n]:
                raise _set_error(a.text, f"overlaps --set {b.text} (each key once)")


def plan_sweep(scenario_path: str | Path, axes: Sequence[SweepAxis], out_dir: str | Path) -> list[SweepRun]:
    """Write every combination's override files under ``out_dir`` and validate each one.

    :raises ConfigError: the first bad combination (one line naming file and key path).
    """
    _check_axes(axes)
    base_path = Path(scenario_path).absolute()
    base = load_scenario(base_path)
    base_cfg = base.config_path.absolute()
    cfg_data, _ = load_yaml(base_cfg)
    sc_data, _ = load_yaml(base_path)
    names = _short_names(axes)
    # constant axes (one value) stay out of the folder names unless nothing varies
    shown = [i for i, a in enumerate(axes) if len(a.values) > 1] or list(range(len(axes)))
    out = Path(out_dir)
    runs = []
    for index, combo in enumerate(itertools.product(*(range(len(a.values)) for a in axes))):
        label = ",".join(f"{folder_name(names[i])}={axes[i].labels[combo[i]]}" for i in shown)
        folder = out / label
        values = tuple(a.values[j] for a, j in zip(axes, combo))
        header = f"hilbench sweep run {index + 1}: {label}"
        cfg_set = [(a.key, v) for a, v in zip(axes, values) if not a.in_scenario]
        cfg_file = base_cfg
        if cfg_set:
            cfg_file = write_override(
                folder / CONFIG_OVERRIDE, base_cfg, override_tree(cfg_data, cfg_set, str(base_cfg)), header=header
            )
        sc_tree = override_tree(sc_data, [(a.key, v) for a, v in zip(axes, values) if a.in_scenario], str(base_path))
        # the scenario loader resolves ``config:`` relative to the scenario file: the override sits
        # beside it (a bare file name), the unchanged base config by its absolute path
        cfg_ref = CONFIG_OVERRIDE if cfg_set else str(cfg_file)
        sc_file = write_override(
            folder / SCENARIO_OVERRIDE,
            base_path,
            {"name": f"{base.name}[{label}]", "config": cfg_ref, **sc_tree},
            header=header,
        )
        runs.append(SweepRun(index, label, folder, values, sc_file))
    for run in runs:
        _validate(run, axes)
    return runs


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
    """One row per finished run, in combination order: run, swept values, figures, verdict counts."""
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
