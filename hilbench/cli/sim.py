"""``hilbench sim SCENARIO.yaml [SCENARIO.yaml ...] --out DIR``: offline simulation, faster than real time.

One scenario: DIR is its session folder.  Several: every scenario is loaded and checked
first, then each runs into ``DIR/<scenario name>`` under a progress bar (stderr), with its
summary line (stdout); the exit code is the worst of the reports' exit codes.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

__all__ = ["add_parser", "summary_line", "print_above", "check_requirements", "check_jobs"]


def add_parser(subparsers: Any) -> None:
    p = subparsers.add_parser(
        "sim",
        help="simulate scenarios offline and write session folders",
        description="Run SCENARIO.yaml with a fixed-step integrator until standstill or its time limit; "
        "write DIR/signals.csv, DIR/summary.json, DIR/config.resolved.yaml and the brake test report "
        "(DIR/report.html, DIR/verdicts.xml); the exit code is 1 when a requirement fails.  With several "
        "scenarios each goes to DIR/<scenario name> (all are checked before the first runs), under a "
        "progress bar on stderr; the exit code is the worst of the runs'.",
    )
    p.add_argument("scenarios", type=Path, nargs="+", metavar="SCENARIO.yaml")
    p.add_argument(
        "--out",
        type=Path,
        required=True,
        metavar="DIR",
        help="session folder (created); with several scenarios the parent of one folder each",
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
        "--jobs",
        type=int,
        default=1,
        metavar="N",
        help="several scenarios: run N at a time in worker processes (default 1)",
    )
    p.add_argument(
        "--config",
        type=Path,
        default=None,
        metavar="CONFIG",
        help="one scenario: this configuration instead of the scenario's config (e.g. DIR/calibrated.yaml)",
    )
    p.add_argument(
        "--uncertainty",
        type=Path,
        default=None,
        metavar="CALIBRATION.json",
        help="one scenario: propagate the fitted covariance of hilbench calibrate to the summary "
        "metrics by sampling (DIR/uncertainty.json; a 95 %% band per metric)",
    )
    p.add_argument("--samples", type=int, default=40, metavar="N", help="--uncertainty: runs (default 40)")
    p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks")
    p.set_defaults(func=_run)


def _fmt(v: Any, spec: str) -> str:
    return "n/a" if v is None else format(v, spec)


def summary_line(s: dict[str, Any], out: Path | str) -> str:
    """The one-line stop summary of a session (what ``hilbench sim`` prints)."""
    stop = (
        f"stop {_fmt(s['stopping_distance_m'], '.1f')} m in {_fmt(s['stopping_time_s'], '.2f')} s"
        if s["stopped"]
        else f"no standstill within {s['time_limit_s']:g} s"
    )
    return (
        f"{s['scenario']}: {s['mode']} {s['load_case']}, v0 {_fmt(s['initial_speed_m_s'], '.2f')} m/s, {stop}, "
        f"a_m {_fmt(s['mean_deceleration_m_s2'], '.3f')} m/s², t_e {_fmt(s['equivalent_response_time_s'], '.2f')} s, "
        f"jerk {_fmt(s['max_jerk_m_s3'], '.2f')} m/s³ -> {out}"
    )


def print_above(bar: Any, text: str) -> None:
    """Print ``text`` on stdout without mixing it into a progress bar redrawn on the same terminal."""
    if bar.tty:
        bar.stream.write("\r\x1b[K")
        bar.stream.flush()
    print(text, flush=True)


def check_requirements(path: Path | None) -> None:
    """Load the requirements file now, so a bad one stops before any run (exit 2)."""
    from hilbench.report.build import DEFAULT_REQUIREMENTS
    from hilbench.report.requirements import load_requirements

    load_requirements(DEFAULT_REQUIREMENTS if path is None else path)


def check_jobs(n: int) -> None:
    from hilbench.errors import ConfigError

    if n < 1:
        raise ConfigError(f"--jobs: expected an integer >= 1, got {n}")


def _run(args: argparse.Namespace) -> int:
    if len(args.scenarios) > 1:
        if args.config is not None or args.uncertainty is not None:
            from hilbench.errors import ConfigError

            raise ConfigError("--config/--uncertainty: expected a single scenario")
        return _run_many(args)
    from hilbench.sim.session import run_loaded

    if args.uncertainty is not None:
        from hilbench.calibrate.outputs import load_calibration

        load_calibration(args.uncertainty)  # a bad file stops before the run
    if not args.no_report:
        check_requirements(args.requirements)  # a bad file stops before the run (exit 2)
    s = run_loaded(_scenario(args), args.out, scenario_file=str(args.scenarios[0]))
    print(summary_line(s, args.out))
    if args.uncertainty is not None:
        _uncertainty(args)
    if args.no_report:
        return 0
    from hilbench.report import write_report

    r = write_report(args.out, args.requirements)
    print(r.line())
    return int(r.exit_code)


def _scenario(args: argparse.Namespace) -> Any:
    import dataclasses

    from hilbench.errors import ConfigError
    from hilbench.sim.scenario import load_scenario

    sc = load_scenario(args.scenarios[0])
    if args.config is None:
        return sc
    if not args.config.is_file():
        raise ConfigError(f"{args.config}: --config: file not found")
    return dataclasses.replace(sc, config=str(args.config.resolve()))


def _uncertainty(args: argparse.Namespace) -> None:
    from hilbench.calibrate.uncertainty import UNCERTAINTY_JSON, propagate

    u = propagate(args.scenarios[0], args.config, args.uncertainty, args.out, samples=args.samples)
    print(
        f"uncertainty: {u['samples']} runs sampling {', '.join(u['sampled_parameters'])} from "
        f"{args.uncertainty} -> {args.out / UNCERTAINTY_JSON}"
    )
    for m, b in u["metrics"].items():
        lo, hi = b["band95"]
        print(f"  {m}: {b['median']:.4g} (95 % band {lo:.4g} … {hi:.4g})")
    if u["not_sampled_not_identifiable"]:
        print(f"  not sampled (not identifiable, spread unknown): {', '.join(u['not_sampled_not_identifiable'])}")


def _run_many(args: argparse.Namespace) -> int:
    from hilbench.errors import ConfigError
    from hilbench.report.live import ProgressBar
    from hilbench.sim.batch import BatchJob, folder_name, run_batch, signal_exit_code, validate_scenario
    from hilbench.sim.scenario import load_scenario

    check_jobs(args.jobs)
    if not args.no_report:
        check_requirements(args.requirements)
    jobs: list[BatchJob] = []
    seen: dict[str, Path] = {}
    for i, path in enumerate(args.scenarios):
        sc = load_scenario(path)
        name = folder_name(sc.name)
        if name in seen:
            raise ConfigError(
                f"{path}: name: expected a name no other scenario of this run has (each goes to "
                f"DIR/<name>), got {sc.name!r} as {seen[name]} does"
            )
        seen[name] = path
        validate_scenario(sc)
        jobs.append(BatchJob(i, str(path), str(args.out / name)))
    rc = 0
    with ProgressBar(len(jobs), "sim", sys.stderr, unit="run") as bar:
        for o in run_batch(
            jobs,
            requirements=None if args.no_report else args.requirements,
            report=not args.no_report,
            n_procs=args.jobs,
        ):
            print_above(bar, summary_line(o.summary, o.folder))
            if o.report_line:
                print(o.report_line, flush=True)
            rc = max(rc, o.exit_code)
            bar.update()
            if (sig := signal_exit_code(o.summary)) is not None:
                return sig
    return rc
