"""Decode a trace with a DBC into a signal CSV, streaming, in bounded memory.

Columns: ``time_s`` (seconds from the first frame of the file), then one column
per DBC signal named ``<Message>.<Signal>``, in DBC order.  The column set comes
from the DBC, so rows are written as frames arrive (in batches) and nothing of
the trace is kept.  Two row layouts:

- frame rows (default): one row per decoded frame at its own time; the cells of
  that frame's message are filled, all others empty (lossless, no resampling).
  With ``hold=True`` every other cell repeats the last value seen (empty until
  the first one; per signal, also across multiplexer branches).
- ``period_s``: one row per grid time ``k * period_s`` from the first decoded
  frame to the last; every cell holds the last value received at or before that
  time (last-value hold, per signal; empty until the first).  Frame and grid
  times are compared at the 1 µs resolution of the time column.

Frames that cannot be decoded by ID (no DBC message with that ID and frame
format) are counted per ID and never fail the run; remote and error frames are
counted.  A frame shorter than its DBC message (real ECUs send 5 bytes of an
8-byte message, DLCs vary by software version) is decoded as cantools'
``decode(..., allow_truncated=True)`` does: the signals wholly within the
received bytes get values, the others empty cells; such frames are counted per
message (:attr:`DecodeStats.short`), as are longer frames, whose extra bytes
are ignored (:attr:`DecodeStats.long`).  A frame cantools refuses to decode
(e.g. a multiplexer value the DBC does not define) is counted per message with
the first reason (:attr:`DecodeStats.refused`); none of these stops the run.
A DBC that matches none of the frames is not an error (unknown IDs never
are); the caller says so (:attr:`DecodeStats.matched_nothing`).
"""

from __future__ import annotations

import math
import os
from collections import Counter
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from functools import partial
from itertools import islice
from pathlib import Path
from typing import BinaryIO

import numpy as np
from cantools.database.can.database import Database
from cantools.database.can.message import Message as DbcMessage
from cantools.database.errors import DecodeError

from hilbench import interrupt
from hilbench.errors import ReplayError
from hilbench.replay.badinput import BadInput
from hilbench.replay.fastdecode import CellsFn, cells_function, column_type, refusal, truncated_cells_function
from hilbench.replay.frameblock import FrameBlock
from hilbench.replay.j1939 import TpCounts, pgn_of, reassemble
from hilbench.replay.mf4sink import Mf4Rows, groups_of, require_asammdf
from hilbench.replay.numtext import micro_text, micro_ticks
from hilbench.replay.parquetsink import Cells, ParquetParts, discard_output, replace_output
from hilbench.replay.rowblock import Canvas, RowBlock
from hilbench.replay.selection import Selection, SelectionCounts, select
from hilbench.replay.sinks import CsvRows, TypedBatches, output_format
from hilbench.replay.traces import Trace
from hilbench.replay.vecdecode import BatchDecoder, CellTable, batch_decoder
from hilbench.transport.frames import FLAG_ERROR, FLAG_REMOTE, Frame, id_text

_MEMO_IDS = 1 << 16  # frame IDs remembered per table after a PGN or --id-mask match
PROGRESS_EVERY_FRAMES = 1 << 16
BATCH_FRAMES = 1 << 14  # frames per batch of frame rows (their messages' frames decoded together)
PART_BYTES = 1 << 23  # CSV bytes built and written at once
PART_ROWS = 1 << 12  # rows built at once (their index arrays: ~40 bytes per value character)
"""Frames between two ``progress`` calls of :func:`decode_trace`."""


@dataclass(frozen=True, slots=True)
class _Entry:
    index: int  # message index among messages with signals
    name: str
    length: int
    cells: CellsFn
    prefix: str  # commas before this message's cells (after time_s)
    suffix: str  # commas after them
    empty: str  # this message's cells when nothing was received yet
    multiplexed: bool  # frames fill only the signals of their multiplexer branch
    truncated: CellsFn  # cells of a payload shorter than ``length``
    j1939: bool  # a J1939 parameter group: frame rows fill ``sa`` and ``priority``
    before: int  # signal columns before this message's first
    k: int  # its number of signals
    batch: BatchDecoder | None  # frame rows of full-length frames: decoded per batch (numpy)


