"""``calibration.yaml``: a repeatable calibration study (records, fits, weights, windows).

::

    scenario: ../configs/scenarios/pwm_valve_test.yaml   # relative to this file (or the CLI's)
    loss: linear                  # or soft_l1, huber, cauchy, arctan
    f_scale: 1.0                  # robust loss: residual (in σ) where it starts to soften
    max_simulations: 200
    fits:
      - ep_brake.inlet_valve.orifice.diameter_m=0.002:0.004
      - ep_brake.tube.diameter_m
    records:
      - file: synthetic_valve_test.csv
        weight: 1.0
        window_s: [0.0, 20.0]
        columns: [bc_pressure_kpa_1, output_chamber_pressure_kpa_1]
        sigma: {bc_pressure_kpa_1: 7.6}
        map: ["bc_pressure_kpa_1=V2_bar*100"]
        time_shift_s: 0.0
        dbc: ../dbc/hilbench.dbc          # CAN traces
        bogies: [1]                       # valve tests: the tested bogies

Files are relative to the calibration.yaml.  Command-line ``--record``/``--fit`` add to it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from hilbench.calibrate.records import RecordOptions, parse_map
from hilbench.errors import ConfigError

__all__ = ["RecordEntry", "Study", "load_study"]

_TOP = {"scenario", "config", "loss", "f_scale", "max_simulations", "fits", "records", "description"}
_REC = {"file", "weight", "window_s", "columns", "sigma", "map", "time_shift_s", "dbc", "bogies"}


@dataclass(frozen=True, slots=True)
class RecordEntry:
    path: Path
    options: RecordOptions


@dataclass(frozen=True, slots=True)
class Study:
    scenario: Path | None
    config: Path | None
    loss: str | None
    f_scale: float | None
    max_simulations: int | None
    fits: tuple[str, ...]
    records: tuple[RecordEntry, ...]


def _num(path: Path, key: str, v: Any, positive: bool = True) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or (positive and not v > 0):
        raise ConfigError(f"{path}: {key}: expected a {'positive ' if positive else ''}number, got {v!r}")
    return float(v)


def load_study(path: Path) -> Study:
    """:raises ConfigError: one line naming the file and key."""
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"{path}: file not found") from None
    except (OSError, yaml.YAMLError) as e:
        raise ConfigError(f"{path}: cannot read as YAML ({' '.join(str(e).split())[:120]})") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping with records: and fits:")
    unknown = set(data) - _TOP
    if unknown:
        raise ConfigError(f"{path}: {sorted(unknown)[0]}: unknown key (expected one of: {', '.join(sorted(_TOP))})")
    base = path.parent

    def rel(v: Any, key: str) -> Path:
        if not isinstance(v, str) or not v:
            raise ConfigError(f"{path}: {key}: expected a file path, got {v!r}")
        p = Path(v)
        return p if p.is_absolute() else base / p

    fits = data.get("fits", []) or []
    if not isinstance(fits, list) or not all(isinstance(f, str) for f in fits):
        raise ConfigError(f"{path}: fits: expected a list of KEY.PATH[=LO:HI] strings")
    recs = []
    for i, r in enumerate(data.get("records", []) or []):
        where = f"records[{i}]"
        if isinstance(r, str):
            r = {"file": r}
        if not isinstance(r, dict) or "file" not in r:
            raise ConfigError(f"{path}: {where}: expected a mapping with file:")
        bad = set(r) - _REC
        if bad:
            raise ConfigError(
                f"{path}: {where}.{sorted(bad)[0]}: unknown key (expected one of: {', '.join(sorted(_REC))})"
            )
        window = r.get("window_s")
        if window is not None and not (
            isinstance(window, list)
            and len(window) == 2
            and all(isinstance(x, (int, float)) for x in window)
            and window[0] < window[1]
        ):
            raise ConfigError(f"{path}: {where}.window_s: expected [T0, T1] with T0 < T1, got {window!r}")
        sigma = r.get("sigma", {}) or {}
        if not isinstance(sigma, dict):
            raise ConfigError(f"{path}: {where}.sigma: expected a mapping column: σ, got {sigma!r}")
        sig = {str(k): _num(path, f"{where}.sigma.{k}", v) for k, v in sigma.items()}
        maps = r.get("map", []) or []
        if not isinstance(maps, list):
            raise ConfigError(f"{path}: {where}.map: expected a list of OURS=THEIRS[*FACTOR][+OFFSET]")
        cols = r.get("columns")
        if cols is not None and not (isinstance(cols, list) and all(isinstance(c, str) for c in cols)):
            raise ConfigError(f"{path}: {where}.columns: expected a list of column names")
        bogies = r.get("bogies")
        if bogies is not None and not (
            isinstance(bogies, list) and all(isinstance(b, int) and 1 <= b <= 6 for b in bogies)
        ):
            raise ConfigError(f"{path}: {where}.bogies: expected a list of bogie numbers 1..6")
        opts = RecordOptions(
            maps=tuple(parse_map(m, f"{path}: {where}.map:") for m in maps),
            columns=tuple(cols) if cols is not None else None,
            weight=_num(path, f"{where}.weight", r.get("weight", 1.0)),
            window_s=(float(window[0]), float(window[1])) if window is not None else None,
            sigma=sig,
            time_shift_s=_num(path, f"{where}.time_shift_s", r["time_shift_s"], False) if "time_shift_s" in r else None,
            dbc=rel(r["dbc"], f"{where}.dbc") if "dbc" in r else None,
            bogies=tuple(bogies) if bogies is not None else None,
        )
        recs.append(RecordEntry(rel(r["file"], f"{where}.file"), opts))
    loss = data.get("loss")
    ms = data.get("max_simulations")
    if ms is not None and (isinstance(ms, bool) or not isinstance(ms, int) or ms < 1):
        raise ConfigError(f"{path}: max_simulations: expected an integer >= 1, got {ms!r}")
    return Study(
        scenario=rel(data["scenario"], "scenario") if "scenario" in data else None,
        config=rel(data["config"], "config") if "config" in data else None,
        loss=str(loss) if loss is not None else None,
        f_scale=_num(path, "f_scale", data["f_scale"]) if "f_scale" in data else None,
        max_simulations=ms,
        fits=tuple(fits),
        records=tuple(recs),
    )
