"""The resolved configuration of a session: merged data (after ``extends:``), YAML text, hash."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from hilbench.config.loader import Origins, load_yaml

__all__ = ["ResolvedConfig", "resolve_config"]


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
    body = yaml.safe_dump(data, sort_keys=True, allow_unicode=True)
    digest = hashlib.sha256(body.encode()).hexdigest()
    return ResolvedConfig(path, data, origins, f"# resolved from {path} (after extends)\n" + body, digest)
