"""Shared checks of a session folder after an interrupt or a kill: every file parses."""

from __future__ import annotations

import json
import math
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import can
import yaml

from hilbench.paths import ROOT, SCENARIO_DIR

LOG_LINE = re.compile(r"\(\d+\.\d{6}\) \S+ [0-9A-F]{3,8}#[0-9A-Fa-fR]*( [TR])?")

SHORT_SCENARIO = """\
extends: {base}
name: short_stop
time_limit_s: {limit}
brake_initiation_time_s: 0.2
"""


def short_scenario(folder: Path, limit_s: float = 1.5) -> Path:
    """The default run scenario, cut to ``limit_s`` of session time (config: the base's, by extends)."""
    path = folder / "short.yaml"
    path.write_text(SHORT_SCENARIO.format(base=SCENARIO_DIR / "ep_compound_45kmh.yaml", limit=limit_s))
    return path


def hilbench(*args: str, cwd: Path) -> subprocess.Popen[str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.Popen(
        [sys.executable, "-m", "hilbench", *args],
        cwd=cwd,
        env=env,
        text=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )


def signals_rows(path: Path) -> list[list[float]]:
    """Every line of signals.csv: same number of fields as the header, each a number."""
    text = path.read_text()
    assert text == "" or text.endswith("\n"), f"{path}: last line cut"
    lines = text.splitlines()
    assert lines and lines[0].startswith("time_s,"), f"{path}: no header"
    width = len(lines[0].split(","))
    rows = []
    for i, line in enumerate(lines[1:], 2):
        cells = line.split(",")
        assert len(cells) == width, f"{path}:{i}: {len(cells)} fields, header has {width}"
        rows.append([float(c) for c in cells])
    return rows


def trace_frames(path: Path) -> int:
    """Every line of trace.log is a whole candump -L line and python-can reads them all."""
    text = path.read_text()
    assert text == "" or text.endswith("\n"), f"{path}: last line cut"
    lines = text.splitlines()
    for i, line in enumerate(lines, 1):
        assert LOG_LINE.fullmatch(line), f"{path}:{i}: {line!r}"
    with can.LogReader(path) as reader:
        n = sum(1 for _ in reader)
    assert n == len(lines)
    return n


def check_folder(out: Path, run: bool = True) -> dict:
    """Every file of a session folder parses; returns what was found (rows, frames, summary, timing)."""
    names = sorted(p.name for p in out.iterdir())
    assert not [n for n in names if n.endswith((".tmp", ".partial"))], names
    assert ".lock" not in names, names  # the owner is gone: its lock file is too (or was taken over)
    summary = json.loads((out / "summary.json").read_text())
    assert isinstance(yaml.safe_load((out / "config.resolved.yaml").read_text()), dict)
    found = {"summary": summary, "rows": None, "frames": None, "timing": None}
    if (out / "signals.csv").exists():
        found["rows"] = signals_rows(out / "signals.csv")
    if (out / "trace.log").exists():
        found["frames"] = trace_frames(out / "trace.log")
    if (out / "timing.json").exists():
        found["timing"] = json.loads((out / "timing.json").read_text())
    if run and not summary.get("provisional"):  # a final run summary: it matches the files exactly
        assert found["frames"] == summary["trace_frames"]
        assert found["timing"] is not None and found["timing"]["cycles"] == len(found["rows"])
    return found


def signal_rc(sig: int) -> int:
    return 128 + int(sig)


def name(sig: int) -> str:
    return signal.Signals(sig).name


def same_prefix(rows: list[list[float]], reference: list[list[float]]) -> None:
    """``rows`` are the first rows of the uninterrupted run (lock-step is deterministic)."""
    assert len(rows) <= len(reference)
    for i, (a, b) in enumerate(zip(rows, reference)):
        assert all(x == y or (math.isnan(x) and math.isnan(y)) for x, y in zip(a, b)), f"row {i} differs"
