"""Load DBCs (the one owner of cantools loading) and describe the bench DBC's messages.

Two loaders, two policies: :func:`load_bench_dbc` for the bench DBC a session runs on
(strict, bench rules, a :class:`BenchDbc`), :func:`load_trace_dbc` for any DBC a trace is
decoded with (cantools' formats, lenient, a plain cantools ``Database``).

:func:`load_bench_dbc` parses with cantools ``strict=True`` and then checks the bench rules
(nodes, standard IDs, cycle times, E2E layout and unique data IDs).  Everything the
hot path needs per message is derived here once (:class:`MessageInfo`), so the loop
never looks anything up by name.  Config-dependent checks (required messages and
signals, units, value ranges) are in :mod:`hilbench.protocol.layout`.
"""

from __future__ import annotations

import hashlib
import logging
import re
from dataclasses import dataclass
from pathlib import Path
from typing import cast

import cantools
from cantools.database.can import Database, Message

from hilbench.errors import DbcError

__all__ = [
    "MessageInfo",
    "BenchDbc",
    "load_bench_dbc",
    "load_trace_dbc",
    "decode_numbers",
    "CRC_SIGNAL",
    "COUNTER_SIGNAL",
    "PROFILES",
    "REQUIRED_NODES",
]

CRC_SIGNAL = "CRC8"
COUNTER_SIGNAL = "AliveCounter"
DATA_ID_ATTR = "HbDataId"
PROFILE_ATTR = "HbProfile"
PROFILES = ("base", "valve_test", "controller_only", "driver")
REQUIRED_NODES = ("PC", "BCU1", "BCU2", "BCU3", "BCU4", "BCU5", "BCU6")

LOG = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True)
class MessageInfo:
    name: str
    frame_id: int
    dlc: int
    cycle_s: float
    """``GenMsgCycleTime`` in s (0.0 = event-driven)."""
    senders: tuple[str, ...]
    receivers: frozenset[str]
    profile: str
    data_id: int
    """E2E data ID (``HbDataId``); 0 = not protected."""
    signals: tuple[str, ...]
    """Data signals in DBC order, without the E2E signals."""
    units: tuple[str, ...]
    minimum: tuple[float, ...]
    maximum: tuple[float, ...]
    resolution: tuple[float, ...]

    @property
    def protected(self) -> bool:
        return self.data_id != 0

    def index(self, signal: str) -> int:
        return self.signals.index(signal)


@dataclass(frozen=True, slots=True)
class BenchDbc:
    path: Path
    sha256: str
    db: Database
    nodes: tuple[str, ...]
    messages: dict[str, MessageInfo]
    by_id: dict[int, MessageInfo]

    def message(self, name: str) -> MessageInfo:
        try:
            return self.messages[name]
        except KeyError:
            raise DbcError(f"{self.path}: no message {name!r}") from None

    def cantools_message(self, name: str) -> Message:
        return self.db.get_message_by_name(name)


def _attr(msg: Message, name: str, default: int) -> int | float | str:
    """A message attribute's value (cantools: int, float or str as the DBC declares)."""
    attrs = msg.dbc.attributes if msg.dbc is not None else {}
    return attrs[name].value if name in attrs else default


def _bo_line(path: Path, name: str) -> str:
    """The line of ``BO_ <id> <name>:`` in the DBC ('?' if not found)."""
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError:
        return "?"
    m = re.search(rf"^[ \t]*BO_[ \t]+\d+[ \t]+{re.escape(name)}[ \t]*:", text, re.MULTILINE)
    return str(text.count("\n", 0, m.start()) + 1) if m else "?"


def _check_e2e_signal(path: Path, msg: Message, name: str, start: int, length: int) -> None:
    try:
        sig = msg.get_signal_by_name(name)
    except KeyError:
        raise DbcError(f"{path}: message {msg.name}: E2E-protected ({DATA_ID_ATTR}) but has no signal {name}") from None
    ok = (
        sig.start == start
        and sig.length == length
        and sig.byte_order == "little_endian"
        and not sig.is_signed
        and sig.scale == 1
        and sig.offset == 0
    )
    if not ok:
        raise DbcError(
            f"{path}: message {msg.name}: signal {name}: expected bits {start}|{length}@1+ (1,0), "
            f"got {sig.start}|{sig.length} {sig.byte_order} scale {sig.scale} offset {sig.offset}"
        )


