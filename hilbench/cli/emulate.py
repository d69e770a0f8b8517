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
        "unit behind the DBC, stepped by the PC's PC_TrainCmd frame.  Needs a bus other processes share "
        "(SocketCAN): several --bcu run as separate processes.  The in-process virtual bus is refused "
        "(exit 2): no other process can reach it; `hilbench run` emulates its BCUs itself there.",
    )
    p.add_argument("--config", type=Path, default=DEFAULT_CONFIG, help="configuration YAML (default: %(default)s)")
    p.add_argument(
        "--bcu", type=_bcu, action="append", metavar="N", help="BCU to emulate, 1..6 (repeatable; default: all six)"
    )
    p.add_argument("--in-process", action="store_true", help="all BCUs in this process, one bus connection")
    p.add_argument(
        "--max-cycles",
        type=int,
        default=None,
        metavar="N",
        help="stop after N PC cycles (default: until Ctrl-C/SIGTERM)",
    )
    p.add_argument(
        "--force", action="store_true", help="send even if another node already sends one of these BCUs' IDs"
    )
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
    from hilbench.errors import ConfigError
    from hilbench.runtime.bench import load_bench

    bench = load_bench(args.config)
    cfg = bench.bus
    names = sorted(set(args.bcu or [f"BCU{i}" for i in range(1, 7)]))
    if cfg.interface == "virtual":
        # python-can's virtual bus lives in one process: a standalone emulator could never see a
        # PC frame, would wait forever and never reach --max-cycles
        raise ConfigError(
            f"{args.config}: bus.interface: hilbench emulate needs a bus other processes share "
            "(socketcan), got 'virtual' (in-process only: hilbench run emulates the BCUs itself)"
        )
    if len(names) > 1 and not args.in_process:
        return _children(args, names)
    return serve(bench, names, args.max_cycles, force=args.force)


def serve(bench: Any, names: list[str], max_cycles: int | None, *, force: bool = False) -> int:
    """Serve emulators ``names`` on ``bench``'s bus until a signal or ``max_cycles`` PC cycles.

    Also the in-process entry point (tests drive a session and these emulators over the
    virtual bus from two threads of one process)."""
    from hilbench.emulation.bank import EmulatorBank
    from hilbench.interrupt import StopFlag, stop_on_signals
    from hilbench.runtime.session import build_emulators
    from hilbench.transport.bus import frame_filters, open_bus
    from hilbench.transport.guard import listen_before_send

    cfg = bench.bus
    emulators = build_emulators(bench, tuple(names))
    listen_before_send(
        cfg.interface,
        cfg.channel,
        {tx.frame_id: tx.info.name for b in emulators for tx in b.tx.values()},
        window_s=cfg.guard_window_s,
        force=force,
        what=" ".join(names),
    )
    ids = sorted({fid for b in emulators for fid in b.table.by_id})
    bus = open_bus(cfg, can_filters=frame_filters(ids) if cfg.interface == "socketcan" else None)
    flag = StopFlag()
    try:
        bank = EmulatorBank(bench.dbc, bus, emulators)
        for emu in emulators:
            emu.warm_up()
        print(f"{' '.join(names)}: ready on {cfg.interface}:{cfg.channel}", flush=True)
        limit = max_cycles

        def stop() -> bool:
            return flag.requested or (limit is not None and bank.cycles >= limit)

        with stop_on_signals(flag):
            bank.serve(stop, timeout_s=0.1)
    finally:
        bus.shutdown()
    st = bank.stats()
    unusable = {
        b: {m: v for m, v in s["unusable_by_message"].items()}
        for b, s in st["bcus"].items()
        if s["unusable_by_message"]
    }
    print(
        f"{' '.join(names)} on {cfg.interface}:{cfg.channel}: {st['cycles']} cycles, "
        f"{sum(st['unknown_ids'].values())} unknown frames, {st['send_errors']} send errors"
        + (f", unusable frames {unusable}" if unusable else "")
    )
    return 0
