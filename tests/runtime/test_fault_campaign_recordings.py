"""Issue 12, "Recordings are never lost" (items 1-4): lock-step, deterministic.

A signal is sent by the process to itself (``os.kill``) at a chosen point of a verb run
in-process, so it arrives exactly there (Python runs the handler at the next bytecode):
start-up, inside the loop, during the write-out.  Every case asserts the exit code
(128 + signal) and that every file of the folder parses and matches its summary.  The
SIGKILL bound is checked on a snapshot of the folder taken inside the loop at seeded
cycles: what is on disk at that instant is exactly what SIGKILL would leave (signals.csv
and the trace are written with ``os.write`` from the process's own buffers, nothing else
is buffered), so the rows and frames missing from it are the loss.
"""

from __future__ import annotations

import gc
import os
import random
import shutil
import signal
import subprocess
import sys
import time

import pytest
from recording_checks import check_folder, same_prefix, short_scenario, signals_rows

import hilbench.cli.main as cli
from hilbench.folder_lock import LOCK_NAME, lock_folder
from hilbench.paths import ROOT, SCENARIO_DIR
from hilbench.runtime import session as session_mod
from hilbench.runtime.bench import load_bench
from hilbench.runtime.command import run_spec
from hilbench.runtime.session import Session
from hilbench.sim.scenario import load_scenario

SIGS = [signal.SIGINT, signal.SIGTERM]


def kill_self(sig: int) -> None:
    os.kill(os.getpid(), sig)
    for _ in range(100):  # the handler runs at one of the next bytecodes
        pass


@pytest.fixture(scope="module")
def short(tmp_path_factory):
    return short_scenario(tmp_path_factory.mktemp("scenario"))


def run_cli(*args: str) -> int:
    return cli.main(["run", "--no-live", "--no-report", *args])


# --- item 1: Ctrl-C during start-up is never swallowed ----------------------------------------


class _SwallowsInterrupts:
    """Like numba's cache callback: the handler's KeyboardInterrupt raised in here is only
    printed ("Exception ignored in ...") by the interpreter, never propagated."""

    def __del__(self) -> None:
        kill_self(signal.SIGINT)


def test_a_swallowed_start_up_interrupt_still_ends_the_session(short, tmp_path, monkeypatch):
    from hilbench.runtime import bench as bench_mod

    real = bench_mod.load_bench

    def load(*a, **k):  # start-up, before the session: the handler raises KeyboardInterrupt here
        b = real(*a, **k)
        obj = _SwallowsInterrupts()
        del obj  # ... inside __del__: the interpreter swallows it
        gc.collect()
        return b

    monkeypatch.setattr(bench_mod, "load_bench", load)
    swallowed = []
    monkeypatch.setattr(sys, "unraisablehook", lambda u: swallowed.append(u.exc_type))
    out = tmp_path / "out"
    rc = run_cli("--out", str(out), "--scenario", str(short))
    assert swallowed and issubclass(swallowed[0], KeyboardInterrupt)  # really swallowed where it was raised
    assert rc == 130  # ... and still ends the session (before: rc 0, complete: true, the whole profile sent)
    found = check_folder(out)
    assert found["summary"]["interrupted"] == "SIGINT" and found["summary"]["complete"] is False
    assert found["rows"] == [] and found["timing"]["cycles"] == 0  # not one cycle ran


# --- item 2: every verb, a signal at start-up, in the loop, in the write-out ----------------


@pytest.mark.parametrize("sig", SIGS, ids=lambda s: signal.Signals(s).name)
@pytest.mark.parametrize("where", ["start-up", "loop", "write-out"])
def test_run_signal_anywhere(where, sig, short, tmp_path, monkeypatch):
    if where == "start-up":
        real_w = session_mod.PcNode.warm_up
        monkeypatch.setattr(session_mod.PcNode, "warm_up", lambda self: (real_w(self), kill_self(sig))[0])
    elif where == "loop":
        real_s = Session._step
        monkeypatch.setattr(
            Session, "_step", lambda self, k, d: (kill_self(sig) if k == 37 else None, real_s(self, k, d))[1]
        )
    else:
        real_r = Session._write
        monkeypatch.setattr(Session, "_write", lambda self, e: (kill_self(sig), real_r(self, e))[1])
    out = tmp_path / "out"
    assert run_cli("--out", str(out), "--scenario", str(short)) == 128 + sig
    found = check_folder(out)
    s = found["summary"]
    assert s["interrupted"] == signal.Signals(sig).name or where == "write-out"
    if where == "loop":
        assert len(found["rows"]) == 38 and not s["complete"]  # the cycle it arrived in is finished
    if where == "start-up":
        assert found["rows"] == []


