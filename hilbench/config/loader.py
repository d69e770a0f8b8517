"""Strict YAML → frozen dataclass loading.

YAML is parsed once here; no dict crosses this boundary.  Rules:

* unknown keys are refused, missing keys without a default are refused;
* every value is type-checked against the dataclass annotation;
* numeric bounds come from field metadata (see :func:`param`); a parameter without an upper
  bound is held to its unit's plausibility ceiling (:mod:`hilbench.config.plausibility`);
* ``__post_init__`` may raise ``ValueError`` for cross-field checks; the message
  is re-raised with the key path of that object;
* the file is read by :func:`~hilbench.config.yamlread.read_yaml` (bounded size and alias
  expansion, UTF-8, duplicate keys refused);
* a file may start with ``extends: [a.yaml, b.yaml]`` (paths relative to the
  file): those are deep-merged first, later files override earlier ones, and every
  error names the file the offending key came from.

Every error is one line: ``FILE: key.path: what was expected, got what``.
"""

from __future__ import annotations

import dataclasses
import re
import types
import typing
from pathlib import Path
from typing import Any, Literal, TypeVar, get_args, get_origin, get_type_hints

from hilbench.config.plausibility import ceiling
from hilbench.config.yamlread import read_yaml
from hilbench.errors import ConfigError

T = TypeVar("T")

__all__ = ["param", "load_yaml", "build", "load_config_file", "load_section", "ConfigError", "Origins"]

_MISSING = dataclasses.MISSING
_FLOAT_RE = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)")
_FIELD_PATH = re.compile(r"[A-Za-z_]\w*(\[\d+\])*(\.[A-Za-z_]\w*(\[\d+\])*)*")


def param(
    default: Any = _MISSING,
    *,
    unit: str = "",
    source: str = "",
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
    doc: str = "",
) -> Any:
    """A dataclass field with unit, source tag ([S#]/[M]/[G]) and bounds."""
    meta = {"unit": unit, "source": source, "gt": gt, "ge": ge, "lt": lt, "le": le, "doc": doc}
    if default is _MISSING:
        return dataclasses.field(metadata=meta)
    if isinstance(default, (list, dict, set)):
        raise TypeError("mutable default")
    return dataclasses.field(default=default, metadata=meta)


class Origins:
    """Maps key paths to the file that supplied them (for error messages)."""

    def __init__(self, default_file: str) -> None:
        self.default_file = default_file
        self._by_path: dict[str, str] = {}

    def set(self, path: str, file: str) -> None:
        self._by_path[path] = file

    def file_of(self, path: str) -> str:
        p = path
        while p:
            if p in self._by_path:
                return self._by_path[p]
            if "." in p or "[" in p:
                cut = max(p.rfind("."), p.rfind("["))
                p = p[:cut]
            else:
                break
        return self._by_path.get(p, self.default_file)

    def error(self, path: str, msg: str) -> ConfigError:
        where = f"{path}: " if path else ""
        return ConfigError(f"{self.file_of(path)}: {where}{msg}")


def _read_yaml(path: Path) -> Any:
    return read_yaml(path)  # bounded size and alias expansion, UTF-8, no duplicate keys


def _merge(base: Any, over: Any, path: str, file: str, origins: Origins) -> Any:
    if isinstance(base, dict) and isinstance(over, dict):
        if path:
            origins.set(path, file)  # cross-field errors of this object name the overriding file
        out = dict(base)
        for k, v in over.items():
            sub = f"{path}.{k}" if path else str(k)
            out[k] = _merge(base.get(k), v, sub, file, origins) if k in base else _mark(v, sub, file, origins)
        return out
    return _mark(over, path, file, origins)


def _mark(value: Any, path: str, file: str, origins: Origins) -> Any:
    origins.set(path, file)
    if isinstance(value, dict):
        for k, v in value.items():
            _mark(v, f"{path}.{k}" if path else str(k), file, origins)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            _mark(v, f"{path}[{i}]", file, origins)
    return value


