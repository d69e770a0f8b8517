"""``import hilbench`` configures nothing: environment unchanged, numba not imported."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

_PROBE = """
import json, os, sys
before = dict(os.environ)
import hilbench
print(json.dumps({"env_same": dict(os.environ) == before,
                  "heavy": sorted(m for m in ("numba", "numpy", "can", "cantools", "matplotlib")
                                  if m in sys.modules)}))
"""


def _probe(env: dict[str, str]) -> dict[str, object]:
    out = subprocess.run([sys.executable, "-c", _PROBE], env=env, cwd=ROOT, capture_output=True, text=True, check=True)
    return dict(json.loads(out.stdout))


def test_import_hilbench_leaves_environment_unchanged_and_imports_no_numba() -> None:
    for env in (
        {**os.environ, "NUMBA_CACHE_DIR": "/nonexistent/base"},
        {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"},
    ):
        got = _probe(env)
        assert got == {"env_same": True, "heavy": []}, got


def test_kernel_import_keys_numba_cache_without_touching_environment(tmp_path: Path) -> None:
    probe = (
        "import os, sys\n"
        "before = dict(os.environ)\n"
        "import numba\n"
        "import hilbench.physics.orifice\n"
        "assert dict(os.environ) == before\n"
        "print(numba.config.CACHE_DIR)\n"
    )
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", probe], env=env, cwd=ROOT, capture_output=True, text=True, check=True)
    cache = Path(out.stdout.strip())
    assert cache.parent == tmp_path and cache.name.startswith("src-"), cache


_IMPORTED = """
import importlib, json, sys
for name in sys.argv[1:]:
    importlib.import_module(name)
print(json.dumps(sorted(getattr(m, "__file__", None) or "" for n, m in list(sys.modules.items())
                        if n == "hilbench" or n.startswith("hilbench."))))
"""


def test_the_cache_key_covers_every_module_a_kernel_module_imports() -> None:
    """The JIT cache key (``hilbench.jit.kernel_sources``) against Python's own import system: every
    hilbench module that importing the kernel modules executes is keyed, so no edit that can
    reach compiled code reuses stale machine code; the report, the replay decoder and the CLI
    are not (an edit there keeps the compiled kernels)."""
    from hilbench.jit import _PKG, kernel_sources

    keyed = {str(f) for f in kernel_sources()}
    kernels = sorted(
        "hilbench." + f.relative_to(_PKG).with_suffix("").as_posix().replace("/", ".")
        for f in _PKG.rglob("*.py")
        if "hilbench.jit" in f.read_text(encoding="utf-8")
    )
    assert "hilbench.physics.pneumatics" in kernels and "hilbench.sim.closed_loop" in kernels
    out = subprocess.run(
        [sys.executable, "-c", _IMPORTED, *kernels], cwd=ROOT, capture_output=True, text=True, check=True
    )
    imported = {str(Path(f).resolve()) for f in json.loads(out.stdout) if f}
    assert imported - keyed == set()
    for outside in ("report/build.py", "replay/decode.py", "cli/main.py"):
        assert str(_PKG / outside) not in keyed, outside
