"""Decoded rows as an ASAM MDF 4 file (``--out FILE.mf4``), written with asammdf.

One channel group per DBC message (frame rows): its master channel is the time of that
message's frames (s, from the first frame of the file, as the CSV's ``time_s``), one
channel per signal named ``<Message>.<Signal>`` with its DBC unit and physical values
(scale/offset applied: ``float64``, or ``int64``/``uint64`` where cantools gives integers).
A signal left empty in a row (another multiplexer branch, a short frame) is an invalid
sample (MDF invalidation bit).  Integer signals with a value table and no scaling carry it
as an MDF value-to-text conversion: asammdf's ``get(name)`` gives the names, ``get(name,
raw=True)`` the numbers.  With ``--hold`` or ``--period`` every row holds every signal:
one channel group ``signals`` with the row times as master.  J1939 DBCs add per group the
channels ``<Message>.sa`` and ``<Message>.priority``.

The rows arrive as the CSV text of the decoder (:mod:`hilbench.replay.sinks`), parsed per
batch by pyarrow's CSV reader into typed columns (every sample equal to the CSV cell by
construction), split into the groups and written streaming: once :data:`FLUSH_CELLS` samples
are buffered, every group's are written, its first as an asammdf ``append`` (the channel
group, units, conversions), then ``extend`` (one more LZ-compressed data block in asammdf's
temporary file, beside the output) so memory stays bounded whatever the trace length;
:meth:`Mf4Rows.close` saves the file (copying the blocks).  Groups are in DBC order among
the messages seen before the first write, then in order of their first samples.
A row none of whose group's signals has a value (a 0-byte frame) gives that group no sample.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from cantools.database.can.message import Message as DbcMessage
from cantools.database.can.signal import Signal as DbcSignal

from hilbench.errors import ReplayError
from hilbench.replay.sinks import TypedBatches

_BATCH_CELLS = 1 << 21  # cells split into the groups at once (rows = this / columns, at least 1024)
FLUSH_CELLS = 1 << 20  # samples (times and values) buffered before they are written
_PIECES = 16  # a group's buffered pieces joined into one beyond this (few large arrays, not many small)


def require_asammdf(out_path: Path) -> None:
    """One line (exit 2) when asammdf is not installed, before any work."""
    try:
        import asammdf  # noqa: F401
    except ImportError as e:
        raise ReplayError(f"{out_path}: MF4 output needs asammdf: pip install 'hilbench[mf4]'") from e


@dataclass(frozen=True, slots=True)
class _Channel:
    column: int  # index among the row's columns
    name: str
    unit: str
    comment: str
    choices: dict[int, str] | None  # value-to-text conversion (integer, unscaled signals)


@dataclass(frozen=True, slots=True)
class _Group:
    name: str
    comment: str
    channels: tuple[_Channel, ...]  # sa/priority first (J1939), then the signals
    signals: tuple[int, ...]  # columns that decide whether a row belongs to this group


def _channel(column: int, name: str, signal: DbcSignal | None) -> _Channel:
    if signal is None:
        return _Channel(column, name, "", "", None)
    choices = None
    if signal.choices and signal.scale == 1 and signal.offset == 0 and not signal.is_float:
        choices = {int(k): str(v) for k, v in signal.choices.items()}
    comment = signal.comment if isinstance(signal.comment, str) else ""
    return _Channel(column, name, signal.unit or "", comment, choices)


def groups_of(messages: list[DbcMessage], columns: list[str], per_message: bool) -> list[_Group]:
    """Channel groups for ``columns`` (``time_s``, [``sa``, ``priority``,] the signals of ``messages``)."""
    first = columns.index(f"{messages[0].name}.{messages[0].signals[0].name}") if messages else len(columns)
    extra = list(range(1, first))  # sa, priority
    signals: list[tuple[DbcMessage, DbcSignal]] = [(m, s) for m in messages for s in m.signals]
    if not per_message:
        chans = [_channel(c, columns[c], None) for c in extra]
        chans += [_channel(first + i, f"{m.name}.{s.name}", s) for i, (m, s) in enumerate(signals)]
        return [_Group("signals", "every signal on the row times", tuple(chans), tuple(range(first, len(columns))))]
    groups = []
    column = first
    for m in messages:
        idx = m.frame_id
        own = [_channel(column + i, f"{m.name}.{s.name}", s) for i, s in enumerate(m.signals)]
        chans = [_channel(c, f"{m.name}.{columns[c]}", None) for c in extra] + own
        comment = f"CAN ID 0x{idx:X}{' (extended)' if m.is_extended_frame else ''}"
        groups.append(_Group(m.name, comment, tuple(chans), tuple(c.column for c in own)))
        column += len(m.signals)
    return groups


class _Pending:
    """A group's samples not yet written: pieces of (times, values per channel, valid per channel)."""

    __slots__ = ("pieces", "rows")

    def __init__(self) -> None:
        self.pieces: list[tuple[np.ndarray, list[np.ndarray], list[np.ndarray]]] = []
        self.rows = 0

    def add(self, t: np.ndarray, values: list[np.ndarray], valid: list[np.ndarray]) -> None:
        self.pieces.append((t, values, valid))
        self.rows += len(t)
        if len(self.pieces) >= _PIECES:
            self.pieces = [self._joined()]

    def _joined(self) -> tuple[np.ndarray, list[np.ndarray], list[np.ndarray]]:
        if len(self.pieces) == 1:
            return self.pieces[0]
        times, values, valid = zip(*self.pieces, strict=True)
        return (
            np.concatenate(times),
            [np.concatenate(c) for c in zip(*values, strict=True)],
            [np.concatenate(c) for c in zip(*valid, strict=True)],
        )

    def take(self) -> tuple[np.ndarray, list[np.ndarray], list[np.ndarray]]:
        joined = self._joined()
        self.pieces, self.rows = [], 0
        return joined


