"""Load any DBC for trace work, and the IDs a node sends (for ``--exclude-node``)."""

from __future__ import annotations

import logging
from pathlib import Path

import cantools
from cantools.database.can.database import Database

from hilbench.errors import DbcError
from hilbench.paths import DEFAULT_DBC

LOG = logging.getLogger(__name__)


def default_dbc() -> Path | None:
    """The bench DBC (``dbc/hilbench.dbc``) when the checkout has one."""
    return DEFAULT_DBC if DEFAULT_DBC.is_file() else None


def load_dbc(path: Path | str) -> Database:
    """A cantools CAN database from ``path`` (any DBC/KCD/SYM/ARXML cantools reads).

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


def ids_sent_by(
    db: Database, nodes: list[str], dbc_path: Path | str, *, keep_shared: bool = False
) -> tuple[frozenset[tuple[int, bool]], list[str]]:
    """(frame id, is extended) of every message whose DBC senders include one of ``nodes``.

    A message the DBC lists several senders for (e.g. a blending message any BCU may
    send) is included too, unless ``keep_shared``: the replay must never fight the
    device under test, but a shared message may be the input it needs.  Returns the
    IDs and the names of the shared messages excluded.

    :raises DbcError: a node the DBC does not know, or one that sends nothing.
    """
    known = {n.name for n in db.nodes} | {s for m in db.messages for s in m.senders}
    ids: set[tuple[int, bool]] = set()
    shared: list[str] = []
    for node in nodes:
        if node not in known:
            raise DbcError(f"{dbc_path}: no node {node!r} (nodes: {', '.join(sorted(known)) or 'none'})")
        own = [m for m in db.messages if node in m.senders]
        if not own:
            raise DbcError(f"{dbc_path}: node {node!r} sends no message (no BO_ with it as sender)")
        for m in own:
            others = set(m.senders) - set(nodes)
            if others and keep_shared:
                continue
            if others and m.name not in shared:
                shared.append(m.name)
            ids.add((m.frame_id, m.is_extended_frame))
    return frozenset(ids), shared
