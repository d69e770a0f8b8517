"""Issue 12 items 1-3: SIGINT/SIGTERM at seeded random moments of a ``hilbench run`` process.

Half the moments are spread over the whole life of the process (interpreter start-up,
loading, the cycle loop, the write-out), as measured on an uninterrupted run of the same
scenario; the other half over the session itself (from its first file to a little past the
loop's measured wall time), where the loop and the write-out are.
Each trial: exit code 128 + signal (or killed by the signal's default action when it came
before ``main`` installed the handler: then nothing was written), every file parses, the
rows are the first rows of the uninterrupted run, and no provisional summary, temporary
file or lock is left behind.
"""

from __future__ import annotations

import json
import random
import signal
import time

import pytest
from recording_checks import (
    check_folder,
    hilbench,
    same_prefix,
    short_scenario,
    signals_rows,
)

TRIALS = 6


@pytest.mark.timeout(900)
def test_signals_at_random_moments(tmp_path):
    short = short_scenario(tmp_path)
    for attempt in ("warm-up", "timed"):  # the first may compile the kernels (cache keyed on the sources)
        t0 = time.monotonic()
        ref = hilbench(
            "run", "--no-live", "--no-report", "--out", str(tmp_path / attempt), "--scenario", str(short), cwd=tmp_path
        )
        _, err = ref.communicate(timeout=300)
        wall = time.monotonic() - t0
        assert ref.returncode == 0, err
    reference = signals_rows(tmp_path / "timed" / "signals.csv")
    loop_wall = json.loads((tmp_path / "timed" / "timing.json").read_text())["wall_time_s"]
    assert reference == signals_rows(tmp_path / "warm-up" / "signals.csv")  # lock-step: deterministic
    rng = random.Random(2026)
    phases = []
    for trial in range(TRIALS):
        sig = rng.choice((signal.SIGINT, signal.SIGTERM))
        out = tmp_path / f"t{trial}"
        proc = hilbench("run", "--no-live", "--no-report", "--out", str(out), "--scenario", str(short), cwd=tmp_path)
        if trial % 2 == 0:  # anywhere in the process's life
            time.sleep(rng.uniform(0.0, 1.1 * wall))
        else:  # in the session: from its first file to a little past the loop's measured wall time
            delay = rng.uniform(0.0, 1.2 * loop_wall)
            while not (out / "trace.log").exists() and proc.poll() is None:
                time.sleep(0.01)
            time.sleep(delay)
        sent = proc.poll() is None
        if sent:
            proc.send_signal(sig)
        _, err = proc.communicate(timeout=300)
        assert "Traceback" not in err, err
        if not sent:
            assert proc.returncode == 0
            phases.append("after the end")
            continue
        if proc.returncode == -sig:  # before main() installed the handler: the default action, nothing written
            assert not out.exists()
            phases.append("interpreter start")
            continue
        assert proc.returncode in (128 + sig, 0), (trial, sig, proc.returncode, err)
        if proc.returncode == 0:  # the signal was delivered as the process was exiting
            phases.append("exit")
            continue
        if not out.exists():
            phases.append("loading")
            continue
        found = check_folder(out)
        s = found["summary"]
        assert not s.get("provisional"), "a signal left the provisional summary"
        same_prefix(found["rows"], reference)
        if s["interrupted"] is None:  # it arrived during the write-out: the run itself had finished
            assert s["complete"] and len(found["rows"]) == len(reference)
            phases.append("write-out")
        else:
            assert s["interrupted"] == signal.Signals(sig).name and s["complete"] is False
            phases.append("loop" if found["rows"] else "session start-up")
    print(f"reference run {wall:.1f} s wall ({loop_wall:.1f} s session); signals arrived in: {', '.join(phases)}")
