"""``hilbench run [CONFIG] [--scenario S] [--realtime|--lockstep] [--out DIR]``: a CAN session."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from hilbench.paths import SCENARIO_DIR

__all__ = ["add_parser", "DEFAULT_SCENARIO", "EXIT_OPERATOR_STOP"]

EXIT_OPERATOR_STOP = 5
"""Exit code of a session the operator ended with the live view's key q (a normal end)."""

DEFAULT_SCENARIO = SCENARIO_DIR / "ep_compound_45kmh.yaml"


def add_parser(subparsers: Any) -> None:
    p = subparsers.add_parser(
        "run",
        help="run a bench session: train model on the PC side, BCUs over CAN (emulated or real)",
        description="Run the PC side of the bench (train model at 1 kHz, TCU emulation, frame exchange every "
        "cycle) against six BCUs over CAN, emulated in this process or external (bus.nodes).  Without "
        "arguments: the EP compound stop from 45 km/h on the in-process virtual bus with six emulated BCUs, "
        "in lock-step.  Writes DIR/trace.log, signals.csv, summary.json, timing.json, config.resolved.yaml and "
        "the brake test report (report.html, verdicts.xml).  Exit codes: 0, 1 a requirement failed, 2 bad input, "
        "3 bus, 4 supervision fault (safe state), 5 stopped by the operator (key q), 128+N signal N.",
    )
    p.add_argument(
        "config",
        type=Path,
        nargs="?",
        default=None,
        help="configuration YAML (default: the scenario's config, else configs/default.yaml)",
    )
    p.add_argument(
        "--scenario",
        type=Path,
        default=DEFAULT_SCENARIO,
        metavar="S",
        help=f"scenario YAML with a driver_demand brake (default: the embedded scenarios/{DEFAULT_SCENARIO.name})",
    )
    mode = p.add_mutually_exclusive_group()
    mode.add_argument(
        "--lockstep",
        dest="lockstep",
        action="store_true",
        default=None,
        help="virtual time: advance a cycle only when every BCU answered it (default when every "
        "BCU is emulated in this process)",
    )
    mode.add_argument(
        "--realtime",
        dest="lockstep",
        action="store_false",
        help="wall-clock cycles on absolute deadlines (default with external BCUs)",
    )
    p.add_argument(
        "--out", type=Path, default=None, metavar="DIR", help="session folder (default: runs/<scenario name>)"
    )
    p.add_argument(
        "--trace-format",
        choices=("log", "asc", "blf"),
        default=None,
        help="CAN trace format (default: bus.trace_format)",
    )
    p.add_argument(
        "--no-live",
        action="store_true",
        help="no live view (default: an ANSI dashboard on a terminal, one plain line per second "
        "otherwise; in real time the keys r, 1-7, +/-, e, q act as a driver's brake controller)",
    )
    p.add_argument(
        "--requirements",
        type=Path,
        metavar="FILE",
        help="requirements for the report's verdicts (default configs/requirements/default.yaml)",
    )
    p.add_argument(
        "--no-report",
        action="store_true",
        help="do not write report.html/verdicts.xml (the exit code then ignores verdicts)",
    )
    p.add_argument(
        "--bogie",
        dest="bogies",
        type=int,
        action="append",
        default=None,
        metavar="N",
        help="valve-test scenario: test bogie N (repeat; default: the scenario's bogies)",
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="live bus: send even if another node already sends one of the session's IDs",
    )
    p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks")
    p.set_defaults(func=_run)


def _fmt(v: Any, spec: str) -> str:
    return "n/a" if v is None else format(v, spec)


