"""``--fit KEY.PATH[=LO:HI]``: which parameters a calibration changes, from where, within what.

KEY.PATH as in ``hilbench sweep`` (:mod:`hilbench.study.sweep`): a key path of the scenario's
configuration under ``train``, ``ep_brake`` or ``control`` (list items as ``key[i]``), or
``scenario.KEY`` of the scenario file.  The start value is the value the scenario's config
(or the scenario) holds; without bounds the parameter may move within [start/4, 4·start]
(positive starts only).  Every check happens here, before any simulation.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from hilbench.errors import ConfigError
from hilbench.sim.key_targets import CONFIG_SECTIONS, RESERVED_SCENARIO_KEYS, SCENARIO_PREFIX
from hilbench.sim.overrides import Key, format_key_path, parse_key_path

__all__ = ["DEFAULT_SPAN", "FitParam", "FitSpec", "lookup", "parse_fit", "resolve_fit"]

DEFAULT_SPAN = 4.0
"""Without ``=LO:HI`` a parameter may move within [start/DEFAULT_SPAN, start·DEFAULT_SPAN]."""


@dataclass(frozen=True, slots=True)
class FitSpec:
    """``--fit`` as given: key path and optional bounds."""

    text: str
    key: Key
    in_scenario: bool
    lo: float | None
    hi: float | None

    @property
    def path(self) -> str:
        return (f"{SCENARIO_PREFIX}." if self.in_scenario else "") + format_key_path(self.key)


@dataclass(frozen=True, slots=True)
class FitParam:
    """One fitted parameter: where it lives, its start value and bounds."""

    path: str
    """``ep_brake.tube.diameter_m`` or ``scenario.first_pulse_s``."""
    key: Key
    """The key path inside its file (``scenario.`` stripped)."""
    in_scenario: bool
    start: float
    lo: float
    hi: float
    source: str
    """The file that supplied the start value."""


def _err(text: str, msg: str) -> ConfigError:
    return ConfigError(f"--fit {text}: {msg}")


def _number(text: str, part: str, what: str) -> float:
    try:
        v = float(part)
    except ValueError:
        raise _err(text, f"expected {what} as a number, got {part!r}") from None
    if v != v or v in (float("inf"), float("-inf")):
        raise _err(text, f"expected {what} as a finite number, got {part!r}")
    return v


def parse_fit(text: str) -> FitSpec:
    """``KEY.PATH`` or ``KEY.PATH=LO:HI``.

    :raises ConfigError: ``--fit TEXT: expected ..., got ...``.
    """
    path, eq, rhs = text.partition("=")
    path = path.strip()
    if not path:
        raise _err(text, "expected KEY.PATH or KEY.PATH=LO:HI")
    try:
        key = parse_key_path(path)
    except ValueError as e:
        raise _err(text, str(e)) from None
    in_scenario = key[0] == SCENARIO_PREFIX
    if in_scenario:
        key = key[1:]
        if not key:
            raise _err(text, "expected a key after scenario., such as scenario.first_pulse_s")
        if key[0] in RESERVED_SCENARIO_KEYS:
            raise _err(text, f"scenario.{key[0]} is not a number, expected another key")
    elif key[0] not in CONFIG_SECTIONS:
        raise _err(
            text,
            f"expected a key path under {', '.join(CONFIG_SECTIONS)} (config) or "
            f"{SCENARIO_PREFIX} (scenario file), got {key[0]!r}",
        )
    lo = hi = None
    if eq:
        a, colon, b = rhs.partition(":")
        if not colon:
            raise _err(text, f"expected bounds LO:HI after '=', got {rhs!r}")
        lo, hi = _number(text, a.strip(), "LO"), _number(text, b.strip(), "HI")
        if not lo < hi:
            raise _err(text, f"expected LO < HI, got {lo:g}:{hi:g}")
    return FitSpec(text, key, in_scenario, lo, hi)


def lookup(data: Any, key: Key) -> tuple[bool, Any]:
    """(found, value) of ``key`` in nested mappings/lists."""
    node = data
    for part in key:
        if isinstance(part, int):
            if not isinstance(node, list) or part >= len(node):
                return False, None
            node = node[part]
        else:
            if not isinstance(node, dict) or part not in node:
                return False, None
            node = node[part]
    return True, node


def resolve_fit(spec: FitSpec, data: dict[str, Any], file_of: Any, default_file: str) -> FitParam:
    """The start value of ``spec`` in ``data`` (the merged config or the scenario mapping).

    ``file_of(path)`` names the file a key came from; ``default_file`` the file searched.

    :raises ConfigError: key missing, not a real number, or bounds excluding the start.
    """
    found, value = lookup(data, spec.key)
    where = format_key_path(spec.key)
    if not found:
        section = "scenario file" if spec.in_scenario else "scenario's config"
        raise ConfigError(
            f"{default_file}: {where}: no such key in the {section} "
            f"(--fit {spec.text}: expected an existing numeric parameter)"
        )
    src = file_of(where) if file_of is not None else default_file
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{src}: {where}: expected a real-valued parameter to fit, got {value!r}")
    start = float(value)
    if spec.lo is None or spec.hi is None:
        if start <= 0.0:
            raise _err(spec.text, f"start value {start:g} from {src} is not positive: expected bounds KEY.PATH=LO:HI")
        lo, hi = start / DEFAULT_SPAN, start * DEFAULT_SPAN
    else:
        lo, hi = spec.lo, spec.hi
        if not lo <= start <= hi:
            raise _err(
                spec.text,
                f"bounds {lo:g}:{hi:g} exclude the start value {start:g} of {where} in {src} "
                f"(expected LO <= {start:g} <= HI)",
            )
    return FitParam(spec.path, spec.key, spec.in_scenario, start, lo, hi, src)