def _lazy(make: Callable[[], CellsFn]) -> CellsFn:
    """The cells function ``make()`` returns, made at the first call (start-up of big DBCs)."""
    fn: CellsFn | None = None

    def cells(data: bytes) -> str:
        nonlocal fn
        if fn is None:
            fn = make()
        return fn(data)

    return cells


def _merge(held: str, cells: str) -> str:
    """Per-signal hold for multiplexed messages: new cells where given, else the held ones."""
    return ",".join([new or old for new, old in zip(cells.split(","), held.split(","), strict=True)])


class SignalTable:
    """Columns and per-ID decode entries of a DBC (messages without signals are skipped).

    A frame matches the DBC message with its ID and frame format; failing that, a 29-bit
    frame matches a J1939 message (``VFrameFormat`` J1939PG or ``ProtocolType`` J1939) of
    its PGN (priority, source address and a PDU1 destination address ignored), and with
    ``id_mask`` a message whose ID equals the frame's on the mask's bits (as ``cantools
    decode --frame-id-mask``).  Matches found that way are remembered per ID (bounded).
    """

    def __init__(self, db: Database, *, id_mask: int | None = None, choices: bool = False) -> None:
        messages = [m for m in db.messages if m.signals]
        self.columns: list[str] = ["time_s"]
        #: Arrow type names of the signal columns (after time_s), see fastdecode.column_type
        self.types: list[str] = []
        self.standard: dict[int, _Entry] = {}
        self.extended: dict[int, _Entry] = {}
        self.id_mask = id_mask
        #: the DBC has J1939 messages: matched by PGN, frame rows get ``sa`` and ``priority`` columns
        self.j1939 = any(m.protocol == "j1939" for m in db.messages)
        self._by_pgn: dict[int, _Entry | None] = {}  # None: a message without signals
        self._by_mask: dict[tuple[bool, int], _Entry | None] = {}
        self._memo = 0
        #: (frame id, extended) of DBC messages without signals: known, nothing to decode
        self.no_signals = {(m.frame_id, m.is_extended_frame) for m in db.messages if not m.signals}
        for m in db.messages:
            if not m.signals:
                self._index(m, None)
        n_signals = sum(len(m.signals) for m in messages)
        #: message name -> cantools' reason, for DBC messages cantools cannot decode (malformed DBC)
        self.refused: dict[str, str] = {}
        before = 0
        #: the messages whose full-length frames are decoded a block at a time (CellTable)
        self.cell_table = CellTable()
        vec: dict[int, tuple[int, int, int, int, bool]] = {}  # key -> (key, slot, length, before, j1939)
        for index, msg in enumerate(messages):
            if (reason := refusal(msg)) is not None:
                self.refused[msg.name] = reason
            k = len(msg.signals)
            plain = not (choices and any(s.choices for s in msg.signals))  # cells are numbers
            # full-length frames: every cell of a block at once (CellTable), else per message
            slot = self.cell_table.add(msg) if plain else None
            batch = batch_decoder(msg) if plain and slot is None else None
            self.columns += [f"{msg.name}.{s.name}" for s in msg.signals]
            self.types += [column_type(s, choices=choices) for s in msg.signals]
            entry = _Entry(
                index=index,
                name=msg.name,
                length=msg.length,
                # compiled on first use where frame rows take a batch path (start-up of big DBCs)
                cells=(
                    cells_function(msg, choices=choices)
                    if batch is None and slot is None
                    else _lazy(partial(cells_function, msg, choices=choices))
                ),
                prefix="," * (before + 1),
                suffix="," * (n_signals - before - k),
                empty="," * (k - 1),
                multiplexed=msg.is_multiplexed(),
                truncated=_lazy(partial(truncated_cells_function, msg, choices=choices)),
                j1939=msg.protocol == "j1939" and msg.is_extended_frame,
                before=before,
                k=k,
                batch=batch,
            )
            (self.extended if msg.is_extended_frame else self.standard)[msg.frame_id] = entry
            self._index(msg, entry)
            key = 2 * msg.frame_id + msg.is_extended_frame
            vec.pop(key, None)  # the last message of an ID is the one decoded, as in the dicts
            if slot is not None:
                vec[key] = (key, slot, msg.length, before, entry.j1939)
            before += k
        self.n_messages = len(messages)
        keyed = sorted(vec.values())
        #: sorted ``2 * frame_id + extended`` of the CellTable messages, and per key its slot, length,
        #: first signal column and whether it is a J1939 parameter group
        self.vec_keys, self.vec_slot, self.vec_length, self.vec_before, self.vec_j1939 = (
            np.array([v[i] for v in keyed], dtype=np.int64) for i in range(5)
        )

    def _index(self, msg: DbcMessage, entry: _Entry | None) -> None:
        if msg.protocol == "j1939" and msg.is_extended_frame:
            self._by_pgn.setdefault(pgn_of(msg.frame_id), entry)
        if self.id_mask is not None:
            self._by_mask.setdefault((msg.is_extended_frame, msg.frame_id & self.id_mask), entry)

    def resolve(self, aid: int, ext: bool) -> tuple[bool, _Entry | None]:
        """(known, entry) for a frame ID without an exact match: by PGN, then by ``id_mask``.

        ``known`` with entry None: a DBC message without signals.  Entries found are remembered
        in :attr:`standard`/:attr:`extended`, so the next frame of that ID takes the fast path.
        """
        found: tuple[bool, _Entry | None] = (False, None)
        if ext and self._by_pgn and (pgn := pgn_of(aid)) in self._by_pgn:
            found = (True, self._by_pgn[pgn])
        elif self.id_mask is not None and (key := (ext, aid & self.id_mask)) in self._by_mask:
            found = (True, self._by_mask[key])
        entry = found[1]
        if entry is not None and self._memo < _MEMO_IDS:
            (self.extended if ext else self.standard)[aid] = entry
            self._memo += 1
        return found

    def empty_cells(self) -> list[str]:
        """Per message (by index), the cells before anything was received."""
        held = [""] * self.n_messages
        for entry in (*self.standard.values(), *self.extended.values()):
            held[entry.index] = entry.empty
        return held


