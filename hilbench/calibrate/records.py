"""Calibration records: what a bench or a field produced, as channels and scalar results.

A record is one of

* a ``signals.csv`` (``hilbench valve-test``/``sim``/``run``/``replay --decode``, or any CSV
  with a header row): columns by name; ``--map OURS=THEIRS[*FACTOR][+OFFSET]`` renames a
  column and converts its unit (ours = theirs × FACTOR + OFFSET, e.g.
  ``bc_pressure_kpa_1=BC_bar*100`` or ``time_s=t_ms*0.001``);
* a session folder of ``hilbench run`` (its ``signals.csv``; a valve-test session compares
  the BC and V1 of each tested bogie with the simulated unit);
* a CAN trace (``.log``, ``.asc``, ``.blf``, ``.trc``, ``.mf4``, ``.db``, also ``.gz``) decoded with
  a DBC through :mod:`hilbench.replay` every 10 ms (last value held); with the hilbench DBC
  the ``BCUn_Status`` pressures become ``bc_pressure_kpa_n`` / ``output_chamber_pressure_kpa_n``;
* a YAML of scalar field results: summary figures (``stopping_distance_m: 112.0`` or
  ``{value: 112.0, sigma: 1.0}``) and ``levels:`` (a signal's mean over a time window, e.g.
  ``{signal: bc_pressure_kpa_5, value: 300, window_s: [8, 12]}``).

Every check (columns matching simulated signals, time base overlapping the simulation) runs
in :func:`check_record` before any simulation.
"""

from __future__ import annotations

import csv
import json
import math
import re
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from hilbench.errors import ConfigError

__all__ = [
    "DEFAULT_SIGMA_FRACTION",
    "NOT_COMPARED",
    "TRACE_SUFFIXES",
    "Channel",
    "ColumnMap",
    "Record",
    "RecordOptions",
    "Scalar",
    "check_record",
    "load_record",
    "parse_map",
]

TRACE_SUFFIXES = (".log", ".asc", ".blf", ".trc", ".mf4", ".db")
DEFAULT_SIGMA_FRACTION = 0.01
"""Default σ of a channel: 1 % of its full scale (max |value| in the record); of a scalar: 1 % of its value."""
NOT_COMPARED = re.compile(
    r"time_s$|.*valve.*|.*_opening_.*|.*demand.*|.*target.*|supply_.*|.*temperature.*|wsp_.*"
    r"|.*\.(CRC8|AliveCounter|Cycle)$"
)
"""Columns not compared unless a record's ``columns:`` lists them: inputs (valve commands, demands,
targets), quantities a bench does not measure (temperatures, supply) and E2E counters."""
TRACE_PERIOD_S = 0.01
_MAP = re.compile(r"\s*([A-Za-z_][\w.]*)\s*=\s*([^*+\-]+?)\s*(?:\*\s*([-+0-9.eE]+))?\s*(?:([+-])\s*([0-9.eE]+))?\s*")
_STATUS = re.compile(r"BCU([1-6])_Status\.(BcPressure|V1Pressure)$")


@dataclass(frozen=True, slots=True)
class ColumnMap:
    """ours = theirs × factor + offset."""

    ours: str
    theirs: str
    factor: float = 1.0
    offset: float = 0.0


def parse_map(text: str, where: str = "--map") -> ColumnMap:
    """``OURS=THEIRS[*FACTOR][+OFFSET]``.

    :raises ConfigError: ``--map TEXT: expected ...``.
    """
    m = _MAP.fullmatch(text)
    if m is None:
        raise ConfigError(f"{where} {text}: expected OURS=THEIRS[*FACTOR][+OFFSET], e.g. bc_pressure_kpa_1=BC_bar*100")
    try:
        factor = float(m.group(3)) if m.group(3) else 1.0
        offset = float(m.group(5)) * (-1.0 if m.group(4) == "-" else 1.0) if m.group(5) else 0.0
    except ValueError:
        raise ConfigError(f"{where} {text}: expected numbers for FACTOR and OFFSET") from None
    return ColumnMap(m.group(1), m.group(2).strip(), factor, offset)


