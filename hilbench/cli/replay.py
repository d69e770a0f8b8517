"""``hilbench replay TRACE --to CHANNEL`` (play onto a bus) / ``--decode --out FILE`` (signals CSV)."""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hilbench.replay.formats import FORMATS

if TYPE_CHECKING:  # the verb's modules are imported when it runs, not for --help (start-up time)
    import can

    from hilbench.replay.badinput import BadInput
    from hilbench.replay.decode import DecodeStats
    from hilbench.replay.player import ReplayStats
    from hilbench.replay.selection import Selection, SelectionCounts

logger = logging.getLogger(__name__)

_DESCRIPTION = f"""\
Play a CAN trace onto a bus with its original timing, or decode it into signals.

Trace formats by suffix: {", ".join(sorted(FORMATS))} (candump -L, Vector ASC/BLF,
PEAK TRC 1.0-2.1, python-can CSV/SQLite, MF4 with asammdf), each also as .gz.

--to CHANNEL: frames are sent on absolute deadlines start + (t_i - t_0)/speed
(no drift over long traces); at the end the lateness percentiles are printed.
Error frames are not sent unless --error-frames.  --exclude-node NODE drops the
frames the DBC says NODE sends, so the replay never fights the device under
test on the bus; messages the DBC lists other senders for too are dropped as
well (listed) unless --keep-shared.

--decode --out FILE: CSV (or Parquet for FILE.parquet: a dataset folder of typed
part files, read as one table by pyarrow.parquet.read_table / pandas.read_parquet;
or MF4 for FILE.mf4 with asammdf: one channel group per message, units, value
tables as conversions; all written streaming; Ctrl-C keeps FILE.partial) with a column time_s (seconds from the first
frame of the file) and one column per DBC signal named <Message>.<Signal>.  Default
rows: one per decoded frame, only that message's cells filled (lossless);
--hold fills the other cells with their last value; --period S writes one row
every S seconds holding the last value received at or before that time.
Numbers are physical values (scale/offset applied; value tables applied only
with --choices).  Frames whose ID is not in the DBC are counted and listed, never
an error.  Frames shorter than their DBC message decode the signals wholly within
the received bytes (the others stay empty; as cantools' allow_truncated), longer
ones their first DBC-length bytes; both are counted per message and named once
on stderr.  A J1939 DBC (VFrameFormat J1939PG or ProtocolType J1939) matches
29-bit frames by PGN (priority, source and destination address ignored), adds
the columns sa and priority (frame rows), and reassembles transport-protocol
(TP.CM/BAM + TP.DT) sessions into one row; --id-mask MASK matches other IDs on
the mask's bits only.

--resim --out DIR: re-simulates a hilbench session trace: the PC-side model is
driven cycle by cycle by the recorded BCU frames and the recorded train command,
and every PC frame it sends is compared with the recorded one, signal by signal
(tolerance: 2 x the DBC resolution, or --tolerance PATTERN=VALUE).  Writes
DIR/signals.csv, summary.json, config.resolved.yaml and diff.json (max/RMS error
and first divergence time per signal); exit code 1 when a tolerance is exceeded.
Config and scenario come from the summary.json beside the trace unless given.

Bad input (cut-off files, malformed lines, timestamps going backwards, a DBC
that does not fit the frames) stops with one line naming the file and line
(or byte offset); --skip-bad skips such input and prints what was skipped.
"""


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = subparsers.add_parser(
        "replay",
        help="play a CAN trace onto a bus, or decode it into a signal CSV",
        description=_DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("trace", type=Path, metavar="TRACE", help="trace file (.log .asc .blf .trc .csv .db .mf4 [.gz])")
    mode = p.add_mutually_exclusive_group(required=True)
    mode.add_argument("--to", metavar="CHANNEL", help="send the frames on this bus channel (e.g. vcan0, can0)")
    mode.add_argument("--decode", action="store_true", help="decode with a DBC into --out CSV")
    mode.add_argument(
        "--resim",
        action="store_true",
        help="re-simulate a hilbench session trace: PC model driven by the recorded BCU frames, "
        "compared with the recorded PC frames (writes --out DIR)",
    )

    bus = p.add_argument_group("bus replay (--to)")
    bus.add_argument(
        "--interface",
        default="virtual",
        help="python-can interface: virtual (in process, default), socketcan on a bench, ...",
    )
    bus.add_argument("--bitrate", type=int, default=500_000, help="bit/s (checked on socketcan, default 500000)")
    bus.add_argument("--fd", action="store_true", help="open the bus in CAN FD mode (for traces with FD frames)")
    bus.add_argument("--speed", type=_positive, default=1.0, help="time factor: 2 = twice as fast (default 1)")
    bus.add_argument("--loop", type=int, default=1, metavar="N", help="play N times (0 = until Ctrl-C; default 1)")
    bus.add_argument(
        "--loop-gap",
        type=_non_negative,
        default=None,
        metavar="S",
        help="trace seconds between passes (default: the mean frame spacing)",
    )
    bus.add_argument("--error-frames", action="store_true", help="also send error frames")
    bus.add_argument(
        "--all-nodes",
        action="store_true",
        help="live bus: the trace stands in for every node (else --exclude-node the live ones)",
    )
    bus.add_argument("--dry-run", action="store_true", help="print what would be sent (frames per ID), send nothing")
    bus.add_argument(
        "--force", action="store_true", help="live bus: send even if another node already sends one of the trace's IDs"
    )

    dec = p.add_argument_group("decode (--decode) and re-simulation (--resim)")
    dec.add_argument(
        "--out", metavar="PATH", help="--decode: signal file to write (.csv, .parquet, .mf4); --resim: folder"
    )
    dec.add_argument(
        "--period",
        type=_positive,
        default=None,
        metavar="S",
        help="one row every S seconds with last-value hold (default: one row per frame)",
    )
    dec.add_argument("--hold", action="store_true", help="frame rows: repeat the last value in the other cells")
    dec.add_argument("--choices", action="store_true", help="value-table signals as their names (default: numbers)")
    dec.add_argument(
        "--id-mask",
        type=_mask,
        default=None,
        metavar="MASK",
        help="match frames to DBC messages on these ID bits only (e.g. 0x1FFFFF00 ignores the "
        "source address; as cantools decode --frame-id-mask)",
    )

    res = p.add_argument_group("re-simulation (--resim)")
    res.add_argument(
        "--config",
        type=Path,
        default=None,
        help="configuration the session ran with (default: summary.json beside the trace)",
    )
    res.add_argument(
        "--scenario",
        type=Path,
        default=None,
        help="scenario the session ran (initial speed, load case, track; default: summary.json)",
    )
    res.add_argument(
        "--tolerance",
        action="append",
        default=[],
        metavar="PATTERN=VALUE",
        help="tolerance for <Message>.<Signal> names matching PATTERN (fnmatch), in the signal's "
        "unit (default: 2 x the signal's DBC resolution)",
    )

    sel = p.add_argument_group("selection (--to, --decode)")
    sel.add_argument(
        "--dbc", type=Path, default=None, help="DBC file (default: dbc/hilbench.dbc of the checkout when it exists)"
    )
    sel.add_argument(
        "--start", type=_non_negative, default=0.0, metavar="S", help="skip the first S seconds of the trace"
    )
    sel.add_argument(
        "--stop", type=_non_negative, default=None, metavar="S", help="stop at S seconds from the first frame"
    )
    sel.add_argument(
        "--channel",
        action="append",
        default=[],
        metavar="CH",
        help="only frames of these trace channels (as the reader names them: can0, 0, 1 ...)",
    )
    sel.add_argument(
        "--id",
        action="append",
        default=[],
        metavar="RULES",
        dest="ids",
        help="only these IDs: 0x123, 0x100-0x1FF, 0x100/0x700 (value/mask), comma-separated",
    )
    sel.add_argument(
        "--exclude-id", action="append", default=[], metavar="RULES", help="drop these IDs (same syntax as --id)"
    )
    sel.add_argument(
        "--exclude-node",
        action="append",
        default=[],
        metavar="NODE",
        help="drop every frame the DBC says NODE sends (the device under test), e.g. BCU3",
    )
    sel.add_argument(
        "--keep-shared",
        action="store_true",
        help="with --exclude-node: keep messages the DBC also lists other senders for",
    )
    sel.add_argument("--skip-bad", action="store_true", help="skip and count bad input instead of stopping")
    p.set_defaults(func=_handle)


def _positive(text: str) -> float:
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}")
    return value


