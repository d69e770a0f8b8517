"""The study engine: Dask == local, resume after a kill, dead workers, bad study files, kept runs."""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from hilbench.cli.main import main
from hilbench.sim.closed_loop import ClosedLoopRun
from hilbench.sim.scenario import load_scenario
from hilbench.study.chunk import FAULT_ENV
from hilbench.study.engine import run_study
from hilbench.study.metrics import run_figures
from hilbench.study.results import RESULTS, read_results
from hilbench.study.spec import load_study

from .conftest import ROOT, SCEN, write_study

# the first test of a process compiles the closed-loop and batched kernels (minutes on a loaded machine)
pytestmark = pytest.mark.timeout(1800)

VOLATILE = ("wall_time_s", "worker")


def _table(out: Path) -> list[dict]:
    rows = read_results(out / RESULTS).to_pylist()
    return [{k: v for k, v in r.items() if k not in VOLATILE} for r in rows]


def test_dask_local_cluster_gives_the_local_table(short_study, tmp_path):
    spec = load_study(short_study)
    run_study(spec, tmp_path / "local")
    run_study(spec, tmp_path / "dask", workers=2)
    local, dask = _table(tmp_path / "local"), _table(tmp_path / "dask")
    assert [r["run_id"] for r in local] == list(range(8))
    assert all(r["status"] == "ok" for r in local)
    assert dask == local
    workers = {r["worker"] for r in read_results(tmp_path / "dask" / RESULTS).to_pylist()}
    assert all(w.startswith("tcp://127.0.0.1:") for w in workers), workers


def test_a_dead_worker_is_retried_once_else_its_runs_fail(short_study, tmp_path, monkeypatch):
    """Run 1's worker dies on the first attempt only; run 7's on every attempt."""
    marker = tmp_path / "killed-once"
    monkeypatch.setenv(FAULT_ENV, f"1:{marker},7:always")
    spec = load_study(short_study)
    res = run_study(spec, tmp_path / "out", workers=2)
    rows = {r["run_id"]: r for r in read_results(tmp_path / "out" / RESULTS).to_pylist()}
    assert sorted(rows) == list(range(8))
    assert marker.exists()
    for i in (0, 1, 2):  # chunk of run 1: retried, then fine
        assert rows[i]["status"] == "ok" and rows[i]["attempt"] == 2, rows[i]
    for i in (6, 7):  # chunk of run 7: died twice
        assert rows[i]["status"] == "failed" and "worker died" in rows[i]["error"], rows[i]
        assert rows[i]["attempt"] == 2
    for i in (3, 4, 5):
        assert rows[i]["status"] == "ok"
    assert res.n_failed == 2
    monkeypatch.delenv(FAULT_ENV)
    run_study(spec, tmp_path / "ref")
    ref = {r["run_id"]: r for r in _table(tmp_path / "ref")}
    for i in range(6):
        got = {k: v for k, v in rows[i].items() if k not in VOLATILE + ("attempt",)}
        assert got == {k: v for k, v in ref[i].items() if k != "attempt"}


def _cli(*args: str) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen(
        [sys.executable, "-m", "hilbench", *args], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


def test_resume_after_a_kill_at_a_random_moment(short_study, tmp_path):
    t0 = time.monotonic()
    p = _cli("study", str(short_study), "--out", str(tmp_path / "full"), "--no-report")
    assert p.wait(timeout=600) == 0, p.stderr.read()
    full_s = time.monotonic() - t0
    rng = random.Random()
    delay = rng.uniform(0.2, 0.95) * full_s
    p = _cli("study", str(short_study), "--out", str(tmp_path / "cut"), "--no-report")
    time.sleep(delay)
    p.send_signal(signal.SIGKILL)
    p.wait(timeout=60)
    print(f"killed after {delay:.2f} s of a {full_s:.2f} s study")
    cut = read_results(tmp_path / "cut" / RESULTS)
    before = [] if cut is None else cut.column("run_id").to_pylist()
    assert len(before) == len(set(before))
    p = _cli("study", str(short_study), "--out", str(tmp_path / "cut"), "--resume", "--no-report")
    out, err = p.communicate(timeout=600)
    assert p.returncode == 0, err
    assert f"{len(before)} already done" in out
    assert _table(tmp_path / "cut") == _table(tmp_path / "full")


def test_resume_refuses_a_changed_study(short_study, tmp_path):
    spec = load_study(short_study)
    run_study(spec, tmp_path / "out")
    with pytest.raises(Exception, match="use --resume"):
        run_study(spec, tmp_path / "out")
    text = short_study.read_text().replace("seed: 3", "seed: 4")
    short_study.write_text(text)
    with pytest.raises(Exception, match="study file changed"):
        run_study(load_study(short_study), tmp_path / "out", resume=True)


@pytest.mark.parametrize(
    "change, message",
    [
        (
            {"parameters": {"ep_brake.inlet_valve.orifice.diametr_m": {"low": 0.002, "high": 0.003}}},
            "ep_brake.inlet_valve.orifice.diametr_m: unknown key",
        ),
        (
            {"parameters": {"ep_brake.inlet_valve.orifice.diameter_m": {"low": 0.003, "high": 0.003}}},
            "parameters.ep_brake.inlet_valve.orifice.diameter_m: empty range",
        ),
        ({"metrics": ["stopping_distanse_m"]}, "metrics[0]: unknown metric 'stopping_distanse_m' (expected one of:"),
        (
            {"parameters": {"ep_brake.inlet_valve.orifice.diameter_m": {"low": -0.002, "high": 0.003}}},
            "parameters.ep_brake.inlet_valve.orifice.diameter_m = -0.002",
        ),
        ({"design": {"kind": "latin"}}, "design.kind: expected one of grid, list, lhs, sobol, saltelli, morris"),
    ],
)
def test_bad_study_is_one_line_exit_2_before_any_run(tmp_path, capsys, change, message):
    data = {
        "scenario": str(SCEN / "emergency_80kmh.yaml"),
        "design": {"kind": "lhs", "samples": 4, "seed": 1},
        "parameters": {"scenario.initial_speed_kmh": {"low": 15, "high": 20}},
        "metrics": ["stopping_distance_m"],
    }
    data.update(change)
    study = write_study(tmp_path / "bad.yaml", **data)
    rc = main(["study", str(study), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert rc == 2
    assert len(err.strip().splitlines()) == 1, err
    assert message in err
    assert "Traceback" not in err
    assert not (tmp_path / "out" / RESULTS).exists()


def test_kept_run_is_regenerated_exactly(short_study, tmp_path, capsys):
    rc = main(["study", str(short_study), "--out", str(tmp_path / "out"), "--keep", "5", "--keep", "failed"])
    assert rc == 0
    row = read_results(tmp_path / "out" / RESULTS).to_pylist()[5]
    folder = tmp_path / "out" / "runs" / "run-000005"
    # the folder's override files give the table's run again, bit for bit
    sc = load_scenario(folder / "study.scenario.yaml")
    again = ClosedLoopRun(sc)
    again.run()
    spec = load_study(short_study)
    figures, _ = run_figures(again.recording(), sc, spec.metrics, None)
    assert figures == {m: row[m] for m in spec.metrics}
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["stopped"] and summary["stopping_distance_m"] == pytest.approx(row["stopping_distance_m"], rel=0.01)
    assert (folder / "report.html").is_file() and (folder / "signals.csv").is_file()
    page = (tmp_path / "out" / "report.html").read_text()
    assert "runs/run-000005/report.html" in page
    assert "Results summary" in page
    assert "study short: 8 runs (0 failed, 0 already done)" in capsys.readouterr().out