def load_yaml(path: str | Path, origins: Origins | None = None, _depth: int = 0) -> tuple[dict[str, Any], Origins]:
    """Read a YAML mapping, resolving ``extends:``; returns (data, origins)."""
    path = Path(path)
    origins = origins or Origins(str(path))
    if _depth > 8:
        raise ConfigError(f"{path}: extends: nesting deeper than 8 files (a cycle?)")
    raw = _read_yaml(path)
    if raw is None:
        raw = {}
    if not isinstance(raw, dict):
        raise ConfigError(f"{path}: expected a mapping at the top level, got {type(raw).__name__}")
    ext = raw.pop("extends", None)
    merged: dict[str, Any] = {}
    if ext is not None:
        if isinstance(ext, str):
            ext = [ext]
        if not isinstance(ext, list) or not all(isinstance(e, str) for e in ext):
            raise ConfigError(f"{path}: extends: expected a file name or a list of file names")
        for e in ext:
            sub, _ = load_yaml(path.parent / e, origins, _depth + 1)
            merged = _merge(merged, sub, "", str(path.parent / e), origins)
    merged = _merge(merged, raw, "", str(path), origins)
    return merged, origins


def _describe(tp: Any) -> str:
    origin = get_origin(tp)
    if tp is float:
        return "a number"
    if tp is int:
        return "an integer"
    if tp is bool:
        return "true or false"
    if tp is str:
        return "a string"
    if origin is Literal:
        return "one of " + ", ".join(repr(a) for a in get_args(tp))
    if origin in (tuple, list):
        return "a list"
    if dataclasses.is_dataclass(tp):
        return "a mapping"
    if origin is dict:
        return "a mapping"
    return str(tp)


def _check_bounds(value: float, meta: typing.Mapping[str, Any], path: str, origins: Origins) -> None:
    unit = f" {meta.get('unit')}" if meta.get("unit") else ""
    for key, op, word in (
        ("gt", float.__gt__, ">"),
        ("ge", float.__ge__, ">="),
        ("lt", float.__lt__, "<"),
        ("le", float.__le__, "<="),
    ):
        lim = meta.get(key)
        if lim is not None and not op(float(value), float(lim)):
            raise origins.error(path, f"expected a value {word} {lim:g}{unit}, got {value!r}")
    if meta.get("le") is None and meta.get("lt") is None:
        top = ceiling(meta.get("unit") or "")
        if top is not None and abs(float(value)) > top:
            raise origins.error(
                path,
                f"expected a value of magnitude <= {top:g}{unit} (physical plausibility "
                f"bound of {meta.get('unit')}), got {value!r}",
            )


def _convert(tp: Any, value: Any, path: str, origins: Origins, meta: typing.Mapping[str, Any]) -> Any:
    origin = get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = get_args(tp)
        if value is None and type(None) in args:
            return None
        non_none = [a for a in args if a is not type(None)]
        if len(non_none) == 1:
            return _convert(non_none[0], value, path, origins, meta)
        for a in non_none:
            try:
                return _convert(a, value, path, origins, meta)
            except ConfigError:
                continue
        raise origins.error(path, f"expected {' or '.join(_describe(a) for a in non_none)}, got {value!r}")
    if tp is Any:
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise origins.error(path, f"expected true or false, got {value!r}")
        return value
    if tp is float:
        if isinstance(value, str) and _FLOAT_RE.fullmatch(value.strip()):
            value = float(value)  # YAML 1.1 reads 1e-8 (no dot) as a string
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise origins.error(path, f"expected a number, got {value!r}")
        v = float(value)
        if v != v or v in (float("inf"), float("-inf")):
            raise origins.error(path, f"expected a finite number, got {value!r}")
        _check_bounds(v, meta, path, origins)
        return v
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise origins.error(path, f"expected an integer, got {value!r}")
        _check_bounds(float(value), meta, path, origins)
        return value
    if tp is str:
        if not isinstance(value, str):
            raise origins.error(path, f"expected a string, got {value!r}")
        return value
    if origin is Literal:
        allowed = get_args(tp)
        if value not in allowed:
            raise origins.error(path, f"expected one of {', '.join(repr(a) for a in allowed)}, got {value!r}")
        return value
    if origin in (tuple, list):
        if not isinstance(value, list):
            raise origins.error(path, f"expected a list, got {value!r}")
        args = get_args(tp)
        if origin is tuple and len(args) == 2 and args[1] is Ellipsis:
            item_tps = [args[0]] * len(value)
        elif origin is tuple:
            if len(value) != len(args):
                raise origins.error(path, f"expected a list of {len(args)} items, got {len(value)}")
            item_tps = list(args)
        else:
            item_tps = [args[0] if args else Any] * len(value)
        items = [_convert(t, v, f"{path}[{i}]", origins, meta) for i, (t, v) in enumerate(zip(item_tps, value))]
        return tuple(items) if origin is tuple else items
    if origin is dict:
        if not isinstance(value, dict):
            raise origins.error(path, f"expected a mapping, got {value!r}")
        kt, vt = get_args(tp) or (str, Any)
        return {
            _convert(kt, k, path, origins, {}): _convert(vt, v, f"{path}.{k}", origins, meta) for k, v in value.items()
        }
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        return build(tp, value, path, origins)
    raise TypeError(f"unsupported field type {tp!r} at {path}")


