"""Reading one YAML file with bounded time and memory, strictly.

* at most :data:`MAX_BYTES` are read (configs are a few kB);
* the bytes must be UTF-8 (an error names the line and column of the first bad byte);
* parsed with libyaml's ``CSafeLoader`` where available (pure-Python ``SafeLoader`` else);
* before anything is constructed, the node graph is walked as the tree it expands to:
  an alias that contains itself, or more than :data:`MAX_NODES` nodes after alias
  expansion (an "alias bomb": 480 bytes can expand to 10⁹ nodes), is refused, and so is
  a key given twice in one mapping.

Every error is one line ``FILE:LINE: what`` (a :class:`~hilbench.errors.ConfigError`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from hilbench.errors import ConfigError

__all__ = ["MAX_BYTES", "MAX_NODES", "read_yaml"]

MAX_BYTES = 4 * 1024 * 1024
"""Largest YAML file read (bytes)."""
MAX_NODES = 200_000
"""Most nodes a document may have after alias expansion (the default config has ~2000)."""

_Loader: type = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def _line(node: yaml.Node) -> int:
    return node.start_mark.line + 1


def _check_tree(path: Path, root: yaml.Node) -> None:
    """Expanded size, self-containing aliases and duplicate keys, in O(MAX_NODES)."""
    count = 0
    on_path: set[int] = set()
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:
        node, leaving = stack.pop()
        if leaving:
            on_path.discard(id(node))
            continue
        count += 1
        if count > MAX_NODES:
            raise ConfigError(
                f"{path}:{_line(node)}: more than {MAX_NODES} YAML nodes after alias expansion "
                "(aliases nested too deep: an alias bomb?)"
            )
        if isinstance(node, yaml.ScalarNode):
            continue
        if id(node) in on_path:
            raise ConfigError(f"{path}:{_line(node)}: an alias refers to a node that contains it (recursive YAML)")
        on_path.add(id(node))
        stack.append((node, True))
        if isinstance(node, yaml.MappingNode):
            seen: dict[Any, int] = {}
            for k, v in node.value:
                if isinstance(k, yaml.ScalarNode) and k.tag != "tag:yaml.org,2002:merge":
                    if k.value in seen:
                        raise ConfigError(
                            f"{path}:{_line(k)}: {k.value}: duplicate key (first given on line "
                            f"{seen[k.value]}; each key once per mapping)"
                        )
                    seen[k.value] = _line(k)
                stack.append((v, False))
                stack.append((k, False))
        else:
            stack.extend((child, False) for child in reversed(node.value))


def _decode(path: Path, raw: bytes) -> str:
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as e:
        before = raw[: e.start]
        line = before.count(b"\n") + 1
        col = e.start - (before.rfind(b"\n") + 1) + 1
        raise ConfigError(f"{path}:{line}: not UTF-8 text (byte 0x{raw[e.start]:02x} at column {col})") from None


def read_yaml(path: str | Path) -> Any:
    """The plain data of YAML file ``path`` (dicts, lists, scalars).

    :raises ConfigError: missing/unreadable/too large file, not UTF-8, invalid YAML, an alias
        bomb or recursive alias, a duplicate key (one line naming the file and line).
    """
    path = Path(path)
    try:
        with open(path, "rb") as f:
            raw = f.read(MAX_BYTES + 1)
    except FileNotFoundError:
        raise ConfigError(f"{path}: file not found") from None
    except IsADirectoryError:
        raise ConfigError(f"{path}: expected a YAML file, got a directory") from None
    except OSError as e:
        raise ConfigError(f"{path}: cannot read ({e.strerror})") from None
    if len(raw) > MAX_BYTES:
        raise ConfigError(f"{path}: larger than {MAX_BYTES // (1024 * 1024)} MiB (a configuration is a few kB)")
    text = _decode(path, raw)
    loader = _Loader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _check_tree(path, node)
        return loader.construct_document(node)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise ConfigError(f"{path}:{where}: invalid YAML: {problem}") from None
    except RecursionError:
        raise ConfigError(f"{path}: YAML nested too deeply") from None
    finally:
        loader.dispose()
