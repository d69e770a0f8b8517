"""hilbench: HIL bench runtime and virtual prototype for metro EP brakes."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

__version__ = "0.1.0"
__all__ = ["__version__"]


def _key_numba_cache() -> None:
    """Point numba's on-disk JIT cache at a folder keyed by the hash of hilbench's sources.

    numba's ``cache=True`` only re-checks the file a kernel is defined in: a kernel that
    inlines ``train_step``, ``ep_step`` or the BCU kernels from another module would load a
    stale machine-code cache after those modules change.  Keying the whole cache on the
    package's source text makes every edit start from a fresh cache.  ``NUMBA_CACHE_DIR``
    (if set) is the base folder; numba reads it when it is first imported, which happens
    after this (hilbench imports numba only in its kernel modules).
    """
    pkg = Path(__file__).resolve().parent
    h = hashlib.sha1()
    for f in sorted(pkg.rglob("*.py")):
        h.update(f.relative_to(pkg).as_posix().encode())
        h.update(f.read_bytes())
    base = os.environ.get("NUMBA_CACHE_DIR") or str(pkg.parent / ".cache" / "numba")
    if os.path.basename(base.rstrip("/")).startswith("src-"):
        base = os.path.dirname(base.rstrip("/"))  # inherited from a parent process
    os.environ["NUMBA_CACHE_DIR"] = os.path.join(base, f"src-{h.hexdigest()[:16]}")


_key_numba_cache()