def _mask(text: str) -> int:
    try:
        value = int(text, 0)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer mask such as 0x1FFFFF00, got {text!r}") from None
    if not 0 < value <= 0x1FFFFFFF:
        raise argparse.ArgumentTypeError(f"expected a mask in 0x1..0x1FFFFFFF, got {text!r}")
    return value


def _non_negative(text: str) -> float:
    value = float(text)
    if not value >= 0:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {text!r}")
    return value


def _handle(args: argparse.Namespace) -> int:
    from hilbench.replay.pycan import import_can

    import_can()  # before anything imports python-can: its asammdf import deferred to MF4 use (start-up)
    from hilbench.errors import ConfigError, DbcError
    from hilbench.replay.badinput import BadInput
    from hilbench.replay.dbccache import load_dbc
    from hilbench.replay.dbcfile import default_dbc
    from hilbench.replay.decode import DecodeStats, decode_trace
    from hilbench.replay.progress import decode_progress
    from hilbench.replay.traces import open_trace

    out_text: str | None = args.out
    args.out = None if out_text is None else Path(out_text)
    if args.decode and out_text is not None:
        _check_out_file(out_text)
    trace = open_trace(args.trace)
    if args.resim:
        from hilbench.cli.replay_resim import run_resim  # imports the model: only when asked

        return run_resim(args, trace)
    dbc_path: Path | None = args.dbc or default_dbc()
    db = None
    if args.decode or args.exclude_node or args.dbc:
        if dbc_path is None:
            what = "--decode" if args.decode else "--exclude-node"
            raise DbcError(f"{what} needs a DBC: pass --dbc FILE (dbc/hilbench.dbc does not exist)")
        db = load_dbc(dbc_path)  # load_trace_dbc through the parsed-DBC cache (start-up of big DBCs)
    selection = _selection(args, db, dbc_path)
    bad = BadInput(skip_bad=args.skip_bad)
    if args.decode:
        if args.out is None:
            raise ConfigError("--decode needs --out FILE (the signal CSV to write)")
        if db is None or dbc_path is None:  # loaded above whenever --decode is given
            raise DbcError("--decode needs a DBC: pass --dbc FILE")
        stats = DecodeStats()
        bar = decode_progress(trace, sys.stderr)
        try:
            decode_trace(
                trace,
                db,
                args.out,
                dbc_path=dbc_path,
                selection=selection,
                period_s=args.period,
                hold=args.hold,
                bad=bad,
                stats=stats,
                progress=bar.advance if bar else None,
                id_mask=args.id_mask,
                choices=args.choices,
            )
        except KeyboardInterrupt:
            if bar is not None:
                bar.close()
                bar = None
            partial = args.out.with_name(args.out.name + ".partial")
            if partial.exists():
                print(f"hilbench: {partial}: the rows decoded before the interrupt, kept", file=sys.stderr)
            raise
        finally:
            if bar is not None:
                bar.close()
        _print_decode(trace.path, dbc_path, args.out, stats, bad, args.exclude_node)
        return 0
    return _replay(args, trace, selection, bad, db)


