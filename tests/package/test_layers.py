"""The package import graph follows the layering of README "Layout", with no cycle.

Imports are read from the source with ``ast`` (every ``import`` statement, including those
inside functions; only ``if TYPE_CHECKING:`` blocks are left out), so a lazy import cannot
hide a back edge.  A package may import packages of lower layers only.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

PKG = Path(__file__).resolve().parents[2] / "hilbench"

#: Bottom to top.  A unit (top-level module or subpackage of hilbench) may import units of
#: strictly lower layers, and itself.  Units in one layer are independent of each other.
LAYERS: list[set[str]] = [
    {"errors", "units", "paths", "interrupt", "jit", "atomicio", "layout"},  # no hilbench imports at all
    {"config", "folder_lock"},  # YAML loading, schema, resolved config; the --out folder lock
    {"physics"},  # train and EP brake models (numba kernels)
    {"control"},  # BCU logic: demand, blending, WSP, valve control
    {"system"},  # train + six EP brakes + BCUs assembled from a config
    {"protocol"},  # DBC, codec, E2E, supervision (bytes, no bus)
    {"transport"},  # opening CAN buses (SocketCAN, virtual)
    {"emulation"},  # BCU emulators on a bus
    {"report"},  # metrics, requirements, HTML/JUnit, live view
    {"sim"},  # scenarios and offline sessions (virtual prototype)
    {"study"},  # parameter studies and campaigns on the sim kernels (Dask, Parquet)
    {"runtime"},  # PC side of a bench session, real-time loop, recorder
    {"replay"},  # trace reading, decoding, replay to a bus, re-simulation
    {"calibrate"},  # `hilbench calibrate`: fits over simulations, records incl. traces
    {"benchmarks"},  # `hilbench benchmark`
    {"cli"},  # argument parsing, verbs
    {"__main__"},
]

#: Third-party libraries with owner units: only these may import them.
OWNERS: dict[str, set[str]] = {
    "cantools": {"protocol", "replay"},
    "can": {"transport", "emulation", "runtime", "replay", "cli"},
    "numba": {"jit"},
    "asammdf": {"replay"},  # MF4 output (hilbench.replay.mf4sink), an optional extra
}


def _unit(module: str) -> str:
    """``hilbench.sim.session`` → ``sim``; ``hilbench.errors`` → ``errors``."""
    return module.split(".")[1]


def _module_name(path: Path) -> str:
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
    return ".".join(parts)


def _is_type_checking(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or (
        isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING"
    )


def _imports(tree: ast.AST, module: str, is_pkg: bool) -> Iterator[tuple[str, int]]:
    """(imported module, line) for every import outside ``if TYPE_CHECKING:``."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, ast.If) and _is_type_checking(node):
            yield from (i for n in node.orelse for i in _imports(n, module, is_pkg))
            continue
        if isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".")
                base = base[: len(base) - node.level + (1 if is_pkg else 0)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            yield target, node.lineno
            for a in node.names:  # `from hilbench.sim import session` imports a submodule
                sub = f"{target}.{a.name}"
                if (PKG.parent / Path(*sub.split("."))).with_suffix(".py").is_file() or (
                    PKG.parent / Path(*sub.split(".")) / "__init__.py"
                ).is_file():
                    yield sub, node.lineno
        else:
            yield from _imports(node, module, is_pkg)


def _graph() -> dict[str, list[tuple[str, int]]]:
    graph: dict[str, list[tuple[str, int]]] = {}
    for f in sorted(PKG.rglob("*.py")):
        mod = _module_name(f)
        graph[mod] = list(_imports(ast.parse(f.read_text(encoding="utf-8")), mod, f.name == "__init__.py"))
    return graph


def _layer_of() -> dict[str, int]:
    return {u: i for i, layer in enumerate(LAYERS) for u in layer}


def test_every_unit_has_a_layer() -> None:
    units = {_unit(m) for m in _graph() if m != "hilbench"}
    assert units <= set(_layer_of()), f"units without a layer in LAYERS: {sorted(units - set(_layer_of()))}"


def test_imports_go_down_the_layers_only() -> None:
    layer = _layer_of()
    bad = []
    for mod, imports in _graph().items():
        if mod == "hilbench":
            continue
        src = _unit(mod)
        for target, line in imports:
            if not target.startswith("hilbench.") or _unit(target) == src:
                continue
            dst = _unit(target)
            if layer[dst] >= layer[src]:
                bad.append(f"{mod}:{line} imports {target} ({src} is layer {layer[src]}, {dst} layer {layer[dst]})")
    assert not bad, "imports against the layering:\n" + "\n".join(bad)


def test_no_import_cycle_between_modules() -> None:
    graph = {
        m: sorted({t for t, _ in imps if t.startswith("hilbench.") and t in _graph_keys()})
        for m, imps in _graph().items()
    }
    state: dict[str, int] = {}
    stack: list[str] = []
    cycles: list[list[str]] = []

    def visit(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for t in graph.get(m, []):
            # a package's own __init__ importing its submodules is not a cycle back to it
            if t == m or m.startswith(t + "."):
                continue
            if state.get(t) == 1:
                cycles.append(stack[stack.index(t) :] + [t])
            elif t not in state:
                visit(t)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m)
    assert not cycles, "import cycles:\n" + "\n".join(" → ".join(c) for c in cycles)


def _graph_keys() -> set[str]:
    return {_module_name(f) for f in PKG.rglob("*.py")}


def test_third_party_libraries_go_through_their_owners() -> None:
    bad = []
    for mod, imports in _graph().items():
        for target, line in imports:
            lib = target.split(".")[0]
            if lib in OWNERS and (mod == "hilbench" or _unit(mod) not in OWNERS[lib]):
                bad.append(f"{mod}:{line} imports {target} (owners: {', '.join(sorted(OWNERS[lib]))})")
    assert not bad, "\n".join(bad)


def test_the_checker_sees_a_back_edge() -> None:
    """The parser finds a lazy import inside a function (what a cycle usually hides behind)."""
    tree = ast.parse("def f():\n    from hilbench.cli import main\n")
    assert next(t for t, _ in _imports(tree, "hilbench.physics.train", False)) == "hilbench.cli"
