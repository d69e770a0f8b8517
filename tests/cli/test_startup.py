"""Start-up cost: ``hilbench --help`` and every verb's ``--help`` import no heavy library.

Verb modules keep only argparse at import time and import their machinery inside the
function that runs the verb (issue 14).  Checked by the set of modules a fresh interpreter
has loaded after parsing, never by timing (``hilbench benchmark`` prints the start-up
figures).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from hilbench.cli.main import VERBS

HEAVY = ("numba", "matplotlib", "numpy", "can", "cantools", "scipy", "yaml", "pyarrow", "dask", "SALib")

_PROBE = """
import contextlib, io, json, sys
from hilbench.cli.main import build_parser
argv = json.loads(sys.argv[1])
with contextlib.redirect_stdout(io.StringIO()):
    try:
        build_parser().parse_args(argv)
    except SystemExit:
        pass
print(json.dumps(sorted(m for m in sys.modules if m.split('.')[0] in json.loads(sys.argv[2]))))
"""


def _loaded_after(argv: list[str]) -> list[str]:
    out = subprocess.run(
        [sys.executable, "-c", _PROBE, json.dumps(argv), json.dumps(HEAVY)], capture_output=True, text=True, check=True
    ).stdout
    return sorted({m.split(".")[0] for m in json.loads(out)})


def test_root_help_imports_no_heavy_library() -> None:
    assert _loaded_after(["--help"]) == []


@pytest.mark.parametrize("verb", [v.replace("_", "-") for v in VERBS])
def test_verb_help_imports_no_heavy_library(verb: str) -> None:
    assert _loaded_after([verb, "--help"]) == []


def test_decode_imports_neither_numba_nor_matplotlib(tmp_path: Path) -> None:
    """Decoding a trace needs python-can and cantools, not the JIT or the plotting library."""
    data = Path(__file__).resolve().parents[1] / "data" / "traces"
    trace, dbc = data / "trace.log", data / "fixture.dbc"
    probe = (
        "import sys; from hilbench.cli.main import main; "
        f"rc = main(['replay', {str(trace)!r}, '--decode', '--dbc', {str(dbc)!r}, "
        f"'--out', {str(tmp_path / 'o.csv')!r}]); "
        "print(sorted({m.split('.')[0] for m in sys.modules} & {'numba', 'matplotlib', 'scipy', 'dask'}), rc)"
    )
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "[] 0"
