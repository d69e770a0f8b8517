"""Live-bus interlocks of ``replay --to`` (issue 12 item 11): dry run, node choice, listen first.

On any channel that can reach another process or a real node (every interface but
python-can's in-process ``virtual``):

* the operator must say which nodes the trace replaces: ``--exclude-node NODE`` (the
  nodes that are live on the bus keep sending themselves) or ``--all-nodes`` (the trace
  stands in for every node) — replaying a whole bench trace onto a bus with real
  controllers would otherwise put a second PC (``PC_TrainCmd``) next to the real one;
* before the first frame the replay listens (:func:`~hilbench.transport.guard.listen_before_send`)
  for the IDs it is about to send and refuses if another node already sends one (unless
  ``--force``).

``--dry-run`` prints what would be sent (frames per ID) and opens no bus.
"""

from __future__ import annotations

from collections import Counter
from typing import Any

from hilbench.errors import ConfigError
from hilbench.replay.badinput import BadInput
from hilbench.replay.selection import Selection, SelectionCounts, select
from hilbench.transport.frames import FLAG_ERROR
from hilbench.transport.guard import is_live, listen_before_send

__all__ = ["frames_to_send", "require_node_choice", "dry_run_lines", "guard_replay"]


def frames_to_send(trace: Any, selection: Selection, *, error_frames: bool, skip_bad: bool) -> Counter[int]:
    """Frames per (11-bit or 29-bit) ID the replay would send (one pass over the trace)."""
    ids: Counter[int] = Counter()
    _, frames = select(trace.frames(BadInput(skip_bad=skip_bad)), selection, SelectionCounts())
    for frame in frames:
        if frame.flags & FLAG_ERROR and not error_frames:
            continue
        ids[frame.arbitration_id | (0x8000_0000 if frame.is_extended_id else 0)] += 1
    return ids


def require_node_choice(interface: str, channel: str, exclude_node: list[str], all_nodes: bool) -> None:
    if not is_live(interface) or exclude_node or all_nodes:
        return
    raise ConfigError(
        f"--to {channel} with --interface {interface} is a live bus: say which nodes the trace "
        f"replaces: --exclude-node NODE (nodes live on the bus) or --all-nodes (see --dry-run)"
    )


def _name(key: int, names: dict[int, str]) -> str:
    if key & 0x8000_0000:
        return f"{key & 0x1FFF_FFFF:08X}x"
    return f"{key:03X} {names[key]}" if key in names else f"{key:03X}"


def dry_run_lines(target: str, ids: Counter[int], names: dict[int, str]) -> list[str]:
    total = sum(ids.values())
    lines = [f"dry run: would send {total} frames of {len(ids)} IDs to {target}:"]
    lines += [f"  {_name(k, names)}: {n}" for k, n in sorted(ids.items())]
    return lines


def guard_replay(
    interface: str, channel: str, ids: Counter[int], names: dict[int, str], *, window_s: float, force: bool
) -> None:
    std = {k: names.get(k, f"{k:03X}") for k in ids if not k & 0x8000_0000}
    listen_before_send(interface, channel, std, window_s=window_s, force=force, what="this replay")