def _check_out_file(text: str) -> None:
    """``--out`` of --decode names a file that can be created: one line, exit 2, before any work."""
    from hilbench.errors import ConfigError

    path = Path(text)
    if path.is_dir() and path.suffix.lower() in (".parquet", ".pq") and _is_dataset(path):
        return  # a Parquet dataset folder an earlier decode wrote: replaced at the end
    if text.endswith(("/", "\\")) or path.is_dir():
        raise ConfigError(f"--out {text}: is a directory; expected a file to write, e.g. {path / 'signals.csv'}")
    if not path.parent.is_dir():
        raise ConfigError(f"--out {text}: folder {path.parent} does not exist")


def _is_dataset(path: Path) -> bool:
    from hilbench.replay.parquetsink import is_dataset

    return is_dataset(path)


def _selection(args: argparse.Namespace, db: Any, dbc_path: Path | None) -> Selection:
    from hilbench.errors import ConfigError
    from hilbench.replay.dbcfile import ids_sent_by
    from hilbench.replay.selection import Selection, parse_id_rules

    try:
        include = tuple(r for text in args.ids for r in parse_id_rules(text))
        exclude = tuple(r for text in args.exclude_id for r in parse_id_rules(text))
        channels = frozenset(c.strip() for text in args.channel for c in text.split(",") if c.strip())
        excluded: frozenset[tuple[int, bool]] = frozenset()
        if args.exclude_node:
            excluded, shared = ids_sent_by(db, args.exclude_node, dbc_path or "", keep_shared=args.keep_shared)
            if shared:
                print(
                    f"--exclude-node also drops messages other nodes may send: {', '.join(shared)} "
                    "(--keep-shared keeps them)"
                )
        return Selection(
            start_s=args.start,
            stop_s=args.stop,
            channels=channels,
            include=include,
            exclude=exclude,
            exclude_ids=excluded,
        )
    except ValueError as e:
        raise ConfigError(str(e).replace("start_s", "--start").replace("stop_s", "--stop")) from e