def _info(path: Path, msg: Message) -> MessageInfo:
    data_id = int(_attr(msg, DATA_ID_ATTR, 0))
    profile_raw = _attr(msg, PROFILE_ATTR, 0)
    profile = (
        PROFILES[profile_raw] if isinstance(profile_raw, int) and 0 <= profile_raw < len(PROFILES) else str(profile_raw)
    )
    if profile not in PROFILES:
        raise DbcError(f"{path}: message {msg.name}: {PROFILE_ATTR} {profile!r} is not one of {', '.join(PROFILES)}")
    if msg.is_extended_frame or msg.is_fd:
        raise DbcError(f"{path}: message {msg.name}: the bench bus is classic CAN with 11-bit IDs")
    if not 0 <= msg.length <= 8:
        raise DbcError(
            f"{path}:{_bo_line(path, msg.name)}: message {msg.name}: DLC {msg.length}: expected 0..8 data "
            "bytes (the bench bus is classic CAN)"
        )
    if data_id:
        _check_e2e_signal(path, msg, CRC_SIGNAL, 0, 8)
        _check_e2e_signal(path, msg, COUNTER_SIGNAL, 8, 4)
    if msg.is_multiplexed():
        raise DbcError(f"{path}: message {msg.name}: multiplexed messages are not used on the bench bus")
    data = [s for s in msg.signals if s.name not in (CRC_SIGNAL, COUNTER_SIGNAL)]
    ranges: list[tuple[float, float]] = []
    for s in data:
        if s.minimum is None or s.maximum is None:
            raise DbcError(f"{path}: message {msg.name}: signal {s.name} has no [min|max] range")
        ranges.append((float(s.minimum), float(s.maximum)))
    receivers = frozenset(r for s in msg.signals for r in s.receivers)
    return MessageInfo(
        name=msg.name,
        frame_id=msg.frame_id,
        dlc=msg.length,
        cycle_s=(msg.cycle_time or 0) / 1000.0,
        senders=tuple(msg.senders),
        receivers=receivers,
        profile=profile,
        data_id=data_id,
        signals=tuple(s.name for s in data),
        units=tuple(s.unit or "" for s in data),
        minimum=tuple(lo for lo, _ in ranges),
        maximum=tuple(hi for _, hi in ranges),
        resolution=tuple(float(s.scale) for s in data),
    )


def load_bench_dbc(path: str | Path) -> BenchDbc:
    """Parse and validate the bench DBC (strict; bench rules).

    :raises DbcError: one line naming the file and the first problem.
    """
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as e:
        raise DbcError(f"{path}: cannot read DBC ({e.strerror})") from None
    try:
        db = cantools.database.load_string(raw.decode("utf-8", errors="replace"), database_format="dbc", strict=True)
    except Exception as e:  # cantools raises ParseError, Error, ValueError...
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise DbcError(f"{path}: invalid DBC: {first}") from None
    if not isinstance(db, Database):  # load_string(database_format="dbc") returns a CAN database
        raise DbcError(f"{path}: not a CAN database")
    nodes = tuple(n.name for n in db.nodes)
    missing = [n for n in REQUIRED_NODES if n not in nodes]
    if missing:
        raise DbcError(f"{path}: DBC lacks node(s) {', '.join(missing)} (BU_ must list {' '.join(REQUIRED_NODES)})")
    infos = [_info(path, m) for m in db.messages]
    seen: dict[int, str] = {}
    for i in infos:
        if i.data_id:
            if i.data_id in seen:
                raise DbcError(
                    f"{path}: message {i.name}: {DATA_ID_ATTR} {i.data_id:#06x} already used by {seen[i.data_id]}"
                )
            seen[i.data_id] = i.name
        for s in i.senders:
            if s not in nodes:
                raise DbcError(f"{path}: message {i.name}: sender {s} is not a node of the DBC")
    return BenchDbc(
        path=path,
        sha256=hashlib.sha256(raw).hexdigest(),
        db=db,
        nodes=nodes,
        messages={i.name: i for i in infos},
        by_id={i.frame_id: i for i in infos},
    )


def load_trace_dbc(path: Path | str) -> Database:
    """A cantools CAN database from ``path`` (any DBC/KCD/SYM/ARXML cantools reads), for trace work.

    Loads strictly first; a file that only fails cantools' strict checks (e.g.
    overlapping signals) is loaded again non-strictly with a warning.  When the
    non-strict load fails too, its error is the one named (it is what stopped it).

    :raises DbcError: ``FILE: reason`` when it cannot be read or parsed.
    """
    p = Path(path)
    if not p.is_file():
        raise DbcError(f"{p}: no such DBC file")
    fmt = _FORMATS.get(p.suffix.lower())  # by suffix: errors of that parser only, not of all five
    try:
        db = cantools.database.load_file(p, database_format=fmt, strict=True)
    except Exception as strict_error:  # cantools raises ParseError, ValueError, UnsupportedDatabaseFormatError...
        try:
            db = cantools.database.load_file(p, database_format=fmt, strict=False)
        except Exception as error:  # what stopped it: the strict checks' complaint may be another one
            raise DbcError(f"{p}: cannot load DBC: {_one_line(error)}") from error
        LOG.warning("%s: loaded non-strictly: %s", p, _one_line(strict_error))
    if not isinstance(db, Database):
        raise DbcError(f"{p}: not a CAN database (diagnostics file?)")
    return db


_FORMATS = {".dbc": "dbc", ".kcd": "kcd", ".sym": "sym", ".arxml": "arxml"}


def _one_line(error: Exception) -> str:
    """The parser's own message: cantools wraps it as ``DBC: "..."``; one line."""
    inner = next((getattr(error, f"e_{f}") for f in _FORMATS.values() if getattr(error, f"e_{f}", None)), None)
    return " ".join(str(inner if inner is not None else error).split()) or type(error).__name__


def decode_numbers(msg: Message, data: bytes, allow_truncated: bool = False) -> dict[str, float]:
    """``msg``'s signals in ``data`` as scaled numbers (no choice names): what cantools
    returns with ``decode_choices=False``, typed as such (``allow_truncated``: only the
    signals wholly within a short frame)."""
    return cast("dict[str, float]", msg.decode(data, decode_choices=False, allow_truncated=allow_truncated))
