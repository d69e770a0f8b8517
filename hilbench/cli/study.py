"""``hilbench study STUDY.yaml --out DIR [--workers N | --scheduler ADDRESS] [--resume] [--keep ...]``.

Runs a parameter study (:mod:`hilbench.study`): the study file is validated whole before the
first run (exit 2 with one line naming the file and key); the runs go in chunks through the
batched closed-loop kernel, locally on all cores or on a Dask cluster, into
``DIR/results.parquet`` as chunks finish; then ``DIR/report.html`` and the kept run folders.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path
from typing import Any

from hilbench.errors import ConfigError

__all__ = ["add_parser", "check_cluster_args", "parse_keep"]

_KEEP = re.compile(r"^(best:\d+|failed|\d+)$")


def add_parser(subparsers: Any) -> None:
    p = subparsers.add_parser(
        "study",
        help="parameter study: thousands of variants in batches, results in a Parquet table",
        description="Run STUDY.yaml (base scenario, parameters with a design, metrics, optional objectives and "
        "constraints) into DIR/results.parquet (one row per run, appended as chunks finish) and DIR/report.html "
        "(sensitivity, scatter matrices, Pareto front, feasible region, best runs).  Locally on all cores by "
        "default; --workers N starts a Dask LocalCluster, --scheduler ADDRESS uses an existing Dask cluster.  "
        "Exit code 2 for a bad study file (before any run).",
    )
    p.add_argument("study", type=Path, metavar="STUDY.yaml")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="study folder (created)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--workers", type=int, metavar="N", help="run on a Dask LocalCluster of N worker processes")
    g.add_argument("--scheduler", metavar="ADDRESS", help="run on an existing Dask cluster, e.g. tcp://host:8786")
    p.add_argument("--resume", action="store_true", help="continue an interrupted study in DIR (skips finished runs)")
    p.add_argument(
        "--keep",
        action="append",
        default=[],
        metavar="best:N|failed|RUN_ID",
        help="write a full session folder (signals.csv, report) for these runs into DIR/runs/, "
        "regenerated from their parameters (repeatable)",
    )
    p.add_argument("--no-report", action="store_true", help="do not write DIR/report.html")
    p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks")
    p.set_defaults(func=_run)


def parse_keep(items: list[str]) -> list[str]:
    for k in items:
        if not _KEEP.match(k):
            raise ConfigError(f"--keep {k}: expected best:N, failed or a run id")
    return items


def check_cluster_args(workers: int | None) -> None:
    if workers is not None and workers < 1:
        raise ConfigError(f"--workers {workers}: expected an integer >= 1")


def _run(args: argparse.Namespace) -> int:
    from hilbench.study.keep import keep_runs
    from hilbench.study.spec import load_study

    keep = parse_keep(args.keep)
    check_cluster_args(args.workers)
    spec = load_study(args.study)
    if any(k.startswith("best:") for k in keep) and not spec.objectives:
        raise ConfigError(f"--keep best:N: {spec.path} has no objectives: to rank the runs by")
    return run_and_report(
        spec,
        args.out,
        workers=args.workers,
        scheduler=args.scheduler,
        resume=args.resume,
        keep=keep,
        report=not args.no_report,
        keep_fn=keep_runs,
    )


def run_and_report(
    spec: Any,
    out: Path,
    *,
    workers: int | None,
    scheduler: str | None,
    resume: bool,
    keep: list[str],
    report: bool,
    keep_fn: Any,
    title: str = "study",
) -> int:
    from hilbench.study.engine import run_study
    from hilbench.study.results import RESULTS, read_results

    res = run_study(spec, out, workers=workers, scheduler=scheduler, resume=resume)
    table = read_results(out / RESULTS)
    kept = keep_fn(spec, out, table, keep) if keep else {}
    page = None
    if report and table is not None:
        from hilbench.study.report import write_study_report

        page = write_study_report(spec, out, table, kept)
    rate = res.sim_s / res.wall_s if res.wall_s > 0 else float("nan")
    print(
        f"{title} {spec.name}: {res.n_new} runs ({res.n_failed} failed, {res.n_resumed} already done) in "
        f"{res.wall_s:.1f} s, {res.sim_s:.0f} s of stops simulated ({rate:.0f}x real time) -> "
        f"{out / RESULTS}" + (f", {page}" if page else "")
    )
    return 0
