"""``hilbench report DIR [--requirements FILE] [--compare DIR2 ...]``.

Writes DIR/report.html and DIR/verdicts.xml (JUnit); with ``--compare`` also
DIR/compare.html overlaying DIR and every DIR2.  Exit code 1 if any criterion of
DIR failed, 2 for a missing folder or a bad requirements file, else 0.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any


def add_parser(subparsers: Any) -> None:
    p: argparse.ArgumentParser = subparsers.add_parser(
        "report",
        help="brake test report (HTML + JUnit verdicts) from a session folder",
        description="Compute brake metrics from a session folder (sim, run, replay --resim), judge them "
        "against a requirements file and write DIR/report.html and DIR/verdicts.xml.",
    )
    p.add_argument("dir", metavar="DIR", type=Path, help="session folder")
    p.add_argument(
        "--requirements",
        metavar="FILE",
        type=Path,
        default=None,
        help="requirements YAML (default: configs/requirements/default.yaml)",
    )
    p.add_argument(
        "--compare",
        metavar="DIR2",
        type=Path,
        nargs="+",
        default=[],
        help="other session folders to overlay in DIR/compare.html (parameter study)",
    )
    p.add_argument(
        "--dbc", metavar="FILE", type=Path, default=None, help="DBC for message cycle times missing from timing.json"
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from hilbench.folder_lock import lock_folder
    from hilbench.report.build import COMPARE_HTML, write_comparison, write_report

    if not args.dir.is_dir():
        result = write_report(args.dir, args.requirements, dbc=args.dbc)  # the one-line "not found" error
    else:
        with lock_folder(args.dir):  # not while a session is writing the folder
            result = write_report(args.dir, args.requirements, dbc=args.dbc)
    for s in result.inputs:
        if s.status != "ok":
            print(f"hilbench: report: {s.name}: {s.status}{': ' + s.detail if s.detail else ''}")
    for v in result.verdicts:
        if v.status in ("fail", "marginal"):
            print(f"{v.status.upper():8s} {v.criterion}: {v.message}")
    print(result.line())
    if args.compare:
        out = write_comparison([args.dir, *args.compare], args.dir / COMPARE_HTML, args.requirements)
        print(f"comparison {out}")
    return result.exit_code