def build(cls: type[T], data: Any, path: str = "", origins: Origins | None = None) -> T:
    """Build dataclass ``cls`` from plain YAML data, strictly."""
    origins = origins or Origins("<config>")
    if not isinstance(data, dict):
        raise origins.error(path, f"expected a mapping, got {data!r}")
    hints = get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}  # type: ignore[arg-type]  # T is any dataclass; no bound in typing
    unknown = [k for k in data if k not in fields]
    if unknown:
        k = unknown[0]
        sub = f"{path}.{k}" if path else str(k)
        raise origins.error(sub, f"unknown key (expected one of: {', '.join(fields)})")
    kwargs: dict[str, Any] = {}
    for name, f in fields.items():
        sub = f"{path}.{name}" if path else name
        if name not in data:
            if f.default is _MISSING and f.default_factory is _MISSING:
                unit = f.metadata.get("unit", "")
                what = _describe(hints[name]) + (f" [{unit}]" if unit else "")
                raise origins.error(sub, f"missing key (expected {what})")
            continue
        kwargs[name] = _convert(hints[name], data[name], sub, origins, f.metadata)
    try:
        return cls(**kwargs)
    except (ValueError, TypeError) as e:
        # a cross-field message starts with the offending field ("sub.key: ..."): blame its file
        msg = str(e)
        key = msg.split(":", 1)[0]
        if ":" in msg and _FIELD_PATH.fullmatch(key):
            blame = origins.file_of(f"{path}.{key}" if path else key)
            raise ConfigError(f"{blame}: {path + ': ' if path else ''}{msg}") from None
        raise origins.error(path, msg) from None


def load_config_file(cls: type[T], path: str | Path) -> T:
    """Load ``path`` (with ``extends:``) into dataclass ``cls``."""
    data, origins = load_yaml(path)
    return build(cls, data, "", origins)


def field_docs(cls: type) -> list[tuple[str, str, str, str]]:
    """(path, unit, source, doc) for every parameter of ``cls``, recursively."""
    out: list[tuple[str, str, str, str]] = []
    hints = get_type_hints(cls)
    for f in dataclasses.fields(cls):
        tp = hints[f.name]
        if dataclasses.is_dataclass(tp):
            out.extend((f"{f.name}.{p}", u, s, d) for p, u, s, d in field_docs(tp))  # type: ignore[arg-type]  # is_dataclass narrows to instance-or-class
        else:
            out.append((f.name, f.metadata.get("unit", ""), f.metadata.get("source", ""), f.metadata.get("doc", "")))
    return out


def load_section(cls: type[T], path: str | Path, key: str) -> T:
    """Load the top-level section ``key`` of config ``path`` (with ``extends:``) into ``cls``.

    Used by each subsystem for its own section; :mod:`hilbench.config.schema`
    assembles the whole file strictly (unknown top-level keys refused).
    """
    data, origins = load_yaml(path)
    if key not in data:
        raise origins.error(key, f"missing section (expected a mapping for {cls.__name__})")
    return build(cls, data[key], key, origins)
