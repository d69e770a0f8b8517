"""Declared layouts of the packed float64 vectors the numba kernels read, and what is generated from them.

A kernel family's vector (state, parameters, inputs, outputs) is declared once, in its layout
module, as a :class:`Block` of :class:`Field` s: a descriptive name (``bc_pressure_pa``), the
name of its index constant (``U_P2``), a count (1, or n per unit/axle/car), a unit and a
one-line doc.  Offsets follow from the order (contiguous; ``at=`` leaves an explicit gap).
Generated from the declaration, into marked regions of the layout module, by
``python -m hilbench.layout`` (``tests/test_layout.py`` fails while a module is out of date):

* **constants**: module-level ints (``U_P2 = 6``), compile-time constants inside numba kernels;
  old names of a field are kept as ``aliases`` (same value, same declaration);
* **view**: a ``NamedTuple`` of numpy views of the fields and its constructor, e.g.
  ``bcu_output_view(y).target_pa``.  ``a`` is one vector or rows of vectors (the layout on the
  last axis): a field is ``a[..., i]`` (a scalar of a 1-D vector, a column of rows) or
  ``a[..., i:i + n]``.  A *repeated* block (one record per unit at ``base + k·size``) takes
  ``(a, base, n)`` and gives each field strided across the n units;
  the ``..._jit`` twin of a constructor is the same function as an inline njit kernel, for
  use inside kernels (scalar fields of a vector read as floats).  Building a view costs a slice
  and a reference count per field (``hilbench benchmark --only layout.views``): build one per
  kernel call that loops over the units or rows, not inside a per-element helper, where the
  index constants stay.  A strided column passed on to a kernel that was written for
  contiguous arrays compiles a strided twin of it (the BCU output columns passed to ``blend``
  in place cost 13 % of the control cycle): copy such columns;
* **table**: an rst table of the fields for the module docstring.

The generator imports each layout module to read its declarations, so the module must import
before it is regenerated: add a field, regenerate, then use its constant elsewhere.
"""

from __future__ import annotations

import importlib
import re
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType

import numpy as np
import numpy.typing as npt

__all__ = ["Field", "Block", "FloatArray", "MODULES", "render_module", "write_modules", "main"]

FloatArray = npt.NDArray[np.float64]

#: every module holding generated regions, in the order ``python -m hilbench.layout`` writes them
MODULES: tuple[str, ...] = (
    "hilbench.physics.train_layout",
    "hilbench.physics.pneumatics_layout",
    "hilbench.control.layout",
    "hilbench.control.pack",
    "hilbench.control.inputs",
    "hilbench.sim.columns",
    "hilbench.sim.recording",
)


@dataclass(frozen=True, slots=True)
class Field:
    """One named quantity of a packed vector."""

    name: str
    """Descriptive Python name with its unit (``bc_pressure_pa``): the view's attribute."""
    const: str
    """Name of the index constant (``U_P2``)."""
    count: int = 1
    """Slots: 1, n (per axle, car, ring entry ...), or 0 for an open tail (the last field:
    everything from here on, e.g. a ring buffer whose length is a parameter)."""
    unit: str = ""
    doc: str = ""
    at: int | None = None
    """Explicit offset (leaves a reserved gap before the field); default: after the previous one."""
    aliases: tuple[str, ...] = ()
    """Further constant names with the same offset (names older code reads)."""
    elements: tuple[str, ...] = ()
    """Constant names of the slots 1, 2, ... of a multi-slot field (``S_DECEL1``)."""


