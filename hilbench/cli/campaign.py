"""``hilbench campaign CAMPAIGN.yaml --out DIR``: the type-test matrix on the study engine.

Load cases × initial speeds × brake modes × rail conditions (:mod:`hilbench.study.campaign`),
each run judged against the requirements; ``DIR/results.parquet`` (verdict, counts, worst
margin per criterion), ``DIR/campaign.html`` (pass/marginal/fail matrix, worst margin per
requirement) and ``DIR/report.html`` (the study report).  Exit code 1 when a run fails a
requirement, 2 for a bad campaign file.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

__all__ = ["add_parser"]


def add_parser(subparsers: Any) -> None:
    p = subparsers.add_parser(
        "campaign",
        help="type-test campaign: load cases x speeds x brake modes x rail conditions, with verdicts",
        description="Run the type-test matrix of CAMPAIGN.yaml on the study engine; write DIR/results.parquet, "
        "DIR/campaign.html (pass/marginal/fail matrix, worst margin per requirement) and DIR/report.html.  "
        "Exit code 1 when a run fails a requirement, 2 for a bad campaign file.",
    )
    p.add_argument("campaign", type=Path, metavar="CAMPAIGN.yaml")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="campaign folder (created)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--workers", type=int, metavar="N", help="run on a Dask LocalCluster of N worker processes")
    g.add_argument("--scheduler", metavar="ADDRESS", help="run on an existing Dask cluster, e.g. tcp://host:8786")
    p.add_argument("--resume", action="store_true", help="continue an interrupted campaign in DIR")
    p.add_argument(
        "--keep",
        action="append",
        default=[],
        metavar="failed|RUN_ID",
        help="full session folders (signals.csv, brake test report) for these runs into DIR/runs/",
    )
    p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from hilbench.cli.study import check_cluster_args, parse_keep
    from hilbench.errors import ConfigError
    from hilbench.study.campaign import load_campaign, write_campaign_page
    from hilbench.study.engine import run_study
    from hilbench.study.keep import keep_runs
    from hilbench.study.report import write_study_report
    from hilbench.study.results import RESULTS, read_results

    keep = parse_keep(args.keep)
    if any(k.startswith("best:") for k in keep):
        raise ConfigError("--keep best:N: a campaign has no objectives (use failed or run ids)")
    check_cluster_args(args.workers)
    c = load_campaign(args.campaign)
    res = run_study(c.study, args.out, workers=args.workers, scheduler=args.scheduler, resume=args.resume)
    table = read_results(args.out / RESULTS)
    kept = keep_runs(c.study, args.out, table, keep) if keep else {}
    page = write_campaign_page(c, args.out, table, kept)
    write_study_report(c.study, args.out, table, kept)
    rows = table.to_pylist()
    n = {st: sum(r.get("verdict") == st for r in rows) for st in ("pass", "marginal", "fail")}
    errors = sum(r["status"] != "ok" for r in rows)
    print(
        f"campaign {c.study.name}: {len(rows)} runs ({n['pass']} pass, {n['marginal']} marginal, {n['fail']} fail, "
        f"{errors} errors) in {res.wall_s:.1f} s -> {page}"
    )
    return 1 if n["fail"] or errors else 0