@dataclass(frozen=True, slots=True)
class RecordOptions:
    """How a record is read and weighted (CLI defaults or a ``calibration.yaml`` entry)."""

    maps: tuple[ColumnMap, ...] = ()
    columns: tuple[str, ...] | None = None
    """Our signal names to compare (default: every matching column but :data:`NOT_COMPARED`)."""
    weight: float = 1.0
    window_s: tuple[float, float] | None = None
    sigma: Mapping[str, float] = field(default_factory=dict)
    time_shift_s: float | None = None
    """Added to the record's times (default: 0, or what a session folder needs)."""
    dbc: Path | None = None
    bogies: tuple[int, ...] | None = None
    """Valve tests: the bogies whose BC/V1 are compared with the simulated unit."""


@dataclass(frozen=True, slots=True)
class Channel:
    """One measured time series compared with simulated signal ``signal``."""

    label: str
    """The record's column name (after --map)."""
    signal: str
    t: np.ndarray
    y: np.ndarray
    sigma: float
    weight: float


@dataclass(frozen=True, slots=True)
class Scalar:
    """One scalar result: a summary figure, or a signal's mean over ``window_s``."""

    label: str
    value: float
    sigma: float
    weight: float
    summary_key: str | None = None
    signal: str | None = None
    window_s: tuple[float, float] | None = None


@dataclass(frozen=True, slots=True)
class Record:
    path: Path
    kind: str
    """``signals``, ``session``, ``trace`` or ``field``."""
    channels: tuple[Channel, ...]
    scalars: tuple[Scalar, ...]
    columns: tuple[str, ...]
    """Every column the record has (after --map), for error messages."""

    @property
    def label(self) -> str:
        return self.path.name if self.kind != "session" else f"{self.path.name}/"


def _read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    """Header row of names (after any leading ``#`` comment lines), then numbers."""
    skip = 0
    try:
        with open(path, encoding="utf-8", newline="") as f:
            line = f.readline()
            while line.startswith("#"):
                skip += 1
                line = f.readline()
            header = next(csv.reader([line]), None) if line.strip() else None
    except FileNotFoundError:
        raise ConfigError(f"{path}: file not found") from None
    except (OSError, UnicodeDecodeError) as e:
        raise ConfigError(f"{path}: cannot read ({e})") from None
    if not header:
        raise ConfigError(f"{path}: line {skip + 1}: expected a header row of column names, got an empty line")
    names = [h.strip() for h in header]
    try:
        data = np.genfromtxt(
            str(path),
            delimiter=",",
            skip_header=skip + 1,
            dtype=np.float64,
            invalid_raise=True,
            filling_values=np.nan,
            comments=None,
        )  # type: ignore[call-overload]  # stubs lack comments=None
    except ValueError as e:
        raise ConfigError(f"{path}: {' '.join(str(e).split())[:160]}") from None
    data = np.atleast_2d(data) if data.size else np.zeros((0, len(names)))
    if data.shape[1] != len(names):
        raise ConfigError(f"{path}: expected {len(names)} values per row (as the header), got {data.shape[1]}")
    return names, data


def _apply_maps(path: Path, names: list[str], data: np.ndarray, maps: Sequence[ColumnMap]) -> dict[str, np.ndarray]:
    cols = {n: data[:, i] for i, n in enumerate(names)}
    out = dict(cols)
    for m in maps:
        if m.theirs not in cols:
            raise ConfigError(
                f"{path}: --map {m.ours}={m.theirs}: no column {m.theirs!r} "
                f"(expected one of: {', '.join(names[:12])}{', ...' if len(names) > 12 else ''})"
            )
        out.pop(m.theirs, None)
        out[m.ours] = cols[m.theirs] * m.factor + m.offset
    return out