def _conversion(choices: dict[int, str] | None) -> dict[str, object] | None:
    """asammdf's dict form of a value-to-text conversion."""
    if not choices:
        return None
    conversion: dict[str, object] = {f"val_{i}": k for i, k in enumerate(choices)}
    conversion |= {f"text_{i}": v.encode() for i, v in enumerate(choices.values())}
    conversion["default"] = b""
    return conversion


class Mf4Rows(TypedBatches):
    """The row sink of :mod:`hilbench.replay.sinks` that writes an MF4 file, streaming."""

    def __init__(self, path: Path, columns: list[str], types: list[str], groups: list[_Group]) -> None:
        from asammdf import MDF

        super().__init__(columns, types, _BATCH_CELLS)
        self.path = path
        self.groups = groups
        self._waiting = [_Pending() for _ in groups]
        self._index: list[int | None] = [None] * len(groups)  # channel group in the file, once written
        self._cells = 0  # samples buffered in _waiting
        self._pending: list[Any] = []  # tables not yet split into the groups
        self._pending_rows = 0
        with open(path, "wb"):  # fails now (not after the decode) where the file cannot be written
            pass
        # the samples go to asammdf's temporary file: beside the output (not a RAM-backed /tmp)
        self._mdf = MDF(version="4.10", temporary_folder=str(path.parent))

    def write_block(self, data: bytes | memoryview, n_rows: int) -> None:
        if self.buf:
            self.flush()
        table = self.parse(data)
        self.n += table.num_rows
        self._pending.append(table)
        self._pending_rows += table.num_rows
        if self._pending_rows >= self.batch_rows:
            self._split()

    def _split(self) -> None:
        """The pending rows into the groups' buffers (one pass per batch of ``batch_rows``: the
        per-channel work is per batch, not per part the decoder hands over)."""
        table = self._pa.concat_tables(self._pending).combine_chunks()
        self._pending, self._pending_rows = [], 0
        if not table.num_rows:
            return
        columns = table.columns
        valid = {}
        for c in {c.column for g in self.groups for c in g.channels}:
            valid[c] = columns[c].is_valid().to_numpy(zero_copy_only=False)
        time_s = columns[0].to_numpy()
        for gi, group in enumerate(self.groups):
            rows = np.zeros(table.num_rows, dtype=bool)
            for c in group.signals:
                rows |= valid[c]
            if not rows.any():
                continue
            values, masks = [], []
            for ch in group.channels:
                col = columns[ch.column]
                fill = 0.0 if self._pa.types.is_floating(col.type) else 0
                values.append(col.fill_null(fill).to_numpy()[rows])
                masks.append(valid[ch.column][rows])
            t = time_s[rows]
            self._waiting[gi].add(t, values, masks)
            self._cells += len(t) * (1 + len(values))
        if self._cells >= FLUSH_CELLS:
            self._write()

    def _write(self) -> None:
        """Every group's buffered samples into the file (its channel group at its first samples)."""
        with self.whole():  # an asammdf call cut short leaves its group unsaveable
            self._write_groups()

    def _write_groups(self) -> None:
        from asammdf import Signal

        mdf = self._mdf
        for gi, group in enumerate(self.groups):
            if not self._waiting[gi].rows:
                continue
            t, values, valid = self._waiting[gi].take()
            index = self._index[gi]
            if index is not None:
                mdf.extend(index, [(t, None), *((v, ~m) for v, m in zip(values, valid, strict=True))])
                continue
            # invalidation bits on every channel from the start: later blocks may need them
            signals = [
                Signal(
                    v,
                    t,
                    name=ch.name,
                    unit=ch.unit,
                    comment=ch.comment,
                    conversion=_conversion(ch.choices),
                    invalidation_bits=~m,
                )
                for ch, v, m in zip(group.channels, values, valid, strict=True)
            ]
            mdf.append(signals, acq_name=group.name, comment=group.comment)
            self._index[gi] = len(mdf.groups) - 1
        self._cells = 0

    def close(self) -> None:
        mdf = self._mdf
        self.closing = True
        try:
            self.flush()
            if self._pending:
                self._split()
            self._write()
            written = Path(mdf.save(self.path, overwrite=True))
        except BaseException:
            if (named := self.path.with_suffix(".mf4")) != self.path:
                named.unlink(missing_ok=True)  # asammdf's name for the file of a save cut short
            raise
        finally:
            mdf.close()
        if written != self.path:  # asammdf may add a suffix
            os.replace(written, self.path)
