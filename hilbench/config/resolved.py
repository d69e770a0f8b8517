"""The resolved configuration of a session: merged data (after ``extends:``), YAML text, hash."""

from __future__ import annotations

import difflib
import hashlib
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from hilbench.config.loader import Origins, load_yaml
from hilbench.errors import ConfigError

__all__ = ["ResolvedConfig", "resolve_config", "CONFIG_SECTIONS", "check_sections"]

CONFIG_SECTIONS = ("train", "ep_brake", "control", "bus")
"""The top-level sections of a configuration file (besides ``extends``)."""


def _key_line(file: str, key: str) -> str:
    try:
        text = Path(file).read_text(encoding="utf-8", errors="replace")
    except OSError:
        return ""
    m = re.search(rf"^{re.escape(key)}[ \t]*:", text, re.MULTILINE)
    return f":{text.count(chr(10), 0, m.start()) + 1}" if m else ""


def check_sections(data: dict[str, Any], origins: Origins) -> None:
    """Refuse a top-level key that is not a section (``bsu:`` for ``bus:``): one line with file and line."""
    for key in data:
        if key not in CONFIG_SECTIONS:
            close = difflib.get_close_matches(str(key), CONFIG_SECTIONS, n=1)
            hint = f"; did you mean {close[0]}?" if close else ""
            file = origins.file_of(str(key))
            raise ConfigError(
                f"{file}{_key_line(file, str(key))}: {key}: unknown section (expected one of: "
                f"{', '.join(CONFIG_SECTIONS)}){hint}"
            )


@dataclass(frozen=True, slots=True)
class ResolvedConfig:
    path: Path
    data: dict[str, Any]
    origins: Origins
    text: str
    """The merged configuration as YAML (what ``config.resolved.yaml`` holds)."""
    sha256: str
    """sha256 of the YAML body of ``text`` (the ``config_hash`` of a session; path-independent)."""


def resolve_config(path: str | Path) -> ResolvedConfig:
    """Load ``path`` with its ``extends:`` chain and render the merged result.

    :raises ConfigError: missing file or invalid YAML (one line naming the file).
    """
    path = Path(path)
    data, origins = load_yaml(path)
    check_sections(data, origins)
    body = yaml.safe_dump(data, sort_keys=True, allow_unicode=True)
    digest = hashlib.sha256(body.encode()).hexdigest()
    return ResolvedConfig(path, data, origins, f"# resolved from {path} (after extends)\n" + body, digest)
