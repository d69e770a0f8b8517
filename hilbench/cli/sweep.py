"""``hilbench sweep SCENARIO.yaml --set KEY.PATH=V1,V2,... [--set ...] --out DIR``: the quick form of a study.

The cartesian product of the ``--set`` values is a grid study (``DIR/sweep.study.yaml``) run by
the study engine (batched kernel, ``DIR/results.parquet``; ``--jobs N`` > 1: a Dask LocalCluster
of N workers); then every run is kept as a session (closed loop or model only, as the scenario
says) in ``DIR/<name>=<value>,...`` with its report, under a progress bar; then
``DIR/sweep.csv`` (one row per run) and ``DIR/compare.html`` (curves overlaid).  Every
combination is written as override files and checked by the strict loader before the first
run: a bad key path or value is one line ``FILE: key.path: ...`` and exit code 2.
"""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path
from typing import Any

__all__ = ["add_parser"]


def add_parser(subparsers: Any) -> None:
    p = subparsers.add_parser(
        "sweep",
        help="parameter study: one simulated session per combination of --set values",
        description="Run SCENARIO.yaml once per combination of the --set values (cartesian product) through the "
        "study engine into DIR/results.parquet, and keep each run in DIR/<name>=<value>,... with its report; then write DIR/sweep.csv (swept values, stopping distance, mean "
        "deceleration, t_e, jerk, BC build-up of bogie 3, verdict counts) and DIR/compare.html.  KEY.PATH is a key "
        "path of the scenario's config (train..., ep_brake..., control...) or scenario.KEY of the scenario file.  "
        "Exit code: 1 when a run fails a requirement, 2 for a bad key path or value (before any run).",
    )
    p.add_argument("scenario", type=Path, metavar="SCENARIO.yaml")
    p.add_argument(
        "--set",
        dest="sets",
        action="append",
        default=[],
        required=True,
        metavar="KEY.PATH=V1,V2,...",
        help="e.g. ep_brake.inlet_valve.orifice.diameter_m=0.002,0.003 or scenario.initial_speed_kmh=40,60 "
        "(repeat for more axes)",
    )
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="sweep folder (created)")
    p.add_argument(
        "--requirements",
        type=Path,
        metavar="FILE",
        help="requirements for the verdicts (default configs/requirements/default.yaml)",
    )
    p.add_argument(
        "--jobs",
        type=int,
        default=1,
        metavar="N",
        help="worker processes: the batched runs on a Dask LocalCluster of N workers, the kept sessions N at a time (default 1)",
    )
    p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from hilbench.cli.sim import check_jobs, check_requirements
    from hilbench.folder_lock import lock_folder
    from hilbench.study.sweep import parse_set

    check_jobs(args.jobs)
    axes = [parse_set(s) for s in args.sets]
    check_requirements(args.requirements)
    with lock_folder(args.out):  # one sweep per folder (each run also locks its own)
        return _sweep(args, axes)


def _sweep(args: argparse.Namespace, axes: list[Any]) -> int:
    from hilbench.cli.sim import print_above, summary_line
    from hilbench.interrupt import deferred
    from hilbench.report.build import COMPARE_HTML, write_comparison
    from hilbench.report.live import ProgressBar
    from hilbench.sim.batch import Outcome, run_batch, signal_exit_code
    from hilbench.study.engine import run_study
    from hilbench.study.results import RESULTS
    from hilbench.study.sweep import SWEEP_CSV, plan_runs, sweep_spec, write_sweep_csv

    spec = sweep_spec(args.scenario, axes, args.out, requirements=args.requirements, jobs=args.jobs)
    runs = plan_runs(spec, axes, args.out)
    outcomes: dict[int, Outcome] = {}
    rc = 0
    try:
        _drop_stale_results(spec, args.out)
        # every combination through the study engine (batched kernel, DIR/results.parquet) ...
        run_study(
            spec,
            args.out,
            workers=None if args.jobs == 1 else args.jobs,
            resume=True,
            progress=sys.stderr,
            local_parallel=False,
        )
        # ... then every run kept: its session folder regenerated from its parameters, with its report
        with ProgressBar(len(runs), "sweep", sys.stderr, unit="run") as bar:
            for o in run_batch([r.job() for r in runs], requirements=args.requirements, n_procs=args.jobs):
                outcomes[o.index] = o
                print_above(bar, summary_line(o.summary, o.folder))
                rc = max(rc, o.exit_code)
                bar.update()
                if (sig := signal_exit_code(o.summary)) is not None:
                    rc = sig
                    break
    except KeyboardInterrupt as e:  # a signal during the batched runs (the sessions stop cleanly by themselves)
        rc = 128 + int(getattr(e, "signum", signal.SIGINT))
    finally:
        with deferred():
            csv_path = write_sweep_csv(args.out / SWEEP_CSV, axes, runs, outcomes)
    done = [r.folder for r in runs if r.index in outcomes]
    if rc < 128:
        page = write_comparison(done, args.out / COMPARE_HTML, args.requirements)
        fails = sum(1 for o in outcomes.values() if o.exit_code)
        print(
            f"sweep: {len(done)} runs ({fails} with a failed requirement) -> {csv_path}, {args.out / RESULTS}, {page}"
        )
    else:
        print(f"sweep: interrupted after {len(done)} of {len(runs)} runs -> {csv_path}")
    return rc


def _drop_stale_results(spec: Any, out: Path) -> None:
    """An earlier, different sweep's table in DIR is replaced (as its sweep.csv is); the same sweep's
    is resumed.  A study's table (another study file) is never touched: the engine refuses it."""
    import json

    from hilbench.study.engine import STUDY_JSON, study_digest
    from hilbench.study.results import RESULTS

    try:
        meta = json.loads((out / STUDY_JSON).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return
    if meta.get("study") == spec.path and meta.get("digest") != study_digest(spec):
        for part in (out / RESULTS).glob("part-*.parquet"):
            part.unlink()