def _decode_trace(path: Path, dbc: Path) -> tuple[list[str], np.ndarray]:
    from hilbench.protocol.dbc import load_trace_dbc as load_dbc
    from hilbench.replay.decode import decode_trace
    from hilbench.replay.traces import open_trace

    db = load_dbc(dbc)
    with tempfile.TemporaryDirectory(prefix="hilbench-cal-") as tmp:
        out = Path(tmp) / "decoded.csv"
        stats = decode_trace(open_trace(path), db, out, dbc_path=dbc, period_s=TRACE_PERIOD_S)
        if stats.matched_nothing:
            raise ConfigError(f"{path}: no frame of the trace is in {dbc} (expected a trace of that DBC's messages)")
        return _read_csv(out)


def _session_info(folder: Path) -> dict[str, Any]:
    p = folder / "summary.json"
    if not p.is_file():
        return {}
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


SESSION_STATUS_LAG_S = 0.01
"""A ``hilbench run`` row at time t holds the ``BCUn_Status`` pressures the BCUs computed for the end
of the previous cycle (one bus cycle earlier); the PC's trace stamps status k at the start of its
cycle, one cycle before the pressures it carries.  Records from a session are shifted by this."""


def session_time_shift(kind: str, info: Mapping[str, Any]) -> float:
    """Shift from a session record's times to the simulation's: status lag, and for a valve test the
    BCU's command delay (its first inlet opening is put at the scenario's ``first_pulse_s``)."""
    if not info.get("session") or kind not in ("session", "trace"):
        return 0.0
    shift = -SESSION_STATUS_LAG_S if kind == "session" else SESSION_STATUS_LAG_S
    vt_info = info.get("valve_test")
    if isinstance(vt_info, dict) and vt_info.get("first_charge_s") is not None:
        shift += float(vt_info["first_pulse_s"]) - float(vt_info["first_charge_s"])
    return shift


def load_record(
    path: Path, opts: RecordOptions, *, default_dbc: Path | None
) -> tuple[str, list[str], dict[str, np.ndarray], dict[str, Any]]:
    """(kind, column names, columns after --map, session info) of ``path``.

    :raises ConfigError: unreadable file, bad --map.
    """
    info: dict[str, Any] = {}
    if path.is_dir():
        kind = "session"
        info = _session_info(path)
        names, data = _read_csv(path / "signals.csv")
    elif path.suffix.lower() in (".yaml", ".yml"):
        return "field", [], {}, {}
    elif _trace_suffix(path):
        kind = "trace"
        info = _session_info(path.parent)
        dbc = opts.dbc or (Path(info["dbc_file"]) if info.get("dbc_file") else None) or default_dbc
        if dbc is None:
            raise ConfigError(f"{path}: a CAN trace record needs a DBC (expected dbc: in calibration.yaml or --dbc)")
        names, data = _decode_trace(path, dbc)
        maps = []
        for n in names:
            m = _STATUS.match(n)
            if m is not None:
                base = "bc_pressure_kpa" if m.group(2) == "BcPressure" else "output_chamber_pressure_kpa"
                maps.append(ColumnMap(f"{base}_{m.group(1)}", n))
        opts = RecordOptions(maps=(*maps, *opts.maps))
    else:
        kind = "signals"
        names, data = _read_csv(path)
    cols = _apply_maps(path, names, data, opts.maps)
    return kind, list(cols), cols, info


def _trace_suffix(path: Path) -> bool:
    suf = [s.lower() for s in path.suffixes]
    if suf and suf[-1] == ".gz":
        suf = suf[:-1]
    return bool(suf) and suf[-1] in TRACE_SUFFIXES


def _full_scale(y: np.ndarray) -> float:
    fs = float(np.nanmax(np.abs(y))) if y.size else 0.0
    return fs if fs > 0 else 1.0


