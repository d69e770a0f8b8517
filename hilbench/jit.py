"""numba's ``njit`` for every hilbench kernel, with the JIT cache keyed on hilbench's sources.

Kernel modules import ``njit`` from here, never from numba directly: the first such import
points numba's on-disk cache at ``<base>/src-<hash of hilbench's sources>`` before any
kernel is decorated (numba fixes a kernel's cache folder when it is decorated with
``cache=True``).  ``import hilbench`` alone configures nothing.

Why keyed: numba's ``cache=True`` only re-checks the file a kernel is defined in, so a
kernel that inlines ``train_step``, ``ep_step`` or the BCU kernels from another module would
load stale machine code after those modules change.  Keying the whole cache on the
package's source text makes every edit start from a fresh cache.

``<base>`` is ``NUMBA_CACHE_DIR`` when set (scripts/_bootstrap.sh sets it), else
``.cache/numba`` of the checkout.  The environment is not modified: the folder is set in
``numba.config`` of this process; worker processes import this module and compute the
same folder from the same sources.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar, overload

import numba

if TYPE_CHECKING:
    _F = TypeVar("_F", bound=Callable[..., Any])

    # numba ships no type information: to mypy a kernel keeps the signature it is written with
    @overload
    def njit(func: _F, /) -> _F: ...
    @overload
    def njit(
        *,
        cache: bool = ...,
        inline: str = ...,
        fastmath: bool = ...,
        boundscheck: bool = ...,
        error_model: str = ...,
        parallel: bool = ...,
        _nrt: bool = ...,
    ) -> Callable[[_F], _F]: ...
    def njit(*args: Any, **kwargs: Any) -> Any: ...

    prange = range
    typed_list: Any
else:
    from numba import njit, prange
    from numba.typed import List as typed_list

__all__ = ["njit", "prange", "typed_list", "cache_dir"]

_PKG = Path(__file__).resolve().parent


def cache_dir(base: str | None = None) -> str:
    """The keyed cache folder under ``base`` (default: ``NUMBA_CACHE_DIR`` or ``.cache/numba``)."""
    h = hashlib.sha1()
    for f in sorted(_PKG.rglob("*.py")):
        h.update(f.relative_to(_PKG).as_posix().encode())
        h.update(f.read_bytes())
    base = base or os.environ.get("NUMBA_CACHE_DIR") or str(_PKG.parent / ".cache" / "numba")
    if os.path.basename(base.rstrip("/")).startswith("src-"):
        base = os.path.dirname(base.rstrip("/"))  # already keyed (set by an older hilbench)
    return os.path.join(base, f"src-{h.hexdigest()[:16]}")


numba.config.CACHE_DIR = cache_dir()  # type: ignore[attr-defined]  # numba.config is untyped (set from the environment)
