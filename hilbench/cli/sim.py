"""``hilbench sim SCENARIO.yaml --out DIR``: offline simulation, faster than real time."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

__all__ = ["add_parser"]


def add_parser(subparsers: Any) -> None:
    p = subparsers.add_parser(
        "sim",
        help="simulate a scenario offline and write a session folder",
        description="Run SCENARIO.yaml with a fixed-step integrator until standstill or its time limit; "
        "write DIR/signals.csv, DIR/summary.json, DIR/config.resolved.yaml and the brake test report "
        "(DIR/report.html, DIR/verdicts.xml); the exit code is 1 when a requirement fails.",
    )
    p.add_argument("scenario", type=Path, metavar="SCENARIO.yaml")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="session folder (created)")
    p.add_argument("--requirements", type=Path, metavar="FILE",
                   help="requirements for the report's verdicts (default configs/requirements/default.yaml)")
    p.add_argument("--no-report", action="store_true",
                   help="do not write report.html/verdicts.xml (the exit code then ignores verdicts)")
    p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks")
    p.set_defaults(func=_run)


def _fmt(v: Any, spec: str) -> str:
    return "n/a" if v is None else format(v, spec)


def _run(args: argparse.Namespace) -> int:
    from hilbench.sim.session import run_scenario

    s = run_scenario(args.scenario, args.out)
    stop = (f"stop {_fmt(s['stopping_distance_m'], '.1f')} m in {_fmt(s['stopping_time_s'], '.2f')} s"
            if s["stopped"] else f"no standstill within {s['time_limit_s']:g} s")
    print(f"{s['scenario']}: {s['mode']} {s['load_case']}, v0 {_fmt(s['initial_speed_m_s'], '.2f')} m/s, {stop}, "
          f"a_m {_fmt(s['mean_deceleration_m_s2'], '.3f')} m/s², t_e {_fmt(s['equivalent_response_time_s'], '.2f')} s, "
          f"jerk {_fmt(s['max_jerk_m_s3'], '.2f')} m/s³ -> {args.out}")
    if args.no_report:
        return 0
    from hilbench.report import write_report

    r = write_report(args.out, args.requirements)
    print(r.line())
    return r.exit_code