@pytest.mark.parametrize("where", ["loop", "write-out"])
def test_sim_signal(where, tmp_path, monkeypatch):
    """SIGTERM inside the sim loop gave complete: false but exit code 0."""
    from hilbench.sim import closed_loop, outputs

    if where == "loop":
        real = closed_loop.ClosedLoopRun.run
        monkeypatch.setattr(
            closed_loop.ClosedLoopRun, "run", lambda self, stop: (kill_self(signal.SIGTERM), real(self, stop))[1]
        )
    else:
        real_w = outputs.write_signals_csv

        def write(path, names, data):
            kill_self(signal.SIGTERM)
            real_w(path, names, data)

        monkeypatch.setattr(outputs, "write_signals_csv", write)
    out = tmp_path / "sim"
    rc = cli.main(["sim", str(SCENARIO_DIR / "ep_compound_45kmh.yaml"), "--out", str(out), "--no-report"])
    assert rc == 143
    s = check_folder(out, run=False)["summary"]
    assert (s["interrupted"] == "SIGTERM") == (where == "loop")
    assert len(signals_rows(out / "signals.csv")) >= 1


def test_sweep_signal_between_runs(tmp_path, monkeypatch):
    from hilbench.sim import batch

    real = batch.run_job
    calls = []

    def job(j, req, report=True):
        calls.append(j)
        if len(calls) == 2:
            kill_self(signal.SIGTERM)
        return real(j, req, report)

    monkeypatch.setattr(batch, "run_job", job)
    out = tmp_path / "sweep"
    rc = cli.main(
        [
            "sweep",
            str(SCENARIO_DIR / "ep_compound_45kmh.yaml"),
            "--set",
            "scenario.initial_speed_kmh=20,25,30",
            "--out",
            str(out),
        ]
    )
    assert rc == 143
    lines = (out / "sweep.csv").read_text().splitlines()
    assert len(lines) == 2  # header + the one finished run; the interrupted one stopped before writing
    assert not list(out.rglob("*.tmp")) and not list(out.rglob(LOCK_NAME))


def test_valve_test_signal_in_write_out(tmp_path, monkeypatch):
    from hilbench.sim import valve_test  # the verb imports write_outputs from here when it runs

    real = valve_test.write_outputs
    monkeypatch.setattr(valve_test, "write_outputs", lambda *a, **k: (kill_self(signal.SIGINT), real(*a, **k))[1])
    out = tmp_path / "vt"
    assert cli.main(["valve-test", str(SCENARIO_DIR / "pwm_valve_test.yaml"), "--out", str(out)]) == 130
    check_folder(out, run=False)
    assert (out / "valve_test.png").read_bytes().endswith(b"IEND\xaeB`\x82")  # a whole PNG


def test_replay_decode_signal_keeps_a_whole_partial_and_no_half_output(tmp_path, monkeypatch, capsys):
    """SIGTERM at a flush: exit 143, nothing under the output's own name, and ``d.csv.partial``
    (named on stderr) a whole CSV: its header and complete rows, the first rows of the full
    decode (issue 12 item 2; issue 14: what was decoded is kept, never half a file)."""
    import csv

    from hilbench.replay import sinks

    session = ROOT / "tests" / "data" / "traces"
    trace = next(p for p in sorted(session.rglob("*.log")))
    real = sinks.CsvRows.flush

    def flush(self):
        kill_self(signal.SIGTERM)
        real(self)

    monkeypatch.setattr(sinks.CsvRows, "flush", flush)
    out = tmp_path / "d.csv"
    assert cli.main(["replay", str(trace), "--decode", "--out", str(out)]) == 143
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.csv.partial"]  # no half d.csv
    assert "d.csv.partial" in capsys.readouterr().err
    with open(tmp_path / "d.csv.partial", newline="") as f:
        kept = list(csv.reader(f))
    monkeypatch.undo()
    full_out = tmp_path / "full" / "d.csv"
    full_out.parent.mkdir()
    assert cli.main(["replay", str(trace), "--decode", "--out", str(full_out)]) == 0
    with open(full_out, newline="") as f:
        full = list(csv.reader(f))
    assert len(kept) >= 1 and kept == full[: len(kept)]


def test_report_signal_keeps_old_report_whole(short, tmp_path, monkeypatch):
    from hilbench.report import build

    out = tmp_path / "out"
    assert run_cli("--out", str(out), "--scenario", str(short)) == 0
    assert cli.main(["report", str(out)]) in (0, 1)
    before = (out / "report.html").read_bytes()
    real = build.render_report
    monkeypatch.setattr(build, "render_report", lambda page: (real(page), kill_self(signal.SIGTERM))[0])
    assert cli.main(["report", str(out)]) == 143
    assert (out / "report.html").read_bytes() == before  # the old one, whole (the new one never half-written)
    check_folder(out)


# --- item 3: SIGKILL loses at most the last flush interval -----------------------------------