@dataclass(frozen=True)
class Block:
    """A packed vector (or one record of a repeated one): its fields in order."""

    name: str
    """The declaration's name in its module (``BCU_Y``): names the generated regions."""
    fields: tuple[Field, ...]
    size: int | None = None
    """Length of the vector/record; default: end of the last field (more: padding)."""
    size_const: str | None = None
    """Constant for the length (``N_Y``, ``UX_N``)."""
    view: str | None = None
    """Class name of the generated NamedTuple view (``BcuOutputView``); None: no view."""
    repeated: bool = False
    """One record per unit at ``base + k·size``: the view takes ``(a, base, n)``."""
    jit: bool = False
    """Also generate the view constructor as an inline njit kernel (``..._jit``)."""
    offsets: dict[str, int] = field(init=False, repr=False, compare=False)
    length: int = field(init=False, repr=False, compare=False)
    """Length of the vector/record (``size``, or the end of the last field)."""

    def __post_init__(self) -> None:
        offsets: dict[str, int] = {}
        consts: set[str] = set()
        end = 0
        for i, f in enumerate(self.fields):
            if f.name in offsets:
                raise ValueError(f"{self.name}: field {f.name!r} declared twice")
            if len(f.elements) >= max(f.count, 1):
                raise ValueError(f"{self.name}.{f.name}: {len(f.elements)} element names for {f.count} slots")
            for c in (f.const, *f.aliases, *f.elements):
                if c in consts or c == self.size_const:
                    raise ValueError(f"{self.name}: constant {c} declared twice")
                consts.add(c)
            if f.count < 0 or (f.count == 0 and i != len(self.fields) - 1):
                raise ValueError(f"{self.name}.{f.name}: count must be ≥ 1 (0: an open tail, last field only)")
            if self.repeated and f.count != 1:
                raise ValueError(f"{self.name}.{f.name}: a repeated block's fields have count 1")
            at = end if f.at is None else f.at
            if at < end:
                raise ValueError(f"{self.name}.{f.name}: at={at} overlaps the previous field (ends at {end})")
            offsets[f.name] = at
            end = at + f.count
        if self.size is not None and self.size < end:
            raise ValueError(f"{self.name}: size {self.size} < end of the last field ({end})")
        object.__setattr__(self, "offsets", offsets)
        object.__setattr__(self, "length", end if self.size is None else self.size)

    @property
    def view_function(self) -> str | None:
        """Name of the generated view constructor (``BcuOutputView`` → ``bcu_output_view``)."""
        return _snake(self.view) if self.view else None

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.fields)

    def constants(self) -> dict[str, int]:
        """Every constant this block defines (fields, aliases, size) → value."""
        out: dict[str, int] = {}
        for f in self.fields:
            for c in (f.const, *f.aliases):
                out[c] = self.offsets[f.name]
            for k, c in enumerate(f.elements, 1):
                out[c] = self.offsets[f.name] + k
        if self.size_const:
            out[self.size_const] = self.length
        return out

    def write(self, a: FloatArray, base: int = 0, /, **values: float | Sequence[float]) -> None:
        """Set fields by their descriptive names: ``TRAIN_P.write(p, g_cos_m_s2=9.8)``, a record
        at ``a[base:]``; a multi-slot field takes a sequence (its first ``len`` slots).

        :raises KeyError: a name that is not a field of this block."""
        by_name = {f.name: f for f in self.fields}
        for name, value in values.items():
            f = by_name.get(name)
            if f is None:
                raise KeyError(f"{self.name} has no field {name!r} (fields: {', '.join(by_name)})")
            at = base + self.offsets[name]
            if isinstance(value, (int, float)):
                a[at] = value
            else:
                seq = np.asarray(value, dtype=np.float64)
                if f.count and seq.shape[0] > f.count:
                    raise ValueError(f"{self.name}.{name}: {seq.shape[0]} values for {f.count} slots")
                a[at : at + seq.shape[0]] = seq


# --- rendering ---------------------------------------------------------------------------------


def _snake(camel: str) -> str:
    return re.sub(r"(?<!^)(?=[A-Z])", "_", camel).lower()


def render_constants(b: Block) -> list[str]:
    lines = []
    for f in b.fields:
        n = "" if f.count == 1 else (f" [{f.count}]" if f.count else " [tail]")
        unit = f" {f.unit}" if f.unit else ""
        for c in (f.const, *f.aliases):
            lines.append(f"{c} = {b.offsets[f.name]}  # {f.name}{n}{unit}")
        for k, c in enumerate(f.elements, 1):
            lines.append(f"{c} = {b.offsets[f.name] + k}  # {f.name}[{k}]")
    if b.size_const:
        lines.append(f"{b.size_const} = {b.length}")
    return lines


def _slice(b: Block, f: Field) -> str:
    c = f.const
    if b.repeated:
        return f"a[..., base + {c} : base + n * {b.size_const or b.length} : {b.size_const or b.length}]"
    if f.count == 1:
        return f"a[..., {c}]"
    if f.count == 0:
        return f"a[..., {c}:]"
    return f"a[..., {c} : {c} + {f.count}]"


