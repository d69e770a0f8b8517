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
