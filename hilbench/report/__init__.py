"""Brake test reports: metrics, requirements/verdicts, HTML + JUnit, live view.

``write_report(session_dir, requirements=None) -> ReportResult`` is the entry point
for ``hilbench sim`` / ``hilbench run`` (imported lazily: it pulls in matplotlib).
"""

from __future__ import annotations

from typing import Any

__all__ = ["write_report", "write_comparison", "ReportResult"]


def __getattr__(name: str) -> Any:
    if name in __all__:
        from hilbench.report import build

        return getattr(build, name)
    raise AttributeError(name)
