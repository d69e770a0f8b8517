"""The DBC a trace is decoded with by default, and the IDs a node sends (for ``--exclude-node``).

Loading is :func:`hilbench.protocol.dbc.load_trace_dbc`.
"""

from __future__ import annotations

from pathlib import Path

from cantools.database.can.database import Database

from hilbench.errors import DbcError
from hilbench.paths import DEFAULT_DBC


def default_dbc() -> Path | None:
    """The bench DBC (``dbc/hilbench.dbc``) when the checkout has one."""
    return DEFAULT_DBC if DEFAULT_DBC.is_file() else None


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
