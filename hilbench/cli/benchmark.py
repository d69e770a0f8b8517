"""``hilbench benchmark`` (old name ``bench``, kept as an alias): real-time factors and per-step costs of the registered benchmarks."""

from __future__ import annotations

import argparse
from typing import Any

__all__ = ["add_parser"]


def add_parser(subparsers: Any) -> None:
    from hilbench.benchmarks import BENCHMARKS

    p = subparsers.add_parser(
        "benchmark",
        aliases=["bench"],
        help="print real-time factors and per-step costs (one core)",
        description="Time each registered benchmark on one pinned CPU core.  The JIT warm-up "
        "(compile or cache load) is reported separately from the timed runs.",
    )
    p.add_argument(
        "--only",
        action="append",
        choices=sorted(BENCHMARKS),
        metavar="NAME",
        help=f"run only this benchmark (repeatable): {', '.join(BENCHMARKS)}",
    )
    p.add_argument(
        "--sim-seconds",
        type=float,
        default=60.0,
        metavar="S",
        help="simulated time per timed run where a benchmark has no own length (default 60)",
    )
    p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    import datetime

    from hilbench import __version__
    from hilbench.benchmarks import BENCHMARKS, machine_line, pinned_to_one_core
    from hilbench.errors import HilbenchError
    from hilbench.sim.scenario import resolve_object

    if not args.sim_seconds > 0:
        raise HilbenchError(f"--sim-seconds: expected a value > 0, got {args.sim_seconds:g}")
    names = args.only or list(BENCHMARKS)
    with pinned_to_one_core() as cpu:
        where = f"pinned to CPU {cpu}" if cpu is not None else "not pinned"
        print(
            f"hilbench {__version__} benchmark, {datetime.date.today().isoformat()}, {machine_line()}, {where}",
            flush=True,
        )
        for name in names:
            print(resolve_object(BENCHMARKS[name])(args.sim_seconds).line(), flush=True)
    return 0
