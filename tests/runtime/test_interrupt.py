"""Interrupted sessions leave a complete trace (python-can reads every frame) and signals."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time

import can
import pytest

from hilbench.paths import DEFAULT_CONFIG, ROOT
from hilbench.runtime.bench import load_bench
from hilbench.runtime.session import RunSpec, Session


@pytest.fixture(scope="module")
def bench():
    return load_bench(DEFAULT_CONFIG)


def spec(**kw):
    args = dict(
        name="short",
        initial_speed_m_s=12.5,
        brake_initiation_time_s=0.2,
        time_limit_s=2.0,
        command=lambda t: (1.0, 1.0, 1.0) if t >= 0.2 else (0.0, 0.0, 1.0),
    )
    args.update(kw)
    return RunSpec(**args)


def read_trace(path):
    with can.LogReader(path) as reader:
        return list(reader)


def check_folder(out, cycles):
    frames = read_trace(out / "trace.log")
    summary = json.loads((out / "summary.json").read_text())
    assert len(frames) == summary["trace_frames"]
    cmd = [m for m in frames if m.arbitration_id == 0x100]
    status = [m for m in frames if 0x200 <= m.arbitration_id <= 0x205]
    assert len(cmd) == cycles  # one PC_TrainCmd per cycle, the last one included
    assert len(status) >= 6 * (cycles - 1)
    with open(out / "signals.csv") as f:
        rows = list(csv.reader(f))
    assert len(rows) == cycles + 1 and rows[0][0] == "time_s"
    assert all(len(r) == len(rows[0]) for r in rows)
    return summary


@pytest.mark.parametrize("how", ["keyboard", "error", "sigterm-flag"])
def test_interrupted_in_process(bench, tmp_path, how):
    stop_at = 57
    box = {}

    def plan(k, emulators):
        if k == stop_at:
            if how == "keyboard":
                raise KeyboardInterrupt
            if how == "error":
                raise RuntimeError("boom")
            box["s"].flag.request("SIGTERM")

    s = Session(bench, spec(), lockstep=True, out_dir=tmp_path, fault_plan=plan)
    box["s"] = s
    if how == "sigterm-flag":
        summary = s.run()
        assert summary["interrupted"] == "SIGTERM" and not summary["complete"]
        check_folder(tmp_path, stop_at + 1)
    else:
        with pytest.raises((KeyboardInterrupt, RuntimeError)):
            s.run()
        summary = check_folder(tmp_path, stop_at)
        assert summary["error"].startswith("KeyboardInterrupt" if how == "keyboard" else "RuntimeError: boom")


@pytest.mark.timeout(180)
def test_sigterm_to_a_real_time_process_leaves_a_readable_trace(tmp_path):
    out = tmp_path / "run"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen(
        [sys.executable, "-m", "hilbench", "run", "--realtime", "--out", str(out)],
        cwd=tmp_path,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    trace = out / "trace.log"
    deadline = time.monotonic() + 150
    while time.monotonic() < deadline and proc.poll() is None:
        if trace.exists() and trace.stat().st_size > 20_000:  # some cycles flushed
            break
        time.sleep(0.2)
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(signal.SIGTERM)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM, stderr
    assert "interrupted by SIGTERM" in stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] == "SIGTERM" and summary["complete"] is False
    frames = read_trace(trace)
    assert len(frames) == summary["trace_frames"] > 0
    lines = trace.read_text().splitlines()
    assert len(lines) == len(frames) and lines[-1].endswith((" T", " R"))  # last line complete