def render_view(b: Block) -> list[str]:
    if b.view is None or b.view_function is None:
        raise ValueError(f"{b.name}: a view region needs Block(view=<class name>)")
    fn = b.view_function
    args, shape = ("a: FloatArray, base: int, n: int", "n records at ``a[..., base + k·size]``")
    if not b.repeated:
        args, shape = ("a: FloatArray", "``a[..., i]``: a vector or rows of them")
    lines = [f"class {b.view}(NamedTuple):", f'    """Named views of ``{b.name}`` (:func:`{fn}`)."""', ""]
    for f in b.fields:
        doc = " ".join(x for x in (f.unit, f.doc) if x)
        lines.append(f"    {f.name}: FloatArray" + (f"  # {doc}" if doc else ""))
    lines += ["", "", f"def {fn}({args}) -> {b.view}:", f'    """Views of the {b.name} fields of {shape}."""']
    lines.append(f"    return {b.view}(")
    lines += [f"        {_slice(b, f)}," for f in b.fields]
    lines.append("    )")
    # (ruff format keeps two blank lines between a function and the closing comment)
    lines += ["", "", f'{fn}_jit = njit(cache=True, inline="always")({fn})'] if b.jit else ["", ""]
    return lines


def render_table(b: Block) -> list[str]:
    rows = [("constant", "at", "unit", "meaning")]
    for f in b.fields:
        at = b.offsets[f.name]
        where = str(at) if f.count == 1 else (f"{at}+{f.count}" if f.count else f"{at}..")
        rows.append(
            (" ".join((f.const, *f.aliases, *f.elements)), where, f.unit, f"{f.name}: {f.doc}" if f.doc else f.name)
        )
    widths = [max(len(r[i]) for r in rows) for i in range(3)]
    rule = "  ".join("=" * w for w in widths) + "  " + "=" * max(len(r[3]) for r in rows)

    def line(r: Sequence[str]) -> str:
        return ("  ".join(r[i].ljust(widths[i]) for i in range(3)) + "  " + r[3]).rstrip()

    return [rule, line(rows[0]), rule, *(line(r) for r in rows[1:]), rule]


_RENDER = {"constants": render_constants, "view": render_view, "table": render_table}
_OPEN = re.compile(r"^(?P<indent>\s*)(?P<mark>#|\.\.) >>> (?P<kind>constants|view|table) (?P<block>\w+)\b.*$")


def blocks_of(module: ModuleType) -> dict[str, Block]:
    return {name: v for name, v in vars(module).items() if isinstance(v, Block)}


def render_module(module: ModuleType) -> str:
    """The module's source with every generated region rendered from its declarations.

    A region is ``# >>> <kind> <BLOCK>`` … ``# <<< <kind> <BLOCK>`` (``..`` instead of ``#``
    inside a docstring); kind: constants, view or table."""
    path = Path(module.__file__ or "")
    blocks = blocks_of(module)
    out: list[str] = []
    lines = path.read_text(encoding="utf-8").splitlines()
    seen: set[tuple[str, str]] = set()
    i = 0
    while i < len(lines):
        out.append(lines[i])
        m = _OPEN.match(lines[i])
        i += 1
        if not m:
            continue
        kind, name, indent, mark = m["kind"], m["block"], m["indent"], m["mark"]
        close = f"{indent}{mark} <<< {kind} {name}"
        try:
            j = lines.index(close, i)
        except ValueError:
            raise ValueError(f"{path}:{i}: region '{kind} {name}' has no closing line {close.strip()!r}") from None
        if name not in blocks:
            raise ValueError(f"{path}:{i}: no Block named {name} in {module.__name__}")
        out += [f"{indent}{x}" if x else "" for x in _RENDER[kind](blocks[name])]
        out.append(lines[j])
        seen.add((kind, name))
        i = j + 1
    for name, b in blocks.items():
        for kind in ("constants", "view") if b.view else ("constants",):
            if (kind, name) not in seen:
                raise ValueError(f"{path}: Block {name} has no '# >>> {kind} {name}' region")
    return "\n".join(out) + "\n"


def write_modules(names: Iterable[str] = MODULES, *, check: bool = False) -> list[str]:
    """Regenerate (or with ``check`` only compare) the modules; returns those out of date."""
    stale = []
    for name in names:
        module = importlib.import_module(name)
        path = Path(module.__file__ or "")
        text = render_module(module)
        if text != path.read_text(encoding="utf-8"):
            stale.append(name)
            if not check:
                path.write_text(text, encoding="utf-8")
    return stale


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m hilbench.layout [--check]``: write the generated regions (or list stale modules)."""
    args = list(sys.argv[1:] if argv is None else argv)
    check = "--check" in args
    stale = write_modules(check=check)
    for name in stale:
        print(f"{name}: {'out of date' if check else 'rewritten'}")
    return 1 if (check and stale) else 0


if __name__ == "__main__":  # run through the imported module: its Block class is the one layouts use
    from hilbench.layout import main as _main

    raise SystemExit(_main())