@dataclass(slots=True)
class DecodeStats:
    frames: int = 0  # frames after the selection
    decoded: int = 0
    rows: int = 0
    remote: int = 0
    error: int = 0
    no_signals: int = 0  # frames of DBC messages that define no signal
    unknown: Counter[str] = field(default_factory=Counter)
    #: per DBC message name: frames shorter than the message (decoded as far as they go)
    short: Counter[str] = field(default_factory=Counter)
    #: per DBC message name: frames longer than the message (extra bytes ignored)
    long: Counter[str] = field(default_factory=Counter)
    #: per DBC message name: frames cantools refuses to decode
    refused: Counter[str] = field(default_factory=Counter)
    #: DBC messages cantools cannot decode at all (name -> reason), e.g. a switch written 'm'
    dbc_refused: dict[str, str] = field(default_factory=dict)
    #: per message name in short/long: (ID text, where, detail) of its first frame of another length
    first_size: dict[str, tuple[str, str, str]] = field(default_factory=dict)
    #: per message name in refused: (ID text, where, cantools' reason) of the first refused frame
    first_refused: dict[str, tuple[str, str, str]] = field(default_factory=dict)
    t_first_s: float | None = None
    tp: TpCounts = field(default_factory=TpCounts)
    selection: SelectionCounts = field(default_factory=SelectionCounts)

    @property
    def unknown_total(self) -> int:
        return sum(self.unknown.values())

    @property
    def matched_nothing(self) -> bool:
        """Data frames were read but none has an ID of the DBC."""
        return self.decoded == 0 and self.no_signals == 0 and self.unknown_total > 0


