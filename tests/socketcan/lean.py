"""pytest plugin for the socketcan tier alone (``-p tests.socketcan.lean``, scripts/test's VM run).

Keeps out of the tier's processes two imports that it never uses and that cost minutes under
qemu's tcg, where every line of Python runs 20-40x slower than on the host and the test process
(the forked emulator and session processes inherit it) pays its imports once:

* ``asammdf``: ``import can`` imports ``can.io.mf4``, which imports asammdf when it is installed
  (hilbench's ``mf4`` extra), and with it pandas, pyarrow and canmatrix.  On the host that is
  0.58 of the 0.73 s of CPU of ``import can`` (0.15 s without); in the VM at load 7, 138 s
  against 40-45 s (measured 2026-12-23).  The tier writes no MF4 (tests/replay/test_mf4.py does,
  natively); python-can then lacks only its MF4 reader/writer.
* ``scipy``: numba probes for a BLAS (``numba.np.arraymath`` imports ``scipy.linalg.cython_blas``)
  the first time it loads a kernel, 0.7 s on the host.  No hilbench kernel uses BLAS (``np.dot``,
  ``np.linalg``); numba then only refuses to compile those, and the tier compiles nothing anyway
  (``tests/socketcan/conftest.py`` fails the run on a numba compile).

Each is set to ``None`` in ``sys.modules`` so that importing it raises ImportError, as if it were
not installed; python-can and numba both handle that.  The plugin refuses a run that collects a
test outside ``tests/socketcan`` (the MF4 and study tests need both modules), and is loaded
before any conftest, so before anything imports python-can or numba.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

KEPT_OUT = ("asammdf", "scipy")
TIER = Path(__file__).resolve().parent

_early = [m for m in KEPT_OUT if m in sys.modules]
for _m in KEPT_OUT:
    sys.modules.setdefault(_m, None)  # type: ignore[assignment]  # None: "import m" raises ImportError


def pytest_configure(config: pytest.Config) -> None:
    if _early:
        raise pytest.UsageError(f"tests.socketcan.lean: {', '.join(_early)} imported before the plugin loaded")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    outside = [item.nodeid for item in items if TIER not in item.path.resolve().parents]
    if outside:
        raise pytest.UsageError(
            f"tests.socketcan.lean keeps {', '.join(KEPT_OUT)} out: only for tests/socketcan, "
            f"got {len(outside)} test(s) elsewhere, e.g. {outside[0]}"
        )
