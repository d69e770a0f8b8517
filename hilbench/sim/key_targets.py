"""What a varied key path may name: a config section ``hilbench sim`` reads, or the scenario file.

One rule for ``hilbench sweep --set`` and study files' ``parameters:`` (and the same
vocabulary as ``hilbench calibrate --fit``): ``train.…``, ``ep_brake.…``, ``control.…`` are
key paths of the scenario's config; ``scenario.…`` of the scenario file itself, except its
``name`` and ``config`` (set per run).  Two targets may not overlap (one a prefix of the other).
"""

from __future__ import annotations

from collections.abc import Sequence

from hilbench.sim.overrides import Key, parse_key_path

__all__ = ["CONFIG_SECTIONS", "RESERVED_SCENARIO_KEYS", "SCENARIO_PREFIX", "first_overlap", "parse_target"]

CONFIG_SECTIONS = ("train", "ep_brake", "control")
"""Config sections a study may change: the ones ``hilbench sim`` reads."""
SCENARIO_PREFIX = "scenario"
RESERVED_SCENARIO_KEYS = ("name", "config")


def parse_target(text: str, who: str = "the sweep") -> tuple[Key, bool]:
    """``KEY.PATH`` → (key inside its file, True for the scenario file).

    :raises ValueError: what was expected (``who`` sets the reserved keys: ``the sweep``, ``the study``).
    """
    key = parse_key_path(text)
    if key[0] == SCENARIO_PREFIX:
        key = key[1:]
        if not key:
            raise ValueError("expected a key after scenario., such as scenario.initial_speed_kmh")
        if key[0] in RESERVED_SCENARIO_KEYS:
            raise ValueError(f"scenario.{key[0]} is set per run by {who}, expected another key")
        return key, True
    if key[0] not in CONFIG_SECTIONS:
        raise ValueError(
            f"expected a key path under {', '.join(CONFIG_SECTIONS)} (config) or "
            f"{SCENARIO_PREFIX} (scenario file), got {key[0]!r}"
        )
    return key, False


def first_overlap(targets: Sequence[tuple[Key, bool]]) -> tuple[int, int] | None:
    """(i, j), j < i, of the first target ``i`` that overlaps an earlier one ``j``; None if none do."""
    for i, (a, sa) in enumerate(targets):
        for j, (b, sb) in enumerate(targets[:i]):
            n = min(len(a), len(b))
            if sa == sb and a[:n] == b[:n]:
                return i, j
    return None