def check_record(
    path: Path,
    opts: RecordOptions,
    sim_names: Sequence[str],
    span_s: tuple[float, float],
    *,
    valve_test: bool,
    summary_keys: Sequence[str],
    default_dbc: Path | None = None,
) -> Record:
    """Read a record and match it with the simulation (no simulation is run).

    :raises ConfigError: one line naming the file (and key) and what was expected.
    """
    path = Path(path)
    if not path.exists():
        raise ConfigError(
            f"{path}: file not found (expected a signals.csv, a session folder, a CAN trace or a YAML of field results)"
        )
    if path.suffix.lower() in (".yaml", ".yml") and path.is_file():
        return _field_record(path, opts, sim_names, span_s, summary_keys)
    kind, names, cols, info = load_record(path, opts, default_dbc=default_dbc)
    if "time_s" not in cols:
        raise ConfigError(f"{path}: no time_s column (expected time_s in seconds, or --map time_s=THEIRS[*FACTOR])")
    shift = opts.time_shift_s
    if shift is None:
        shift = session_time_shift(kind, info)
    t = cols["time_s"] + shift
    sim = set(sim_names)
    bogies = opts.bogies
    if bogies is None:
        vt_info = info.get("valve_test")
        bogies = tuple(vt_info["bogies"]) if isinstance(vt_info, dict) and vt_info.get("bogies") else (1,)
    chosen = _compared(path, opts, names, sim, valve_test, bogies)
    lo, hi = span_s
    if opts.window_s is not None:
        w0, w1 = opts.window_s
        keep = (t >= w0) & (t <= w1)
    else:
        keep = np.ones(t.shape, bool)
    keep &= np.isfinite(t)
    inside = keep & (t >= lo - 1e-9) & (t <= hi + 1e-9)
    if not inside.any():
        t_fin = t[np.isfinite(t)]
        got = f"{t_fin.min():g}..{t_fin.max():g} s" if t_fin.size else "no finite times"
        win = f" within window {opts.window_s[0]:g}..{opts.window_s[1]:g} s" if opts.window_s else ""
        raise ConfigError(
            f"{path}: time_s: expected times{win} overlapping the simulation's {lo:g}..{hi:g} s, got {got}"
        )
    channels = []
    for label, signal in chosen:
        y = cols[label]
        ok = inside & np.isfinite(y)
        if not ok.any():
            raise ConfigError(f"{path}: {label}: no finite value within the simulated time span")
        sigma = float(opts.sigma.get(label, opts.sigma.get(signal, DEFAULT_SIGMA_FRACTION * _full_scale(y[ok]))))
        channels.append(Channel(label, signal, t[ok].copy(), y[ok].copy(), sigma, opts.weight))
    return Record(path, kind, tuple(channels), (), tuple(names))


def _compared(
    path: Path, opts: RecordOptions, names: Sequence[str], sim: set[str], valve_test: bool, bogies: Sequence[int]
) -> list[tuple[str, str]]:
    """(record column, simulated signal) pairs."""

    def target(n: str) -> str | None:
        if n in sim:
            return n
        if valve_test:
            m = re.fullmatch(r"(.+)_([1-6])", n)
            if m is not None and int(m.group(2)) in bogies and f"{m.group(1)}_1" in sim:
                return f"{m.group(1)}_1"
        return None

    if opts.columns is not None:
        out = []
        for c in opts.columns:
            if c not in names:
                raise ConfigError(f"{path}: columns: no column {c!r} in the record (it has: {_few(names)})")
            s = target(c)
            if s is None:
                raise ConfigError(
                    f"{path}: columns: {c!r} matches no simulated signal (expected one of: {_few(sorted(sim))})"
                )
            out.append((c, s))
        return out
    pairs = [(n, s) for n in names if (s := target(n)) is not None and not NOT_COMPARED.fullmatch(n)]
    if valve_test:  # a valve test's unit: only the tested bogies
        pairs = [(n, s) for n, s in pairs if not re.fullmatch(r".+_([1-6])", n) or int(n.rsplit("_", 1)[1]) in bogies]
    if not pairs:
        raise ConfigError(
            f"{path}: no column matches a simulated signal (expected columns such as "
            f"{_few([s for s in sorted(sim) if not NOT_COMPARED.fullmatch(s)])}, got {_few(names)}; "
            f"use --map OURS=THEIRS)"
        )
    return pairs


