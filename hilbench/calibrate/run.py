"""One calibration: check everything, fit, write the folder.

Order: parse ``--fit`` → open the model (scenario, config, start values, bounds; the loader
builds the scenario at every start and bound) → read and match every record (columns,
time base) → only then simulate.  The folder is written whatever the fit's outcome.
"""

from __future__ import annotations

import shutil
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

from hilbench.calibrate.fit import DEFAULT_BUDGET, LOSSES, FitResult, run_fit
from hilbench.calibrate.fitparams import parse_fit
from hilbench.calibrate.model import Model, open_model
from hilbench.calibrate.outputs import write_json, write_yaml
from hilbench.calibrate.page import write_page
from hilbench.calibrate.records import Record, RecordOptions, check_record
from hilbench.calibrate.residuals import Layout, layout
from hilbench.calibrate.study import RecordEntry
from hilbench.errors import ConfigError

__all__ = ["Calibration", "calibrate", "exit_code", "prepare"]

WORK = ".work"


@dataclass
class Calibration:
    model: Model
    records: list[Record]
    layout: Layout


def prepare(
    scenario: Path,
    records: Sequence[RecordEntry],
    fits: Sequence[str],
    out: Path,
    *,
    config: Path | None = None,
    loss: str = "linear",
) -> Calibration:
    """Every check before the first simulation.

    :raises ConfigError: one line naming the file/key and what was expected.
    """
    if loss not in LOSSES:
        raise ConfigError(f"--loss: expected one of {', '.join(LOSSES)}, got {loss!r}")
    if not fits:
        raise ConfigError("--fit: expected at least one KEY.PATH[=LO:HI]")
    if not records:
        raise ConfigError("--record: expected at least one record file")
    specs = [parse_fit(f) for f in fits]
    seen: dict[str, str] = {}
    for s in specs:
        if s.path in seen:
            raise ConfigError(f"--fit {s.text}: the same key as --fit {seen[s.path]} (each key once)")
        seen[s.path] = s.text
    if not Path(scenario).is_file():
        raise ConfigError(f"{scenario}: file not found (expected a scenario YAML)")
    model = open_model(Path(scenario), config, specs, Path(out) / WORK)
    model.validate()
    names = model.signal_names()
    span = model.span_s()
    summary_keys = _summary_keys(model)
    default_dbc = _default_dbc(model)
    recs = [
        check_record(
            e.path,
            e.options,
            names,
            span,
            valve_test=model.kind == "valve_test",
            summary_keys=summary_keys,
            default_dbc=default_dbc,
        )
        for e in records
    ]
    t_end = max(
        [float(c.t.max()) for r in recs for c in r.channels]
        + [s.window_s[1] for r in recs for s in r.scalars if s.window_s is not None]
        + [0.0]
    )
    if model.kind == "valve_test":
        model.set_duration(t_end if any(r.channels or any(s.window_s for s in r.scalars) for r in recs) else span[1])
    return Calibration(model, recs, layout(recs))


def _summary_keys(model: Model) -> list[str]:
    if model.kind == "valve_test":
        return ["n_pulses", "final_bc_pressure_kpa", "time_to_90pct_supply_s"]
    from hilbench.sim.summary import summarize

    rec = model._build(__import__("numpy").array([p.start for p in model.params])).recording()  # no run
    return [k for k, v in summarize(rec).items() if not isinstance(v, bool)]


def _default_dbc(model: Model) -> Path | None:
    try:
        from hilbench.transport.config import load_bus_setup

        return Path(load_bus_setup(model.config_path).dbc_path)
    except Exception:  # noqa: BLE001 - a config without a bus section: a trace record then needs dbc:
        return None


def calibrate(
    cal: Calibration,
    out: Path,
    *,
    loss: str,
    f_scale: float,
    jobs: int,
    budget: int = DEFAULT_BUDGET,
    diff_step: float | None = None,
    command: str = "",
    stream: TextIO | None = None,
) -> FitResult:
    out.mkdir(parents=True, exist_ok=True)
    stream = stream if stream is not None else sys.stderr

    def progress(n: int, cost: float) -> None:
        print(f"calibrate: {n} simulations, cost {cost:.6g}", file=stream, flush=True)

    try:
        fit = run_fit(
            cal.model,
            cal.layout,
            loss=loss,
            f_scale=f_scale,
            jobs=jobs,
            budget=budget,
            diff_step=diff_step,
            progress=progress if stream.isatty() else None,
        )
    finally:
        shutil.rmtree(out / WORK, ignore_errors=True)
    data_path = write_json(out, cal.model, cal.layout, fit, loss=loss, jobs=jobs, budget=budget, command=command)
    write_yaml(out, cal.model, fit)
    import json

    write_page(out, fit, cal.layout, json.loads(data_path.read_text(encoding="utf-8")))
    return fit


def exit_code(fit: FitResult) -> int:
    """0: converged and every parameter identified; 1: not converged, or a parameter not identifiable."""
    return 0 if fit.converged and not fit.not_identifiable else 1


def default_options(maps: Sequence[str], dbc: Path | None) -> RecordOptions:
    from hilbench.calibrate.records import parse_map

    return RecordOptions(maps=tuple(parse_map(m) for m in maps), dbc=dbc)
