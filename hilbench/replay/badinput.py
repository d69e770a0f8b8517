"""What to do with a bad spot in a trace: stop with one line, or count and go on.

Every reader reports a problem through :meth:`BadInput.bad` with the file, the
position words (``line 12``, ``byte offset 4096``) and the reason.  Strict mode
(default) raises :class:`~hilbench.errors.ReplayError` with
``FILE: line 12: reason``; ``--skip-bad`` mode counts it under its reason class
and the caller skips the item.
"""

from __future__ import annotations

import logging
from collections import Counter
from pathlib import Path

from hilbench.errors import ReplayError

LOG = logging.getLogger(__name__)


class BadInput:
    """Strict (raise) or lenient (count) handling of malformed trace content."""

    def __init__(self, *, skip_bad: bool = False) -> None:
        self.skip_bad = skip_bad
        self.counts: Counter[str] = Counter()
        self.first: dict[str, str] = {}

    def bad(self, path: Path | str, where: str, kind: str, detail: str) -> None:
        """Report one bad item; raises unless skipping.

        :param kind: short reason class used for counting (``malformed line``,
            ``timestamp backwards``, ``truncated``, ...).
        :param detail: the rest of the message.
        :raises ReplayError: in strict mode.
        """
        text = f"{path}: {where}: {kind}: {detail}" if where else f"{path}: {kind}: {detail}"
        if not self.skip_bad:
            raise ReplayError(text + " (use --skip-bad to skip and count such input)")
        self.counts[kind] += 1
        self.first.setdefault(kind, text)
        LOG.debug("skipped: %s", text)

    @property
    def total(self) -> int:
        return sum(self.counts.values())

    def summary_lines(self) -> list[str]:
        """One line per reason class: count and the first occurrence."""
        return [f"skipped {n} x {kind} (first: {self.first[kind]})" for kind, n in sorted(self.counts.items())]
