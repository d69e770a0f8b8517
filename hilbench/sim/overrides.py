"""Parameter overrides as small YAML files that ``extends:`` the original file.

A parameter study changes a few keys of a configuration or a scenario.  Rather than
patching frozen dataclasses, each change is written as a file of its own::

    extends: /abs/path/configs/vehicle.yaml
    ep_brake:
      inlet_valve: {orifice: {diameter_m: 0.004}}

and loaded through the same strict loader as any config, so a bad key path or value gives
the usual one line ``FILE: key.path: expected ..., got ...`` (FILE = the override file).

Key paths are dotted with optional list indices: ``ep_brake.output_chamber.volume_m3``,
``brake.steps[0].demand_m_s2``.  ``extends:`` merges mappings key by key but replaces
lists, so a path through a list copies that list from the base and changes one item.
"""

from __future__ import annotations

import copy
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

from hilbench.errors import ConfigError

__all__ = ["Key", "parse_key_path", "format_key_path", "override_tree", "write_override"]

Key = tuple[str | int, ...]
"""A parsed key path: mapping keys (str) and list indices (int)."""

_SEGMENT = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)")
_INDEX = re.compile(r"\[(\d+)\]")


def parse_key_path(text: str) -> Key:
    """``"a.b[2].c"`` → ``("a", "b", 2, "c")``.

    :raises ValueError: not a dotted key path (the message says what is expected).
    """
    parts: list[str | int] = []
    for seg in text.split("."):
        m = _SEGMENT.fullmatch(seg)
        if m is None:
            raise ValueError(f"expected a dotted key path such as ep_brake.output_chamber.volume_m3, got {text!r}")
        parts.append(m.group(1))
        parts.extend(int(i) for i in _INDEX.findall(m.group(2)))
    return tuple(parts)


def format_key_path(key: Key) -> str:
    out = ""
    for p in key:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else p)
    return out


def _set(node: Any, src: Any, key: Key, done: Key, value: Any, base_file: str) -> None:
    head, rest = key[0], key[1:]
    where = format_key_path(done + (head,))
    if isinstance(head, int):
        # node is a list copied from the base: change one item in place
        if head >= len(node):
            raise ConfigError(f"{base_file}: {format_key_path(done)}: expected an index < {len(node)}, got {head}")
        if rest:
            _set(node[head], node[head], rest, done + (head,), value, base_file)
        else:
            node[head] = value
        return
    if not isinstance(node, dict):
        raise ConfigError(f"{base_file}: {format_key_path(done)}: expected a mapping to hold {head!r}, got {node!r}")
    if not rest:
        node[head] = value
        return
    base_child = src.get(head) if isinstance(src, dict) else None
    if isinstance(rest[0], int):
        if head not in node:
            if not isinstance(base_child, list):
                raise ConfigError(f"{base_file}: {where}: expected a list in the base file, got {base_child!r}")
            node[head] = copy.deepcopy(base_child)
        _set(node[head], node[head], rest, done + (head,), value, base_file)
        return
    _set(node.setdefault(head, {}), base_child, rest, done + (head,), value, base_file)


def override_tree(base: dict[str, Any], assignments: Sequence[tuple[Key, Any]], base_file: str) -> dict[str, Any]:
    """The nested mapping that, merged over ``base`` by ``extends:``, sets every assignment.

    :raises ConfigError: a list index that the base does not have (names ``base_file``).
    """
    tree: dict[str, Any] = {}
    for key, value in assignments:
        _set(tree, base, key, (), value, base_file)
    return tree


def write_override(path: Path, extends: Path, tree: dict[str, Any], *, header: str = "") -> Path:
    """Write ``extends: EXTENDS`` plus ``tree`` to ``path`` (parent folders created)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    body = yaml.safe_dump({"extends": str(extends), **tree}, sort_keys=False, allow_unicode=True)
    text = "".join(f"# {line}\n" for line in header.splitlines()) + body
    path.write_text(text, encoding="utf-8")
    return path