def decode_trace(
    trace: Trace,
    db: Database,
    out_path: Path,
    *,
    dbc_path: Path | str,
    selection: Selection | None = None,
    period_s: float | None = None,
    hold: bool = False,
    bad: BadInput | None = None,
    stats: DecodeStats | None = None,
    progress: Callable[[int, int], None] | None = None,
    id_mask: int | None = None,
    choices: bool = False,
) -> DecodeStats:
    """Decode ``trace`` with ``db`` into ``out_path`` (written as ``<out_path>.partial``, renamed at the end).

    Interrupted (Ctrl-C/SIGTERM: ``KeyboardInterrupt``), the rows decoded so far are kept, the
    output closed whole (CSV rows, Parquet parts, the MF4 file) and left named ``<out_path>.partial``;
    any other error removes it.

    ``progress(frames, bytes_read)`` is called every :data:`PROGRESS_EVERY_FRAMES` frames
    (after the selection) and once at the end; ``bytes_read`` is the position in the file
    (compressed bytes for ``.gz``; 0 for SQLite).

    :raises ReplayError: bad input (strict mode).
    """
    if period_s is not None and not (period_s >= 1e-6 and math.isfinite(period_s)):
        raise ReplayError(f"--period: expected >= 1e-6 s, got {period_s}")
    bad = bad or BadInput()
    stats = stats or DecodeStats()
    fmt = output_format(out_path)
    if fmt == "mf4":  # value tables go into the file as conversions (numbers, their names beside)
        require_asammdf(out_path)
        choices = False
    table = SignalTable(db, id_mask=id_mask, choices=choices)
    stats.dbc_refused = dict(table.refused)
    columns = table.columns
    if table.j1939 and period_s is None:  # per-frame source address and priority
        columns = [columns[0], "sa", "priority", *columns[1:]]
    tmp = out_path.with_name(out_path.name + ".partial")
    types = ["float64", *(["int64", "int64"] if len(columns) > len(table.columns) else []), *table.types]
    keep = False
    try:
        try:
            if fmt == "mf4":
                groups = groups_of([m for m in db.messages if m.signals], columns, period_s is None and not hold)
                rows: CsvRows | TypedBatches = Mf4Rows(tmp, columns, types, groups)
            elif fmt == "parquet":
                rows = ParquetParts(tmp, columns, types)  # the dataset folder (parquetsink)
            else:
                rows = CsvRows(tmp, columns, types)
        except OSError as e:
            raise ReplayError(f"{out_path}: cannot write: {e.strerror or e}") from e
        try:
            ticker = None if progress is None else _Ticker(progress)
            on_open = ticker.pos.attach if ticker is not None else None
            trivial = selection is None or selection.trivial
            upstream = ticker is not None and not trivial
            if trace.fmt == "candump" and trivial and not table.j1939 and period_s is None and not hold:
                # the bulk path: lines parsed, frames decoded and rows written a block at a time
                _Run(table, trace, bad, stats, rows, ticker).frame_blocks(blocks=trace.blocks(bad, on_open=on_open))
            else:
                raw_frames = trace.frames(bad, on_open=on_open)
                # progress counts the frames read: before a selection (one more generator layer,
                # small beside the selection's own), else in the decode loop (no extra cost)
                if upstream and ticker is not None:
                    raw_frames = ticker.counted(raw_frames)
                stats.t_first_s, frames = select(raw_frames, selection, stats.selection)
                if table.j1939:
                    frames = reassemble(frames, stats.tp)
                run = _Run(table, trace, bad, stats, rows, None if upstream else ticker)
                if period_s is not None:
                    run.grid_rows(frames, period_s)
                elif hold:
                    run.frame_rows(frames, hold)
                else:
                    run.frame_blocks(frames)
            rows.flush()
            stats.rows = rows.n
            stats.frames -= stats.tp.reassembled  # frames read from the trace
            if ticker is not None:
                ticker(ticker.frames if upstream else stats.frames)
        except KeyboardInterrupt:
            keep = True  # what was decoded stays, under the .partial name
            raise
        finally:
            with interrupt.deferred():  # a second signal does not cut the footer or the file short
                rows.close()
        replace_output(tmp, out_path)
    finally:
        if not keep:
            discard_output(tmp)
    return stats


