"""``hilbench check [CONFIG]``: validate the bench DBC against the config, print the bus load."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hilbench.paths import DEFAULT_CONFIG

if TYPE_CHECKING:
    from hilbench.protocol import layout as lay
    from hilbench.system import SystemParams


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = subparsers.add_parser(
        "check",
        help="validate the bench DBC against the config and print the bus load",
        description="Check nodes, required messages and signals, units, E2E protection, senders and value "
        "ranges (against the model's physical ranges) of the configured DBC, then print the "
        "worst-case bus load of the session's frame set at the configured bitrate; exit code 2 when it exceeds "
        "bus.max_bus_load.",
    )
    p.add_argument(
        "config",
        type=Path,
        nargs="?",
        default=DEFAULT_CONFIG,
        help="configuration YAML (default: the embedded configs/default.yaml)",
    )
    p.add_argument(
        "--max-speed-kmh",
        type=float,
        default=None,
        metavar="V",
        help="also check the axle-speed signals cover 0..V km/h",
    )
    p.set_defaults(func=_handle)


def _handle(args: argparse.Namespace) -> int:
    from hilbench.protocol import layout as lay
    from hilbench.runtime.bench import load_bench
    from hilbench.system import load_system
    from hilbench.transport.config import BCU_NAMES

    v = None if args.max_speed_kmh is None else args.max_speed_kmh / 3.6
    bench = load_bench(args.config, max_speed_m_s=v)
    cfg = bench.bus
    dbc = bench.dbc
    roles = " ".join(
        f"{n}={'master+' if n == cfg.blending_master else ''}{cfg.role(n)}"
        f"{'+controller-only' if n in cfg.controller_only else ''}"
        for n in BCU_NAMES
    )
    loads = [
        (title, lay.active_bus_load(dbc, layout, cfg.bitrate))
        for title, layout in (
            ("session frame set", bench.layout),
            ("with the valve test", _with_valve_test(bench.layout)),
        )
    ]
    for title, load in loads:
        if load.load > cfg.max_bus_load:
            raise bench.setup.error(  # named at the bitrate: the file that set the bus up
                "bitrate",
                f"bus load, {title}: {load.load * 100:.1f} % worst case at "
                f"{cfg.bitrate} bit/s, expected at most {cfg.max_bus_load * 100:g} % (bus.max_bus_load; "
                "raise the bitrate or the cycle times)",
            )
    print(f"{args.config}: OK")
    print(f"DBC {dbc.path} (sha256 {dbc.sha256[:12]}): {len(dbc.messages)} messages, nodes {' '.join(dbc.nodes)}")
    print(f"bus: {cfg.interface} {cfg.channel} at {cfg.bitrate} bit/s; {roles}")
    print(
        f"motor cars {', '.join(map(str, bench.motor_cars))}; command source {cfg.command_source}; "
        f"safe state {cfg.safe_state}; stale after {cfg.stale_after_cycles} cycle times"
    )
    for line in sheet_lines(load_system(args.config)):
        print(line)
    print(
        f"safe state electric brake: {cfg.safe_state_electric}; E2E max delta counter {cfg.e2e_max_delta_counter}; "
        f"live-bus guard {cfg.guard_window_s:g} s"
    )
    print(
        "freshness (stale, and the node alarmed, after): "
        + ", ".join(f"{m} {lim * 1e3:g} ms" for m, lim in _freshness(bench).items())
    )
    for title, load in loads:
        print(
            f"bus load, {title}: {load.load * 100:.1f} % worst case "
            f"({load.load_no_stuffing * 100:.1f} % without stuff bits), {load.frames_per_s:.0f} frames/s, "
            f"{load.bits_per_s / 1e3:.1f} kbit/s of {cfg.bitrate / 1e3:g}"
        )
    return 0


def _freshness(bench: Any) -> dict[str, float]:
    """Freshness limit (s) per supervised message, as the PC's supervision uses it."""
    cfg = bench.bus
    out = {}
    for name in sorted(bench.dbc.messages):
        info = bench.dbc.messages[name]
        if "PC" in info.receivers and info.cycle_s > 0:
            out[name] = cfg.stale_cycles(name) * info.cycle_s
    return out


def _with_valve_test(layout: lay.BenchLayout) -> lay.BenchLayout:
    from dataclasses import replace

    return replace(layout, valve_test=True)


def sheet_lines(system: SystemParams) -> list[str]:
    """The BCU sheet against the plant, per bogie: force-gain ratio (1.00 = exact), return springs,
    car masses and the electric force per reported unit."""
    from hilbench.system import NOMINAL_SHOE_SPEED_KMH, brake_chain, gain_ratios, plant_chain

    ratios = gain_ratios(system)
    sheet, plant = brake_chain(system), plant_chain(system.train)
    gains = " ".join(f"B{b}={r:.3f}" for b, (r, _, _) in enumerate(ratios, 1))
    springs = " ".join(f"B{b}={fp:.0f}/{fs:.0f}" for b, (_, fp, fs) in enumerate(ratios, 1))
    masses = " ".join(
        f"car{k}={p.mass_aw0_kg / s.mass_aw0_kg:.3f}" for k, (p, s) in enumerate(zip(plant.cars, sheet.cars), 1)
    )
    return [
        f"BCU sheet vs plant, force gain plant/sheet at {NOMINAL_SHOE_SPEED_KMH:g} km/h "
        f"(1.00 = the BCU knows its train exactly): {gains}",
        f"  return spring at the working stroke plant/sheet, N: {springs}",
        f"  car mass AW0 plant/sheet: {masses}; electric rail force per reported unit plant "
        f"{plant.ebrake_rail_per_reported:.3f}, sheet {sheet.ebrake_rail_per_reported:.3f}",
    ]