def _few(names: Sequence[str], n: int = 6) -> str:
    names = list(names)
    return ", ".join(names[:n]) + (", ..." if len(names) > n else "")


def _field_record(
    path: Path, opts: RecordOptions, sim_names: Sequence[str], span_s: tuple[float, float], summary_keys: Sequence[str]
) -> Record:
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as e:
        raise ConfigError(f"{path}: cannot read as YAML ({' '.join(str(e).split())[:120]})") from None
    if not isinstance(data, dict) or not data:
        raise ConfigError(f"{path}: expected a mapping of field results (e.g. stopping_distance_m: 112.0)")
    scalars: list[Scalar] = []
    for key, raw in data.items():
        if key in ("description", "source"):
            continue
        if key == "levels":
            if not isinstance(raw, list):
                raise ConfigError(f"{path}: levels: expected a list of {{signal, value, window_s}}")
            for i, lv in enumerate(raw):
                scalars.append(_level(path, i, lv, sim_names, span_s, opts.weight))
            continue
        if key not in summary_keys:
            raise ConfigError(
                f"{path}: {key}: not a figure the simulation reports (expected one of: "
                f"{_few(list(summary_keys), 8)}, or levels:)"
            )
        value, sigma = _value(path, key, raw)
        scalars.append(Scalar(key, value, sigma, opts.weight, summary_key=key))
    if not scalars:
        raise ConfigError(f"{path}: expected at least one field result")
    return Record(path, "field", (), tuple(scalars), tuple(data))


def _value(path: Path, key: str, raw: Any) -> tuple[float, float]:
    sigma = None
    if isinstance(raw, dict):
        sigma = raw.get("sigma")
        raw = raw.get("value")
    if isinstance(raw, bool) or not isinstance(raw, (int, float)) or not math.isfinite(raw):
        raise ConfigError(f"{path}: {key}: expected a number or {{value: N, sigma: S}}, got {raw!r}")
    if sigma is None:
        sigma = DEFAULT_SIGMA_FRACTION * abs(raw) or 1.0
    if isinstance(sigma, bool) or not isinstance(sigma, (int, float)) or not sigma > 0:
        raise ConfigError(f"{path}: {key}.sigma: expected a positive number, got {sigma!r}")
    return float(raw), float(sigma)


def _level(path: Path, i: int, lv: Any, sim_names: Sequence[str], span_s: tuple[float, float], weight: float) -> Scalar:
    where = f"levels[{i}]"
    if not isinstance(lv, dict) or set(lv) - {"signal", "value", "sigma", "window_s"}:
        raise ConfigError(f"{path}: {where}: expected {{signal, value, window_s[, sigma]}}, got {lv!r}")
    sig = lv.get("signal")
    if sig not in sim_names:
        raise ConfigError(
            f"{path}: {where}.signal: {sig!r} matches no simulated signal (expected one of: "
            f"{_few([s for s in sim_names if 'pressure' in s])})"
        )
    w = lv.get("window_s")
    if not (isinstance(w, list) and len(w) == 2 and all(isinstance(x, (int, float)) for x in w) and w[0] < w[1]):
        raise ConfigError(f"{path}: {where}.window_s: expected [T0, T1] with T0 < T1 in s, got {w!r}")
    if w[1] < span_s[0] or w[0] > span_s[1]:
        raise ConfigError(
            f"{path}: {where}.window_s: expected a window overlapping the simulation's "
            f"{span_s[0]:g}..{span_s[1]:g} s, got {w[0]:g}..{w[1]:g} s"
        )
    value, sigma = _value(path, f"{where}.value", {"value": lv.get("value"), "sigma": lv.get("sigma")})
    return Scalar(f"{sig} {w[0]:g}..{w[1]:g} s", value, sigma, weight, signal=sig, window_s=(float(w[0]), float(w[1])))