_PARSE = {"float64": float, "int64": int, "uint64": int, "string": str}


def _time_values(rel: np.ndarray) -> np.ndarray:
    """The values of the ``time_s`` cells of times ``rel``: ``f"{r:.6f}"`` read back as floats."""
    if (micro := micro_ticks(rel)) is not None:
        values: np.ndarray = micro / 1e6  # one correctly rounded division: the nearest double to the text
        return values
    return np.array([float(f"{r:.6f}") for r in rel.tolist()], dtype=np.float64)


def _text_cells(texts: list[tuple[int, int, str]], first: int, types: list[str]) -> Cells:
    """Cells ``(rows, columns, values, values)`` of rows given as text ``"v1,...,vk"`` (row, signal
    column of v1, text): every non-empty cell parsed as its column's type (Python objects)."""
    parse = [_PARSE[t] for t in types]
    r: list[int] = []
    c: list[int] = []
    v: list[object] = []
    for row, before, text in texts:
        for j, cell in enumerate(text.split(","), before):
            if cell:
                r.append(row)
                c.append(first + j)
                v.append(parse[j](cell))
    values = np.empty(len(v), dtype=object)
    values[:] = v
    return np.array(r, dtype=np.int64), np.array(c, dtype=np.int64), values, values


def _tuple_blocks(frames: Iterator[Frame]) -> Iterator[FrameBlock]:
    """Blocks of :data:`BATCH_FRAMES` frame tuples."""
    it = iter(frames)
    while chunk := list(islice(it, BATCH_FRAMES)):
        yield FrameBlock.of(chunk)


def _resliced(blocks: Iterator[FrameBlock]) -> Iterator[FrameBlock]:
    """The same frames in blocks of at most :data:`BATCH_FRAMES`, each ending where the frame count
    reaches a multiple of :data:`PROGRESS_EVERY_FRAMES` (where progress is reported)."""
    n = 0
    for block in blocks:
        a = 0
        while a < len(block):
            every = PROGRESS_EVERY_FRAMES
            b = min(len(block), a + BATCH_FRAMES, a + every - n % every)
            yield block if (a, b) == (0, len(block)) else block.select(np.arange(a, b))
            n += b - a
            a = b


class _Position:
    """Bytes read so far of the opened trace file (for progress)."""

    def __init__(self) -> None:
        self.raw: BinaryIO | None = None
        self.size = 0
        self.last = 0

    def attach(self, raw: BinaryIO) -> None:
        self.raw = raw
        self.size = os.fstat(raw.fileno()).st_size

    def bytes_read(self) -> int:
        """``tell()`` of the open file; its size once the reader closed it (read to the end)."""
        if self.raw is None:
            return 0
        if self.raw.closed:
            return self.size
        try:
            self.last = self.raw.tell()
        except (OSError, ValueError):
            pass
        return self.last


class _Ticker:
    """Calls ``progress(frames, bytes_read)``; ``counted`` wraps a frame stream that ticks itself."""

    def __init__(self, progress: Callable[[int, int], None]) -> None:
        self.progress = progress
        self.pos = _Position()
        self.frames = 0

    def __call__(self, frames: int) -> None:
        self.frames = frames
        self.progress(frames, self.pos.bytes_read())

    def counted(self, frames: Iterator[Frame]) -> Iterator[Frame]:
        every = PROGRESS_EVERY_FRAMES
        n = 0
        try:
            for n, frame in enumerate(frames, 1):
                if n % every == 0:
                    self(n)
                yield frame
        finally:
            self.frames = n


