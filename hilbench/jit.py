"""numba's ``njit`` for every hilbench kernel, with the JIT cache keyed on hilbench's sources.

Kernel modules import ``njit`` from here, never from numba directly: the first such import
points numba's on-disk cache at ``<base>/src-<hash of hilbench's sources>`` before any
kernel is decorated (numba fixes a kernel's cache folder when it is decorated with
``cache=True``).  ``import hilbench`` alone configures nothing.

Why keyed: numba's ``cache=True`` only re-checks the file a kernel is defined in, so a
kernel that inlines ``train_step``, ``ep_step`` or the BCU kernels from another module would
load stale machine code after those modules change.  The key is the source text of every
module that can reach compiled code: the modules that import this one (they define the
kernels) and, transitively, every hilbench module they import (functions, layout constants
and parameter packers are captured from there).  An edit anywhere in that closure starts
from a fresh cache; an edit to the report, the replay decoder or the CLI does not.

``<base>`` is ``NUMBA_CACHE_DIR`` when set (scripts/_bootstrap.sh sets it), else
``.cache/numba`` of the checkout.  The environment is not modified: the folder is set in
``numba.config`` of this process; worker processes import this module and compute the
same folder from the same sources.
"""

from __future__ import annotations

import hashlib
import os
import re
from collections.abc import Callable, Collection
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar, overload

import numba
import numba.core.compiler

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
        fastmath: bool | set[str] = ...,
        boundscheck: bool = ...,
        error_model: str = ...,
        parallel: bool = ...,
        _nrt: bool = ...,
    ) -> Callable[[_F], _F]: ...
    def njit(*args: Any, **kwargs: Any) -> Any: ...

    prange = range
    typed_list: Any

    def get_num_threads() -> int: ...

    def f64_rows(address: int, rows: int, cols: int) -> Any: ...
else:
    from numba import get_num_threads, njit, prange, types
    from numba.core import cgutils
    from numba.extending import intrinsic
    from numba.np.arrayobj import populate_array
    from numba.typed import List as typed_list

    _ROWS = types.Array(types.float64, 2, "C")

    @intrinsic
    def f64_rows(typingctx: Any, address: Any, rows: Any, cols: Any) -> Any:
        """The C-contiguous float64 array ``(rows, cols)`` at ``address`` (``a.ctypes.data``), in
        compiled code: a view without a reference count (no meminfo), for kernels compiled
        ``_nrt=False`` that write into arrays they get by address.  The caller keeps the
        arrays alive and checks their dtype, layout and shape."""
        if not all(isinstance(t, types.Integer) for t in (address, rows, cols)):
            return None

        def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
            addr, nr, nc = (context.cast(builder, v, t, types.intp) for v, t in zip(args, signature.args))
            ary = context.make_array(_ROWS)(context, builder)
            itemsize = context.get_constant(types.intp, 8)
            populate_array(
                ary,
                data=builder.inttoptr(addr, context.get_value_type(types.CPointer(types.float64))),
                shape=cgutils.pack_array(builder, [nr, nc]),
                strides=cgutils.pack_array(builder, [builder.mul(nc, itemsize), itemsize]),
                itemsize=itemsize,
                meminfo=None,
            )
            return ary._getvalue()

        return _ROWS(address, rows, cols), codegen


__all__ = ["FAST", "NOALIAS", "f64_rows", "get_num_threads", "njit", "prange", "typed_list", "cache_dir"]

FAST = {"arcp", "contract"}
"""LLVM fast-math flags of the hot step kernels: ``arcp`` (a division may become a multiplication
by the reciprocal, so several divisions by one value share one) and ``contract`` (a·b + c may be
one fused multiply-add).  Both only change rounding in the last bits; neither assumes finite
values (no ``nnan``/``ninf``: ``isfinite`` checks and NaN propagation keep their meaning) nor
reorders sums (no ``reassoc``)."""


