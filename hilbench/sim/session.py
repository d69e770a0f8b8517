"""One ``hilbench sim`` session: scenario → runner → session folder.

The scenario's brake kind names its runner class (``RUNNER = "module:Class"``).  A runner is
constructed with the scenario (it loads the config sections it needs; config errors surface
here, before anything is written) and offers ``run(stop)`` and ``recording()`` (a
:class:`~hilbench.sim.recording.SimRecording` of everything so far) plus a ``mode`` string.
The folder is written in ``finally``, so an error or Ctrl-C still leaves complete files.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

from hilbench import __version__
from hilbench.config.resolved import resolve_config
from hilbench.interrupt import StopFlag, stop_on_signals
from hilbench.sim.outputs import write_session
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
    error: str | None = None
    summary: dict[str, Any] = {}
    try:
        with stop_on_signals(flag):
            runner.run(flag)
    except BaseException as e:
        error = f"{type(e).__name__}: {e}"
        raise
    finally:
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
    if not summary.get("stopped"):
        log.warning("%s: no standstill within %g s", scenario.name, scenario.time_limit_s)
    return summary
