"""python-can imported without its eager asammdf import (start-up of the replay verb).

``import can`` imports ``can.io.mf4``, which imports asammdf when it is installed, and asammdf
imports pandas: ~0.7 s CPU and ~110 MiB before a single frame is read, for the MF4 reader and
writer only.  :func:`import_can` imports python-can with asammdf hidden (``can.io.mf4`` takes its
own "not installed" branch); :func:`mf4_ready` re-runs ``can.io.mf4`` with asammdf visible before
python-can's MF4 classes are used.  Reloading executes the module again in the same namespace,
so the classes already bound elsewhere (``can.MF4Reader``) see the real asammdf too.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
from collections.abc import Sequence
from types import ModuleType


class _HideAsammdf(importlib.abc.MetaPathFinder):
    """Import hook: asammdf is not found (ImportError, which python-can catches)."""

    def find_spec(
        self, fullname: str, path: Sequence[str] | None, target: ModuleType | None = None
    ) -> importlib.machinery.ModuleSpec | None:
        if fullname == "asammdf" or fullname.startswith("asammdf."):
            raise ImportError(f"{fullname}: deferred by hilbench until MF4 is used", name=fullname)
        return None


def import_can() -> None:
    """Import python-can now, with asammdf deferred (nothing when python-can is imported already)."""
    if "can" in sys.modules:
        return
    hide = _HideAsammdf()
    sys.meta_path.insert(0, hide)
    try:
        importlib.import_module("can")
    finally:
        sys.meta_path.remove(hide)


def mf4_ready() -> None:
    """Before python-can's MF4 reader or writer is used: ``can.io.mf4`` with asammdf if installed."""
    mf4 = sys.modules.get("can.io.mf4")
    if mf4 is not None and getattr(mf4, "asammdf", None) is None:
        importlib.reload(mf4)