def test_sigkill_loss_bound_on_snapshots(short, tmp_path):
    """Snapshots at seeded cycles: rows/frames on disk miss at most flush_every_cycles cycles."""
    scenario = load_scenario(short)
    bench = load_bench(scenario.config_path, max_speed_m_s=scenario.initial_speed_kmh / 3.6)
    spec = run_spec(scenario, bench.control, scenario_file=str(short))
    n_flush = bench.bus.flush_every_cycles
    rng = random.Random(12)
    at = sorted(rng.sample(range(150), 12))
    out = tmp_path / "out"
    snaps = {}

    def plan(k, emulators):
        if k in at:  # start of cycle k: cycles 0..k-1 are done
            shutil.copytree(out, tmp_path / f"k{k}", ignore=shutil.ignore_patterns(LOCK_NAME))
            snaps[k] = tmp_path / f"k{k}"

    s = Session(bench, spec, lockstep=True, out_dir=out, fault_plan=plan)
    s.run()
    reference = signals_rows(out / "signals.csv")
    cmd_per_cycle = 1
    for k, snap in snaps.items():
        found = check_folder(snap)
        assert found["summary"]["provisional"] is True and found["summary"]["complete"] is False
        rows = found["rows"]
        same_prefix(rows, reference)
        lost = k - len(rows)
        assert 0 <= lost < n_flush, (k, len(rows))
        with open(snap / "trace.log") as f:
            cmds = sum(1 for line in f if " 100#" in line)
        assert cmds == len(rows) * cmd_per_cycle  # trace and signals flushed at the same cycle


@pytest.mark.timeout(400)
def test_sigkill_subprocess_files_parse(short, tmp_path):
    """Real SIGKILLs at seeded moments: every file parses and is a prefix of the uninterrupted run."""
    ref = tmp_path / "ref"
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "hilbench",
            "run",
            "--no-live",
            "--no-report",
            "--out",
            str(ref),
            "--scenario",
            str(short),
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env=dict(os.environ, PYTHONPATH=str(ROOT)),
        timeout=300,
    )
    assert p.returncode == 0, p.stderr
    reference = signals_rows(ref / "signals.csv")
    rng = random.Random(3)
    for trial in range(3):
        out = tmp_path / f"k{trial}"
        proc = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "hilbench",
                "run",
                "--no-live",
                "--no-report",
                "--out",
                str(out),
                "--scenario",
                str(short),
            ],
            cwd=tmp_path,
            env=dict(os.environ, PYTHONPATH=str(ROOT)),
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        deadline = time.monotonic() + 200
        while not (out / "trace.log").exists() and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.02)
        time.sleep(rng.uniform(0.0, 1.5))
        proc.kill()
        proc.wait(timeout=30)
        if not (out / "summary.json").exists():
            continue
        (out / LOCK_NAME).unlink(missing_ok=True)  # SIGKILL leaves the lock file (its flock is gone)
        found = check_folder(out)
        same_prefix(found["rows"], reference)
        if found["summary"].get("provisional"):
            with open(out / "trace.log") as f:
                assert sum(1 for line in f if " 100#" in line) == len(found["rows"])


# --- item 4: one session per folder ------------------------------------------------------------


def test_second_session_refuses_with_the_owner(short, tmp_path, capsys):
    out = tmp_path / "out"
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys, time\n"
            "from hilbench.folder_lock import lock_folder\n"
            f"with lock_folder({str(out)!r}):\n print('locked', flush=True)\n time.sleep(600)",
        ],
        env=dict(os.environ, PYTHONPATH=str(ROOT)),
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "locked"
        rc = run_cli("--out", str(out), "--scenario", str(short))
        err = capsys.readouterr().err.strip().splitlines()
        assert rc == 3
        assert len(err) == 1 and f"in use by PID {holder.pid}" in err[0] and str(out) in err[0]
        assert sorted(p.name for p in out.iterdir()) == [LOCK_NAME]  # nothing of the owner's was touched
        assert cli.main(["report", str(out)]) == 3  # no report from a folder being written
    finally:
        holder.kill()
        holder.wait()


def test_stale_lock_of_a_dead_pid_is_taken_over(short, tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    out = tmp_path / "out"
    out.mkdir()
    (out / LOCK_NAME).write_text(f"{dead.pid} hilbench run\n")
    assert run_cli("--out", str(out), "--scenario", str(short)) == 0
    assert not (out / LOCK_NAME).exists()
    check_folder(out)


def test_lock_is_reentrant_in_one_process(tmp_path):
    with lock_folder(tmp_path / "d") as d, lock_folder(d):
        assert (d / LOCK_NAME).read_text().split()[0] == str(os.getpid())
    assert not (tmp_path / "d").exists()  # created by the lock, nothing written: removed
