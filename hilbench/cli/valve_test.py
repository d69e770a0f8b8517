"""``hilbench valve-test SCENARIO.yaml --out DIR``: bench PWM valve test of one EP unit."""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

logger = logging.getLogger(__name__)


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = subparsers.add_parser(
        "valve-test",
        help="PWM valve test of one EP brake unit (bench mode, no train motion)",
        description="Run a PWM valve test (e.g. configs/scenarios/pwm_valve_test.yaml) and write "
        "DIR/signals.csv, DIR/summary.json, DIR/config.resolved.yaml and DIR/valve_test.png.",
    )
    p.add_argument("scenario", type=Path, help="valve-test scenario YAML")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="output directory")
    p.add_argument(
        "--config",
        type=Path,
        default=None,
        metavar="CONFIG",
        help="configuration instead of the scenario's config (e.g. DIR/calibrated.yaml)",
    )
    p.add_argument("--no-plot", action="store_true", help="skip the PNG plot")
    p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks")
    p.set_defaults(func=_handle)


def _handle(args: argparse.Namespace) -> int:
    from hilbench.folder_lock import lock_folder
    from hilbench.interrupt import deferred
    from hilbench.sim.valve_test import load_valve_test_scenario, run_valve_test, write_outputs

    scenario, params, resolved = load_valve_test_scenario(args.scenario, args.config)
    with lock_folder(args.out):
        result = run_valve_test(scenario, params)  # an interrupt here: nothing written, exit 128 + signal
        with deferred():  # a signal during the write-out only ends the command after it
            paths = write_outputs(result, args.out, resolved, plot=not args.no_plot)
    s = result.summary
    first = s["pulses"][0] if s["pulses"] else None
    print(
        f"{s['scenario']}: {s['n_pulses']} pulses, final BC {s['final_bc_pressure_kpa']:.0f} kPa(g), "
        f"90 % of supply after {_fmt(s['time_to_90pct_supply_s'])} s"
    )
    if first is not None:
        print(
            f"pulse 1: V1 {first['v1_at_0_2_s_kpa']:.0f} kPa(g) at 0.2 s with V2 {first['v2_at_0_2_s_kpa']:.0f}, "
            f"step {first['v2_step_kpa']:.0f} kPa, hold sag {first['hold_decay_kpa']:.1f} kPa"
        )
    for path in paths:
        print(f"wrote {path}")
    return 0


def _fmt(v: float | None) -> str:
    return "n/a" if v is None else f"{v:.2f}"