class _NoAliasCompiler(numba.core.compiler.Compiler):
    """numba's default pipeline with ``flags.noalias``: every pointer argument ``noalias`` (C's
    ``restrict``), the flag numba sets for its own parallel gufuncs."""

    def define_pipelines(self) -> Any:
        self.state.flags.noalias = True
        return super().define_pipelines()  # type: ignore[no-untyped-call]  # numba is untyped


NOALIAS: dict[str, Any] = {"pipeline_class": _NoAliasCompiler}
"""``njit(**NOALIAS)``: a kernel whose array arguments never overlap, told so to LLVM.  numba
cannot tell LLVM that two arrays do not share memory, so a loop that writes one array and
reads others needs a run-time overlap check per pair before it can be vectorised, and LLVM
gives up beyond a few ("too many memory checks needed").  Only for kernels whose callers
never pass overlapping arrays of which one is written."""

_PKG = Path(__file__).resolve().parent


_IMPORT = re.compile(
    rb"^[ \t]*(?:from[ \t]+(hilbench(?:\.\w+)*)[ \t]+import[ \t]+(?:\(([^)]*)\)|([\w, \t]+))"
    rb"|import[ \t]+(hilbench(?:\.\w+)*))",
    re.M,
)
"""``from hilbench.a import b, c`` / ``from hilbench.a import (b, ...)`` / ``import hilbench.a``."""


def _module_files(dotted: str, known: Collection[Path]) -> list[Path]:
    """The files executed by importing ``dotted`` (its packages' ``__init__.py`` and itself),
    looked up in ``known`` (the package's files: no ``stat`` per candidate, which cost
    0.5-0.7 s per process on the host and ~90 s over the vcan VM's 9p share)."""
    parts = dotted.split(".")[1:]
    out = []
    for i in range(len(parts) + 1):
        base = _PKG.joinpath(*parts[:i])
        for f in (base / "__init__.py", base.with_suffix(".py")) if i else (_PKG / "__init__.py",):
            if f in known:
                out.append(f)
    return out


def _kernel_texts() -> dict[Path, bytes]:
    """Path -> bytes of every hilbench source that can reach compiled code (see the module docstring)."""
    texts = {f: f.read_bytes() for f in _PKG.rglob("*.py")}
    todo = [
        g
        for f, t in texts.items()
        if b"hilbench.jit" in t or f == _PKG / "jit.py"
        for g in _module_files(".".join(("hilbench", *f.relative_to(_PKG).with_suffix("").parts)), texts)
    ]
    seen: set[Path] = set()
    while todo:
        f = todo.pop()
        if f in seen:
            continue
        seen.add(f)
        for m in _IMPORT.finditer(texts.get(f, b"")):
            mod = (m.group(1) or m.group(4)).decode()
            listed = (m.group(2) or m.group(3) or b"").decode()
            names = [n.split("#")[0].split(" as ")[0].strip() for n in listed.replace("\n", ",").split(",")]
            for dotted in (mod, *(f"{mod}.{n}" for n in names if n)):
                todo.extend(g for g in _module_files(dotted, texts) if g not in seen)
    return {f: texts[f] for f in sorted(seen)}


def kernel_sources() -> list[Path]:
    """Every hilbench source that can reach compiled code (see the module docstring), sorted."""
    return list(_kernel_texts())


def cache_dir(base: str | None = None) -> str:
    """The keyed cache folder under ``base`` (default: ``NUMBA_CACHE_DIR`` or ``.cache/numba``)."""
    h = hashlib.sha1()
    for f, text in _kernel_texts().items():
        h.update(f.relative_to(_PKG).as_posix().encode())
        h.update(text)
    base = base or os.environ.get("NUMBA_CACHE_DIR") or str(_PKG.parent / ".cache" / "numba")
    if os.path.basename(base.rstrip("/")).startswith("src-"):
        base = os.path.dirname(base.rstrip("/"))  # already keyed (set by an older hilbench)
    return os.path.join(base, f"src-{h.hexdigest()[:16]}")


numba.config.CACHE_DIR = cache_dir()  # type: ignore[attr-defined]  # numba.config is untyped (set from the environment)
