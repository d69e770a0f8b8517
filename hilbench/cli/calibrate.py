"""``hilbench calibrate SCENARIO.yaml --record FILE ... --fit KEY.PATH[=LO:HI] ... --out DIR``."""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path
from typing import Any

__all__ = ["add_parser"]


def add_parser(subparsers: Any) -> None:
    p = subparsers.add_parser(
        "calibrate",
        help="fit model parameters to bench/field records (bounded least squares)",
        description="Fit the --fit parameters of SCENARIO.yaml's config (or scenario.KEY) to the records: "
        "signals.csv files, hilbench run session folders, CAN traces with a DBC, or YAML files of scalar field "
        "results.  Writes DIR/calibration.json (fitted values, standard errors, 95 %% intervals, correlation, "
        "what cannot be identified), DIR/calibrated.yaml (extends: the scenario's config with the fitted values) "
        "and DIR/calibration.html.  Exit code 0, 1 when the fit did not converge or a parameter is not "
        "identifiable, 2 for bad input (before any simulation).",
    )
    p.add_argument(
        "scenario",
        type=Path,
        nargs="?",
        metavar="SCENARIO.yaml",
        help="valve-test or sim scenario (default: scenario: of --calibration)",
    )
    p.add_argument(
        "--record",
        dest="records",
        action="append",
        default=[],
        type=Path,
        metavar="FILE",
        help="record: signals.csv, session folder, CAN trace (.log/.asc/.blf/...), field results .yaml",
    )
    p.add_argument(
        "--fit",
        dest="fits",
        action="append",
        default=[],
        metavar="KEY.PATH[=LO:HI]",
        help="parameter to fit, e.g. ep_brake.tube.diameter_m=0.002:0.004 (default bounds: start/4..4·start)",
    )
    p.add_argument(
        "--map",
        dest="maps",
        action="append",
        default=[],
        metavar="OURS=THEIRS[*F][+O]",
        help="record column THEIRS is our signal OURS (= THEIRS × F + O), for every --record",
    )
    p.add_argument(
        "--dbc",
        type=Path,
        default=None,
        metavar="FILE",
        help="DBC of CAN trace records (default: beside a session's summary.json, else the config's bus.dbc)",
    )
    p.add_argument(
        "--calibration",
        type=Path,
        default=None,
        metavar="FILE",
        help="calibration.yaml: records, fits, weights, windows of a repeatable study",
    )
    p.add_argument(
        "--config", type=Path, default=None, metavar="CONFIG", help="configuration instead of the scenario's config"
    )
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder (created)")
    p.add_argument("--jobs", type=int, default=1, metavar="N", help="simulations at a time (default 1)")
    p.add_argument("--loss", default=None, help="linear (default), soft_l1, huber, cauchy or arctan")
    p.add_argument(
        "--f-scale",
        type=float,
        default=None,
        metavar="S",
        help="robust loss: residual (in σ) where it softens (default 1)",
    )
    p.add_argument(
        "--max-simulations",
        type=int,
        default=None,
        metavar="N",
        help="evaluation budget (default 200); over it: calibration.json with converged: false, exit 1",
    )
    p.add_argument(
        "--diff-step",
        type=float,
        default=None,
        metavar="H",
        help="relative finite-difference step (default 1e-3 valve test, 1e-2 sim scenarios)",
    )
    p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    import time

    from hilbench.calibrate.fit import DEFAULT_BUDGET
    from hilbench.calibrate.run import calibrate, default_options, exit_code, prepare
    from hilbench.calibrate.study import RecordEntry, load_study
    from hilbench.cli.sim import check_jobs
    from hilbench.errors import ConfigError, HilbenchError

    t0 = time.perf_counter()
    check_jobs(args.jobs)
    study = load_study(args.calibration) if args.calibration is not None else None
    scenario = args.scenario or (study.scenario if study else None)
    if scenario is None:
        raise ConfigError("SCENARIO.yaml: expected a scenario file (or scenario: in --calibration)")
    opts = default_options(args.maps, args.dbc)
    records = list(study.records if study else ()) + [RecordEntry(r, opts) for r in args.records]
    fits = list(study.fits if study else ()) + list(args.fits)
    loss = args.loss or (study.loss if study and study.loss else "linear")
    f_scale = args.f_scale if args.f_scale is not None else (study.f_scale if study and study.f_scale else 1.0)
    budget = args.max_simulations or (study.max_simulations if study and study.max_simulations else DEFAULT_BUDGET)
    if budget < 1:
        raise ConfigError(f"--max-simulations: expected an integer >= 1, got {budget}")
    config = args.config or (study.config if study else None)
    cal = prepare(scenario, records, fits, args.out, config=config, loss=loss)
    t_ready = time.perf_counter()
    fit = calibrate(
        cal,
        args.out,
        loss=loss,
        f_scale=f_scale,
        jobs=args.jobs,
        budget=budget,
        diff_step=args.diff_step,
        command="hilbench calibrate " + shlex.join(sys.argv[2:]),
    )
    for i, p in enumerate(fit.params):
        se, ci = fit.se[i], fit.ci[i]
        if se is None:
            print(f"  {p.path}: start {p.start:.5g} -> NOT IDENTIFIABLE (left at its start value)")
        else:
            if not (ci is not None):
                raise HilbenchError("internal error: expected ci is not None")
            hit = f", at its {fit.bound_hit[i]} bound" if fit.bound_hit[i] else ""
            print(
                f"  {p.path}: start {p.start:.5g} -> {fit.x[i]:.5g} ± {se:.2g} (95 %: {ci[0]:.5g} … {ci[1]:.5g}){hit}"
            )
    for d in fit.not_identifiable:
        print(f"  not identifiable: {d['words']}")
    import json

    data = json.loads((args.out / "calibration.json").read_text())
    for rec in data["records"]:
        for c in rec["channels"]:
            print(f"  {Path(rec['record']).name}: {c['column']} residual RMS {c['rms']:.3g} ({c['samples']} samples)")
        for s in rec["scalars"]:
            print(
                f"  {Path(rec['record']).name}: {s['name']} measured {s['measured']:.4g}, simulated "
                f"{s['simulated']:.4g}"
            )
    state = "converged" if fit.converged else f"NOT converged: {fit.reason}"
    print(
        f"calibrate: {state} in {fit.simulations} simulations, {fit.wall_s:.1f} s wall for the fit with "
        f"{args.jobs} job(s) ({time.perf_counter() - t0:.1f} s end to end incl. loading, "
        f"{t_ready - t0:.1f} s of it checks and set-up) -> {args.out}"
    )
    return exit_code(fit)