def _replay(args: argparse.Namespace, trace: Any, selection: Selection, bad: BadInput, db: Any) -> int:
    from hilbench.errors import ConfigError
    from hilbench.replay.player import ReplayOptions, ReplayStats, replay_to_bus

    try:
        options = ReplayOptions(
            speed=args.speed, loops=args.loop, loop_gap_s=args.loop_gap, send_error_frames=args.error_frames
        )
    except ValueError as e:
        raise ConfigError(str(e).replace("loops", "--loop")) from e
    from hilbench.replay import guarded

    guarded.require_node_choice(args.interface, args.to, args.exclude_node, args.all_nodes)
    live = args.interface != "virtual"
    if args.dry_run or live:
        ids = guarded.frames_to_send(trace, selection, error_frames=args.error_frames, skip_bad=args.skip_bad)
        names = _message_names(args)
        if args.dry_run:
            print("\n".join(guarded.dry_run_lines(f"{args.interface}:{args.to}", ids, names)))
            return 0
        guarded.guard_replay(args.interface, args.to, ids, names, window_s=0.3, force=args.force)
    bus = _open(args)
    stats = ReplayStats()
    interrupted = False
    try:
        lengths = None if db is None else {(m.frame_id, m.is_extended_frame): (m.name, m.length) for m in db.messages}
        replay_to_bus(trace, bus, selection=selection, options=options, bad=bad, stats=stats, lengths=lengths)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        bus.shutdown()
    _print_replay(trace.path, f"{args.interface}:{args.to}", args, stats, bad, interrupted)
    return 130 if interrupted else 0


def _message_names(args: argparse.Namespace) -> dict[int, str]:
    from hilbench.protocol.dbc import load_trace_dbc
    from hilbench.replay.dbcfile import default_dbc

    dbc_path = args.dbc or default_dbc()
    if dbc_path is None:
        return {}
    try:
        db = load_trace_dbc(dbc_path)
    except Exception:  # names are a courtesy here; decode reports a bad DBC
        return {}
    return {m.frame_id: m.name for m in db.messages if not m.is_extended_frame}


def _open(args: argparse.Namespace) -> can.BusABC:
    import can

    from hilbench.errors import ConfigError, TransportError
    from hilbench.transport.bus import open_bus
    from hilbench.transport.config import BusConfig

    if not args.fd:
        try:
            cfg = BusConfig(interface=args.interface, channel=args.to, bitrate=args.bitrate)
        except ValueError as e:
            raise ConfigError(f"--to/--interface/--bitrate: {e}") from e
        return open_bus(cfg)
    # hilbench.transport.open_bus has no CAN FD option yet: open an FD bus the same way it does.
    try:
        return can.Bus(interface=args.interface, channel=args.to, fd=True, ignore_config=True)
    except Exception as e:  # backends raise CanError, OSError, ImportError
        reason = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise TransportError(
            f"cannot open CAN FD channel {args.to!r} with interface {args.interface!r}: {reason}"
        ) from e


def _selection_line(counts: SelectionCounts, nodes: list[str]) -> str | None:
    parts = []
    if counts.outside_time:
        parts.append(f"{counts.outside_time} outside --start/--stop")
    if counts.other_channel:
        parts.append(f"{counts.other_channel} of other channels")
    if counts.id_filtered:
        parts.append(f"{counts.id_filtered} by --id/--exclude-id")
    if counts.excluded_id:
        parts.append(f"{counts.excluded_id} sent by {', '.join(nodes)} (--exclude-node)")
    return "filtered out: " + ", ".join(parts) if parts else None


def _print_bad(bad: BadInput) -> None:
    if bad.skip_bad:
        print(f"skipped bad input: {bad.total}")
        for line in bad.summary_lines():
            print(f"  {line}")