class _Run:
    """One decode pass: the table, the trace, the bad-input policy, the stats and the rows."""

    def __init__(
        self,
        table: SignalTable,
        trace: Trace,
        bad: BadInput,
        stats: DecodeStats,
        rows: CsvRows | TypedBatches,
        tick: Callable[[int], None] | None = None,
    ) -> None:
        self.table, self.trace, self.bad, self.stats, self.rows = table, trace, bad, stats, rows
        self.tick = tick
        self.canvas = Canvas()

    def entry_for(self, frame: Frame) -> tuple[_Entry, bytes, CellsFn] | None:
        """Slow path of both row layouts: classify a frame; (entry, payload, cells function) when decodable."""
        t, aid, ext, flags, data, _dlc, _ch, pos = frame
        stats, table = self.stats, self.table
        if flags & FLAG_REMOTE:
            stats.remote += 1
            return None
        if flags & FLAG_ERROR:
            stats.error += 1
            return None
        entry = (table.extended if ext else table.standard).get(aid)
        if entry is None:
            known, entry = (True, None) if (aid, ext) in table.no_signals else table.resolve(aid, ext)
            if entry is None:
                if known:
                    stats.no_signals += 1
                else:
                    stats.unknown[id_text(aid, ext)] += 1
                return None
        n = len(data)
        if n == entry.length:
            return entry, data, entry.cells
        name = entry.name
        if name not in stats.short and name not in stats.long:
            stats.first_size[name] = (
                id_text(aid, ext),
                self.trace.where(pos),
                f"{n} data bytes, DBC message {name} has {entry.length}",
            )
        if n < entry.length:
            stats.short[name] += 1
            return entry, data, entry.truncated
        stats.long[name] += 1
        return entry, data[: entry.length], entry.cells

    def refuse(self, entry: _Entry, frame: Frame, error: DecodeError) -> None:
        """cantools refuses this frame (e.g. an undefined multiplexer value): counted per message."""
        stats, name = self.stats, entry.name
        if name not in stats.refused:
            reason = " ".join(str(error).split()) or type(error).__name__
            stats.first_refused[name] = (
                id_text(frame.arbitration_id, frame.is_extended_id),
                self.trace.where(frame.pos),
                reason,
            )
        stats.refused[name] += 1

    def decoded(self, frames: Iterator[Frame]) -> Iterator[tuple[float, _Entry, str, int]]:
        """(time from the first frame, entry, cells, frame ID) of every decodable frame; counts the rest."""
        t0 = self.stats.t_first_s or 0.0
        standard, extended = self.table.standard, self.table.extended
        n = decoded = 0
        tick, every = self.tick, PROGRESS_EVERY_FRAMES
        it = iter(frames)
        try:
            # with progress: chunks of `every` frames (islice), so the per-frame loop is unchanged
            while True:
                start = n
                for frame in it if tick is None else islice(it, every):
                    n += 1
                    # fast path: a plain data frame of a known ID with the DBC length
                    entry = (extended if frame.is_extended_id else standard).get(frame.arbitration_id)
                    data = frame.data
                    if entry is None or frame.flags & (FLAG_REMOTE | FLAG_ERROR) or len(data) != entry.length:
                        found = self.entry_for(frame)
                        if found is None:
                            continue
                        entry, data, fn = found
                    else:
                        fn = entry.cells
                    cells: str | None
                    try:
                        cells = fn(data)
                    except DecodeError as e:
                        self.refuse(entry, frame, e)
                        continue
                    decoded += 1
                    yield frame.t_s - t0, entry, cells, frame.arbitration_id
                if tick is None or n - start < every:
                    break
                tick(n)
        finally:
            self.stats.frames += n
            self.stats.decoded += decoded

    def frame_blocks(self, frames: Iterator[Frame] | None = None, blocks: Iterator[FrameBlock] | None = None) -> None:
        """Frame rows without hold, a block of frames at a time (``blocks`` as a bulk reader gives
        them, else blocks of the tuples ``frames``): the full-length frames of the messages of
        :class:`~hilbench.replay.vecdecode.CellTable` found by a sorted-key search and decoded
        and written as text together (no per-frame Python), the rows assembled in bounded
        buffers (:mod:`hilbench.replay.rowblock`); other batch-decodable messages per message
        (:class:`~hilbench.replay.vecdecode.BatchDecoder`), every other frame by :meth:`entry_for`
        and its message's cells function."""
        stats = self.stats
        n = decoded = 0
        try:
            for block in _resliced(_tuple_blocks(frames or iter(())) if blocks is None else blocks):
                if stats.t_first_s is None:
                    stats.t_first_s = float(block.t[0])
                n += len(block)
                decoded += self._block_rows(block)
                if self.tick is not None and n % PROGRESS_EVERY_FRAMES == 0:
                    self.tick(n)
        finally:
            stats.frames += n
            stats.decoded += decoded

    def _block_rows(self, block: FrameBlock) -> int:
        """Decode and write the rows of one block; returns the rows written."""
        table, rows = self.table, self.rows
        t0 = self.stats.t_first_s or 0.0
        n = len(block)
        keys = table.vec_keys
        fast = np.zeros(n, dtype=bool)
        where = np.zeros(n, dtype=np.int64)
        if keys.size:
            where = np.minimum(np.searchsorted(keys, 2 * block.aid + block.ext), keys.size - 1)
            fast = (
                (keys[where] == 2 * block.aid + block.ext)
                & (block.flags & (FLAG_REMOTE | FLAG_ERROR) == 0)
                & (block.length == table.vec_length[where])
            )
        keep = fast.copy()
        j1939 = table.j1939
        pg = np.zeros(n, dtype=bool)  # J1939 DBCs: rows with sa and priority
        if j1939 and keys.size:
            pg = (table.vec_j1939[where] != 0) & fast
        groups: dict[int, tuple[BatchDecoder, _Entry, list[int], list[bytes]]] = {}
        slow: list[tuple[int, int, int, str]] = []
        for i in np.flatnonzero(~fast).tolist():
            frame = block.frame(i)
            found = self.entry_for(frame)
            if found is None:
                continue
            entry, data, fn = found
            if j1939:
                pg[i] = entry.j1939
            if entry.batch is not None and fn is entry.cells:  # full length: this message's batch
                group = groups.get(entry.index)
                if group is None:
                    group = groups[entry.index] = (entry.batch, entry, [], [])
                group[2].append(i)
                group[3].append(data)
                keep[i] = True
                continue
            try:
                cells = fn(data)
            except DecodeError as e:
                self.refuse(entry, frame, e)
                continue
            slow.append((i, entry.before, entry.k, cells))
            keep[i] = True
        row_of = np.cumsum(keep) - 1
        kept = np.flatnonzero(keep)
        if isinstance(rows, ParquetParts):
            self._typed_rows(rows, block, fast, where, row_of, kept, t0, pg[kept] if j1939 else None, groups, slow)
            return int(kept.size)
        heads = self._heads(block, kept, t0, pg[kept] if j1939 else None)
        out = RowBlock(len(table.columns) - 1, heads)
        if fast.any():
            hit = where[fast]
            blob, offsets, lengths = table.cell_table.cells(block.data[fast], table.vec_slot[hit])
            k = table.cell_table.k(table.vec_slot[hit])
            out.fill(row_of[fast], table.vec_before[hit], k, blob, lengths, offsets)
        for batch, entry, frame_numbers, payloads in groups.values():
            out.fill(row_of[frame_numbers], entry.before, entry.k, *batch.packed(payloads))
        for i, before, k_cells, cells in slow:
            out.cells(int(row_of[i]), before, k_cells, cells)
        for part, n_rows in out.parts(PART_BYTES, min(PART_ROWS, rows.part_rows), self.canvas):
            rows.write_block(part, n_rows)
        return int(kept.size)

    def _typed_rows(
        self,
        rows: ParquetParts,
        block: FrameBlock,
        fast: np.ndarray,
        where: np.ndarray,
        row_of: np.ndarray,
        kept: np.ndarray,
        t0: float,
        pg: np.ndarray | None,
        groups: dict[int, tuple[BatchDecoder, _Entry, list[int], list[bytes]]],
        slow: list[tuple[int, int, int, str]],
    ) -> None:
        """The rows of :meth:`_block_rows` handed to the Parquet sink as numbers (no CSV text): the
        cells of :class:`~hilbench.replay.vecdecode.CellTable` messages as it computes them, the
        text cells of the other paths as Python parses them (the value of the CSV cell)."""
        table = self.table
        n_rows = int(kept.size)
        first = 3 if table.j1939 else 1  # column of the first signal
        every = np.arange(n_rows, dtype=np.int64)
        time_s = _time_values(block.t[kept] - t0)
        cells: list[Cells] = [(every, np.zeros(n_rows, dtype=np.int64), time_s, time_s)]
        if pg is not None and pg.any():
            at = np.flatnonzero(pg)
            aid = block.aid[kept][at]
            for col, value in ((1, aid & 0xFF), (2, (aid >> 26) & 7)):
                cells.append((at, np.full(at.size, col, dtype=np.int64), value, value))
        if fast.any():
            hit = where[fast]
            frame, j, ints, floats = table.cell_table.values(block.data[fast], table.vec_slot[hit])
            cells.append((row_of[fast][frame], first + table.vec_before[hit][frame] + j, ints, floats))
        texts = [(int(row_of[i]), before, text) for i, before, _k, text in slow]
        for batch, entry, frame_numbers, payloads in groups.values():
            texts += zip(row_of[frame_numbers].tolist(), [entry.before] * len(payloads), batch.cells(payloads))
        if texts:
            cells.append(_text_cells(texts, first, table.types))
        rows.put(n_rows, cells)

    def _heads(
        self, block: FrameBlock, kept: np.ndarray, t0: float, pg: np.ndarray | None
    ) -> list[str] | tuple[np.ndarray, np.ndarray]:
        """The time column of the rows of frames ``kept`` (and with ``pg``, J1939 DBCs: ``sa`` and
        ``priority`` where it is set, else empty)."""
        rel = block.t[kept] - t0
        if pg is None and (text := micro_text(rel)) is not None:
            return text
        heads = [f"{r:.6f}" for r in rel.tolist()]
        if pg is not None:
            aid = block.aid[kept]
            for h, (a, is_pg) in enumerate(zip(aid.tolist(), pg.tolist(), strict=True)):
                heads[h] += f",{a & 0xFF},{(a >> 26) & 7}" if is_pg else ",,"
        return heads

    def frame_rows(self, frames: Iterator[Frame], hold: bool) -> None:
        held = self.table.empty_cells()
        rows = self.rows
        buf, batch = rows.buf, rows.batch_rows
        append = buf.append
        j1939 = self.table.j1939
        ids = ""
        for r, entry, cells, aid in self.decoded(frames):
            if j1939:  # the sa and priority columns
                ids = f",{aid & 0xFF},{(aid >> 26) & 7}" if entry.j1939 else ",,"
            if hold:
                held[entry.index] = _merge(held[entry.index], cells) if entry.multiplexed else cells
                append(f"{r:.6f}{ids},{','.join(held)}\n")
            else:
                append(f"{r:.6f}{ids}{entry.prefix}{cells}{entry.suffix}\n")
            if len(buf) >= batch:
                rows.flush()

    def grid_rows(self, frames: Iterator[Frame], period_s: float) -> None:
        held = self.table.empty_cells()
        rows = self.rows
        buf, batch = rows.buf, rows.batch_rows
        append = buf.append
        k: int | None = None
        r = 0.0
        for t, entry, cells, _aid in self.decoded(frames):
            r = round(t, 6)  # the time column's resolution (1 µs)
            if k is None:  # first row: the first grid time at or after the first value
                k = max(0, math.floor(r / period_s) - 1)
                while round(k * period_s, 6) < r:
                    k += 1
            while (g := round(k * period_s, 6)) < r:
                append(f"{g:.6f},{','.join(held)}\n")
                k += 1
                if len(buf) >= batch:
                    rows.flush()
            held[entry.index] = _merge(held[entry.index], cells) if entry.multiplexed else cells
        if k is not None:
            while (g := round(k * period_s, 6)) <= r:
                append(f"{g:.6f},{','.join(held)}\n")
                k += 1
