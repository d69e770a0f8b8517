"""``hilbench emulate --config CONFIG [--bcu N ...]``: BCU emulators as CAN nodes."""

from __future__ import annotations

import argparse
import logging
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

from hilbench.paths import DEFAULT_CONFIG

__all__ = ["add_parser"]

log = logging.getLogger(__name__)


def _bcu(text: str) -> str:
    name = text.upper() if text.upper().startswith("BCU") else f"BCU{text}"
    if name not in tuple(f"BCU{i}" for i in range(1, 7)):
        raise argparse.ArgumentTypeError(f"expected 1..6 or BCU1..BCU6, got {text!r}")
    return name


def add_parser(subparsers: Any) -> None:
    p = subparsers.add_parser(
        "emulate",
        help="run BCU emulators (controller + EP pneumatics) as nodes on the bench bus",
        description="Emulate BCUs on the configured bus, each the BCU kernels of `hilbench sim` plus one EP "
        "unit behind the DBC, stepped by the PC's PC_TrainCmd frame.  On SocketCAN (or any OS-level "
        "bus) several --bcu run as separate processes; on the in-process virtual bus they run in this "
        "process (useful only together with a session in the same process).",
    )
    p.add_argument("--config", type=Path, default=DEFAULT_CONFIG, help="configuration YAML (default: %(default)s)")
    p.add_argument("--bcu", type=_bcu, action="append", metavar="N",
                   help="BCU to emulate, 1..6 (repeatable; default: all six)")
    p.add_argument("--in-process", action="store_true", help="all BCUs in this process, one bus connection")
    p.add_argument("--max-cycles", type=int, default=None, metavar="N",
                   help="stop after N PC cycles (default: until Ctrl-C/SIGTERM)")
    p.add_argument("--force", action="store_true",
                   help="send even if another node already sends one of these BCUs' IDs")
    p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks")
    p.set_defaults(func=_run)


def _children(args: argparse.Namespace, names: list[str]) -> int:
    cmd = [sys.executable, "-m", "hilbench", "emulate", "--config", str(args.config)]
    if args.max_cycles is not None:
        cmd += ["--max-cycles", str(args.max_cycles)]
    if args.force:
        cmd.append("--force")
    procs = [subprocess.Popen([*cmd, "--bcu", n]) for n in names]

    def forward(signum: int, frame: object) -> None:
        for pr in procs:
            if pr.poll() is None:
                pr.send_signal(signum)

    old = {s: signal.signal(s, forward) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        codes = [pr.wait() for pr in procs]
    finally:
        for s, h in old.items():
            signal.signal(s, h)
    return max(codes, default=0)


def _run(args: argparse.Namespace) -> int:
    from hilbench.emulation.bank import EmulatorBank
    from hilbench.runtime.bench import load_bench
    from hilbench.interrupt import StopFlag, stop_on_signals
    from hilbench.runtime.session import build_emulators
    from hilbench.transport.bus import frame_filters, open_bus
    from hilbench.transport.guard import listen_before_send

    bench = load_bench(args.config)
    cfg = bench.bus
    names = sorted(set(args.bcu or [f"BCU{i}" for i in range(1, 7)]))
    if len(names) > 1 and cfg.interface != "virtual" and not args.in_process:
        return _children(args, names)
    if cfg.interface == "virtual":
        log.warning("bus.interface virtual: these emulators are visible only inside this process")
    emulators = build_emulators(bench, tuple(names))
    listen_before_send(cfg.interface, cfg.channel,
                       {tx.frame_id: tx.info.name for b in emulators for tx in b.tx.values()},
                       window_s=cfg.guard_window_s, force=args.force, what=" ".join(names))
    ids = sorted({fid for b in emulators for fid in b.table.by_id})
    bus = open_bus(cfg, can_filters=frame_filters(ids) if cfg.interface == "socketcan" else None)
    flag = StopFlag()
    try:
        bank = EmulatorBank(bench.dbc, bus, emulators)
        for emu in emulators:
            emu.warm_up()
        print(f"{' '.join(names)}: ready on {cfg.interface}:{cfg.channel}", flush=True)
        limit = args.max_cycles

        def stop() -> bool:
            return flag.requested or (limit is not None and bank.cycles >= limit)

        with stop_on_signals(flag):
            bank.serve(stop, timeout_s=0.1)
    finally:
        bus.shutdown()
    st = bank.stats()
    unusable = {b: {m: v for m, v in s["unusable_by_message"].items()} for b, s in st["bcus"].items()
                if s["unusable_by_message"]}
    print(f"{' '.join(names)} on {cfg.interface}:{cfg.channel}: {st['cycles']} cycles, "
          f"{sum(st['unknown_ids'].values())} unknown frames, {st['send_errors']} send errors"
          + (f", unusable frames {unusable}" if unusable else ""))
    return 0
