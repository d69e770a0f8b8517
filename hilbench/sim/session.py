"""One ``hilbench sim`` session: scenario → runner → session folder.

The scenario's brake kind names its runner class (``RUNNER = "module:Class"``).  A runner is
constructed with the scenario (it loads the config sections it needs; config errors surface
here, before anything is written) and offers ``run(stop)`` and ``recording()`` (a
:class:`~hilbench.sim.recording.SimRecording` of everything so far) plus a ``mode`` string.
The folder is locked (``DIR/.lock``) for the run; ``config.resolved.yaml`` and a provisional
``summary.json`` (``provisional: true``, ``complete: false``) are written before the run
starts; the rest in ``finally`` (signals only set the stop flag, also while the files are
written), so an error, Ctrl-C or SIGTERM still leaves complete files.
"""

from __future__ import annotations

import logging
import os
from pathlib import Path
from typing import Any

from hilbench import __version__
from hilbench.config.resolved import resolve_config
from hilbench.errors import HilbenchError
from hilbench.folder_lock import lock_folder
from hilbench.interrupt import Interrupted, StopFlag, stop_on_signals
from hilbench.sim.outputs import RESOLVED_CONFIG, SUMMARY_JSON, write_session, write_summary_json, write_text_atomic
from hilbench.sim.scenario import Scenario, load_scenario, resolve_object
from hilbench.sim.summary import summarize

__all__ = ["run_scenario", "run_loaded"]

log = logging.getLogger(__name__)


def run_scenario(scenario_path: str | Path, out_dir: str | Path) -> dict[str, Any]:
    """Load and run ``scenario_path``; write ``out_dir``; return the summary.

    :raises ConfigError: bad scenario or config (nothing is written).
    """
    return run_loaded(load_scenario(scenario_path), out_dir, scenario_file=str(scenario_path))


def run_loaded(scenario: Scenario, out_dir: str | Path, *, scenario_file: str = "") -> dict[str, Any]:
    resolved = resolve_config(scenario.config_path)
    runner = resolve_object(type(scenario.brake).RUNNER)(scenario)
    flag = StopFlag()
    with lock_folder(out_dir), stop_on_signals(flag):
        summary = _run(scenario, runner, resolved, flag, Path(out_dir), scenario_file)
    if not summary.get("stopped"):
        log.warning("%s: no standstill within %g s", scenario.name, scenario.time_limit_s)
    return summary


def _provisional(scenario: Scenario, resolved: Any, out: Path, scenario_file: str) -> None:
    try:
        for name in ("report.html", "verdicts.xml"):
            (out / name).unlink(missing_ok=True)
        write_text_atomic(out / RESOLVED_CONFIG, resolved.text)
        write_summary_json(
            out / SUMMARY_JSON,
            {
                "provisional": True,
                "complete": False,
                "interrupted": None,
                "error": None,
                "verdict": "incomplete: the run is going on (or was killed before its end)",
                "scenario": scenario.name,
                "scenario_file": scenario_file,
                "pid": os.getpid(),
                "config_file": str(scenario.config_path),
                "config_hash": resolved.sha256,
                "hilbench_version": __version__,
            },
        )
    except OSError as e:
        raise HilbenchError(f"{e.filename or out}: cannot write session output ({e.strerror})") from e


def _run(
    scenario: Scenario, runner: Any, resolved: Any, flag: StopFlag, out_dir: Path, scenario_file: str
) -> dict[str, Any]:
    error: str | None = None
    summary: dict[str, Any] = {}
    try:
        _provisional(scenario, resolved, out_dir, scenario_file)
        runner.run(flag)
    except Interrupted as e:  # a second Ctrl-C (escape hatch): the folder is still written
        flag.request(e.name)
    except BaseException as e:
        error = f"{type(e).__name__}: {e}"
        raise
    finally:
        flag.escape = False  # a signal from here on only sets the flag: the files get finished
        rec = runner.recording()
        summary = summarize(rec)
        summary.update(rec.meta)
        summary.update(
            scenario=scenario.name,
            scenario_file=scenario_file,
            brake_kind=type(scenario.brake).KIND,
            load_case=scenario.load_case,
            gradient_permille=scenario.gradient_permille,
            adhesion=scenario.adhesion,
            time_limit_s=scenario.time_limit_s,
            complete=error is None and not flag.requested,
            interrupted=flag.reason,
            error=error,
            config_file=str(scenario.config_path),
            config_hash=resolved.sha256,
            hilbench_version=__version__,
        )
        write_session(out_dir, names=rec.names, data=rec.data, summary=summary, resolved_config=resolved.text)
    return summary