def _run(args: argparse.Namespace) -> int:
    from hilbench.cli.sim import check_requirements
    from hilbench.runtime.bench import load_bench
    from hilbench.runtime.command import run_spec
    from hilbench.runtime.session import Session
    from hilbench.sim.scenario import load_scenario
    from hilbench.sim.valve_test import is_valve_test_file

    if is_valve_test_file(args.scenario):
        from hilbench.cli.valve_session import run_valve_session

        return run_valve_session(args)
    scenario = load_scenario(args.scenario)
    config = args.config if args.config is not None else scenario.config_path
    bench = load_bench(config, max_speed_m_s=scenario.initial_speed_kmh / 3.6)
    spec = run_spec(scenario, bench.control, scenario_file=str(args.scenario))
    if not args.no_report:
        check_requirements(args.requirements)  # a bad file stops before the session (exit 2)
    lockstep = args.lockstep if args.lockstep is not None else len(bench.bus.emulated) == 6
    out = args.out if args.out is not None else Path("runs") / scenario.name
    live = None
    if not args.no_live:
        import dataclasses
        import sys

        from hilbench.runtime.live_link import LiveLink, OperatorOverride

        d = bench.control.demand
        override = OperatorOverride(spec.command, d.service_decel_max_m_s2, d.service_steps, d.emergency_decel_m_s2)
        spec = dataclasses.replace(spec, command=override)
        session_ref: list[Session] = []
        live = LiveLink(
            override,
            lambda reason: session_ref[0].flag.request(reason),
            stream=sys.stderr,
            keys=(not lockstep) and sys.stdin.isatty(),
        )
    from hilbench.folder_lock import lock_folder

    with lock_folder(out):  # held across the session and its report (one line and exit 3 if taken)
        session = Session(
            bench, spec, lockstep=lockstep, out_dir=out, trace_format=args.trace_format, live=live, force=args.force
        )
        if live is not None:
            session_ref.append(session)
        s = session.run()
        return _finish(args, bench, out, s)


def _finish(args: argparse.Namespace, bench: Any, out: Path, s: dict[str, Any]) -> int:
    import json

    from hilbench.errors import SessionFault
    from hilbench.report.live import alarm_text
    from hilbench.runtime.session import OPERATOR_STOP, TIMING_JSON

    timing = json.loads((out / TIMING_JSON).read_text())
    stop = (
        f"stop {_fmt(s['stopping_distance_m'], '.1f')} m from brake initiation in {_fmt(s['stopping_time_s'], '.2f')} s"
        if s["stopped"]
        else "no standstill"
    )
    n_emu = len(s["bus"]["emulated"])
    print(
        f"{s['scenario']}: {s['session']} on {bench.bus.interface}:{bench.bus.channel}, {n_emu} emulated BCU(s), "
        f"{s['mode']} {s['load_case']}, v0 {_fmt(s['initial_speed_m_s'], '.2f')} m/s, {stop}, "
        f"a_m {_fmt(s['mean_deceleration_m_s2'], '.3f')} m/s²"
    )
    print(
        f"{timing['cycles']} cycles in {timing['wall_time_s']:.2f} s wall ({timing['real_time_factor']:.1f}× real "
        f"time; kernels compiled or loaded in {timing.get('warm_up_s', 0.0):.1f} s before the first cycle), "
        f"{timing['overruns']} overruns, bus load {s['bus']['bus_load_worst_case'] * 100:.1f} % -> {out}"
    )
    for a in s["supervision"]["alarms"]:
        print(f"ALARM {alarm_text(a)}")
    signalled = s["interrupted"] not in (None, OPERATOR_STOP)
    if signalled:
        import signal

        print(f"interrupted by {s['interrupted']}: the session folder holds everything up to that cycle")
        return 128 + int(signal.Signals[s["interrupted"]])
    rc = 0
    if not args.no_report:
        from hilbench.report import write_report

        r = write_report(out, args.requirements, dbc=bench.dbc.path)
        print(r.line())
        rc = r.exit_code
    if s["verdict"] != "pass":
        raise SessionFault(f"{s['verdict']} (see {out / 'summary.json'})")
    if s["interrupted"] == OPERATOR_STOP:
        print(
            f"stopped by the operator at t = {timing['simulated_time_s']:.2f} s: the folder and the "
            f"report are complete up to then (exit code {EXIT_OPERATOR_STOP})"
        )
        return EXIT_OPERATOR_STOP
    return rc
