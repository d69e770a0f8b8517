"""``hilbench check [CONFIG]``: validate the bench DBC against the config, print the bus load."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hilbench.paths import DEFAULT_CONFIG
from hilbench.units import P_ATM_PA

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
    system = load_system(args.config)
    for line in sheet_lines(system) + fail_safe_lines(system):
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


def emergency_targets_kpa_g(system: SystemParams, loads: list[float]) -> list[list[float]]:
    """Per load fraction (0 = AW0, 1 = AW3, by the sheet's load-weighing points), per bogie: the
    BCU's emergency target, kPa(g), from its own kernel on its packed sheet at the nominal shoe μ
    (speed unknown)."""
    from hilbench.control.bcu import emergency_target_pa, load_weighed_mass_kg
    from hilbench.control.pack import pack_control
    from hilbench.system import brake_chain

    chain = brake_chain(system)
    pc = pack_control(system.control, chain)
    out = []
    for x in loads:
        row = []
        for b in range(len(chain.bogies)):
            car = chain.cars[b // 2]
            air_pa = car.air_spring_aw0_pa + x * (car.air_spring_aw3_pa - car.air_spring_aw0_pa)
            m = load_weighed_mass_kg(pc, b // 2, air_pa)
            row.append((emergency_target_pa(pc, b, m, -1.0) - P_ATM_PA) * 1e-3)
        out.append(row)
    return out


def fail_safe_lines(system: SystemParams) -> list[str]:
    """What a bogie brakes with when its BCU goes silent (``ep_brake.fail_safe``: the relay valve's
    load-weighed pressure) against the BCU's own emergency target, AW0 and AW3; a line naming
    every bogie and load where the fail-safe brakes less than emergency, with the shortfall in
    brake force (the force above the return spring)."""
    fs = system.ep_brake.fail_safe
    if fs is None:
        return ["fail-safe (BCU silent): none configured, the PC holds a silent BCU's last pressure"]
    from hilbench.system import brake_chain

    chain = brake_chain(system)
    # both are linear in the load, the target capped: look along the load range
    loads = [n / 100.0 for n in range(101)]
    targets = emergency_targets_kpa_g(system, loads)
    ends = ((0, fs.pressure_aw0_kpa_g, targets[0]), (3, fs.pressure_aw3_kpa_g, targets[-1]))
    lines = [
        "fail-safe (BCU silent: relay valve, load-weighed) vs the BCU's emergency target, kPa(g): "
        + "; ".join(f"AW{aw} {p:g} vs " + " ".join(f"B{b}={t:.0f}" for b, t in enumerate(row, 1))
                    for aw, p, row in ends)
    ]  # fmt: skip
    short = []
    for x, row in zip(loads, targets):
        p_fs = fs.pressure_aw0_kpa_g + x * (fs.pressure_aw3_kpa_g - fs.pressure_aw0_kpa_g)
        for b, (t, rig) in enumerate(zip(row, chain.bogies), 1):
            if p_fs < t - 0.5:
                net = max(p_fs * 1e3 * rig.piston_area_m2 - rig.return_spring_n, 0.0)
                need = t * 1e3 * rig.piston_area_m2 - rig.return_spring_n
                short.append((1.0 - net / need, b, x, p_fs, t))
    if short:
        worst = max(short)
        bogies = sorted({b for _, b, _, _, _ in short})
        lo, hi = min(x for _, _, x, _, _ in short), max(x for _, _, x, _, _ in short)
        lines.append(
            f"  WARNING: a silent BCU brakes its bogie less than emergency on B{', B'.join(map(str, bogies))} "
            f"at load {lo * 100:.0f}–{hi * 100:.0f} % of AW0→AW3; worst B{worst[1]} at "
            f"{worst[2] * 100:.0f} %: {worst[3]:.0f} against {worst[4]:.0f} kPa(g), {worst[0] * 100:.0f} % less brake "
            "force (ep_brake.fail_safe.pressure_aw0_kpa_g / pressure_aw3_kpa_g)"
        )
    return lines