def _print_replay(
    path: Path, target: str, args: argparse.Namespace, stats: ReplayStats, bad: BadInput, interrupted: bool
) -> None:
    from hilbench.replay.lateness import format_ns

    late = stats.lateness
    passes = f"{stats.loops_done} pass" + ("" if stats.loops_done == 1 else "es")
    print(
        f"replay {path} -> {target}: {stats.sent} frames sent in {stats.elapsed_s:.3f} s "
        f"(speed {args.speed:g}, {passes}){' - interrupted' if interrupted else ''}"
    )
    if late.n:
        print(
            f"lateness: p50 {format_ns(late.percentile_ns(0.50))}, p90 {format_ns(late.percentile_ns(0.90))}, "
            f"p99 {format_ns(late.percentile_ns(0.99))}, max {format_ns(late.max_ns)} ({late.n} frames)"
        )
    if (line := _selection_line(stats.selection, args.exclude_node)) is not None:
        print(line)
    if stats.error_frames_not_sent:
        print(f"error frames not sent: {stats.error_frames_not_sent} (--error-frames sends them)")
    if stats.short:
        print(f"short frames (sent as they are; fewer bytes than the DBC message): {_counts(stats.short)}")
    if stats.long:
        print(f"long frames (sent as they are; more bytes than the DBC message): {_counts(stats.long)}")
    _print_bad(bad)


def _print_decode(path: Path, dbc_path: Path, out: Path, stats: DecodeStats, bad: BadInput, nodes: list[str]) -> None:
    print(f"decode {path} with {dbc_path} -> {out}: {stats.frames} frames, {stats.decoded} decoded, {stats.rows} rows")
    if stats.unknown_total:
        top = ", ".join(f"{i}: {n}" for i, n in stats.unknown.most_common(8))
        more = f", ... ({len(stats.unknown)} IDs)" if len(stats.unknown) > 8 else ""
        print(f"not in the DBC: {stats.unknown_total} frames ({top}{more})")
    if stats.matched_nothing:
        print(
            f"hilbench: warning: {dbc_path} matches none of the frames of {path}: wrong DBC for this trace?",
            file=sys.stderr,
        )
    others = [
        ("remote frames", stats.remote),
        ("error frames", stats.error),
        ("frames of messages without signals", stats.no_signals),
    ]
    if any(n for _, n in others):
        print("not decoded: " + ", ".join(f"{what} {n}" for what, n in others if n))
    if (line := _selection_line(stats.selection, nodes)) is not None:
        print(line)
    _print_sizes(path, stats)
    _print_bad(bad)


def _counts(counter: Any) -> str:
    return ", ".join(f"{name} {n}" for name, n in sorted(counter.items()))


def _print_sizes(path: Path, stats: DecodeStats) -> None:
    """Frames of another length than their DBC message, and frames cantools refuses: summary line on
    stdout, each message named once on stderr (with its first frame)."""
    for name, reason in stats.dbc_refused.items():
        print(
            f"hilbench: warning: DBC message {name}: cantools cannot decode it ({reason}): its frames "
            "are counted, not decoded",
            file=sys.stderr,
        )
    if stats.tp.reassembled or stats.tp.incomplete:
        print(
            f"J1939 transport protocol: {stats.tp.reassembled} multi-packet PGs reassembled"
            + (f", {stats.tp.incomplete} sessions incomplete" if stats.tp.incomplete else "")
        )
    if stats.short:
        print(f"short frames (signals beyond the received bytes left empty): {_counts(stats.short)}")
    if stats.long:
        print(f"long frames (bytes beyond the DBC length ignored): {_counts(stats.long)}")
    if stats.refused:
        print(f"not decoded (cantools refuses them): {_counts(stats.refused)}")
    for name in sorted(stats.short.keys() | stats.long.keys()):
        ident, where, detail = stats.first_size[name]
        n = stats.short[name] + stats.long[name]
        what = "signals beyond the received bytes left empty" if stats.short[name] else "extra bytes ignored"
        print(
            f"hilbench: warning: {path}: {where}: frame {ident} has {detail}: {what} "
            f"({n} frame{'' if n == 1 else 's'} not of the DBC length)",
            file=sys.stderr,
        )
    for name in sorted(stats.refused):
        ident, where, reason = stats.first_refused[name]
        n = stats.refused[name]
        print(
            f"hilbench: warning: {path}: {where}: frame {ident} does not decode as {name}: {reason} "
            f"({n} frame{'' if n == 1 else 's'} not decoded)",
            file=sys.stderr,
        )
