"""``hilbench run --scenario VALVE_TEST.yaml``: the bench PWM valve test as a CAN session."""

from __future__ import annotations

import argparse
import dataclasses
import json
import signal
from pathlib import Path

__all__ = ["run_valve_session"]


def run_valve_session(args: argparse.Namespace) -> int:
    from hilbench.errors import ConfigError, SessionFault
    from hilbench.runtime.bench import load_bench
    from hilbench.runtime.session import TIMING_JSON, Session
    from hilbench.runtime.valve_session import (
        REPORT_HTML,
        finish_valve_session,
        valve_test_spec,
    )
    from hilbench.sim import valve_test as vt

    sc, _, _ = vt.load_valve_test_scenario(args.scenario, args.config)
    if args.bogies:
        bad = [b for b in args.bogies if not 1 <= b <= 6]
        if bad:
            raise ConfigError(f"--bogie: expected a bogie number 1..6, got {bad[0]}")
        try:
            sc = dataclasses.replace(sc, bogies=tuple(dict.fromkeys(args.bogies)))
        except ValueError as e:
            raise ConfigError(f"--bogie: {e}") from None
    config = args.config if args.config is not None else Path(args.scenario).parent / sc.config
    bench = load_bench(config, valve_test=True, max_speed_m_s=0.0)
    spec = valve_test_spec(sc, bench, scenario_file=str(args.scenario))
    lockstep = args.lockstep if args.lockstep is not None else len(bench.bus.emulated) == 6
    out = args.out if args.out is not None else Path("runs") / sc.name
    from hilbench.folder_lock import lock_folder

    with lock_folder(out):  # held across the session and its report, as for a stop session
        session = Session(bench, spec, lockstep=lockstep, out_dir=out, trace_format=args.trace_format, force=args.force)
        s = session.run()
        names, data = session.samples.columns()
        if not args.no_report:
            s = finish_valve_session(out, names, data, sc, bench)
    timing = json.loads((out / TIMING_JSON).read_text())
    print(
        f"{sc.name}: valve test over CAN ({s['session']}) on {bench.bus.interface}:{bench.bus.channel}, "
        f"bogies {', '.join(map(str, sc.bogies))}, {len(s['bus']['emulated'])} emulated BCU(s)"
    )
    for b, d in (s.get("valve_test") or {}).get("per_bogie", {}).items():
        first = d["pulses"][0] if d["pulses"] else None
        t90 = d["time_to_90pct_supply_s"]
        print(
            f"bogie {b}: {d['n_pulses']} pulses, final BC {d['final_bc_pressure_kpa']:.0f} kPa(g), 90 % of supply "
            f"after {'n/a' if t90 is None else f'{t90:.2f}'} s"
            + (
                f"; pulse 1: step {first['v2_step_kpa']:.0f} kPa, hold sag {first['hold_decay_kpa']:.1f} kPa"
                if first
                else ""
            )
        )
    print(
        f"{timing['cycles']} cycles in {timing['wall_time_s']:.2f} s wall ({timing['real_time_factor']:.1f}× real "
        f"time), {timing['overruns']} overruns -> {out}" + ("" if args.no_report else f" ({REPORT_HTML})")
    )
    if s["interrupted"]:
        print(f"interrupted by {s['interrupted']}: the session folder holds everything up to that cycle")
        return 128 + int(signal.Signals[s["interrupted"]])
    if s["verdict"] != "pass":
        raise SessionFault(f"{s['verdict']} (see {out / 'summary.json'})")
    return 0
