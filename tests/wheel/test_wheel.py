"""The installed wheel finds its default scenario, config and DBC (importlib.resources).

Builds the wheel from a copy of the checkout, installs it without dependencies into a fresh
venv (the dependencies come from the test venv's site-packages through a ``.pth`` line, so
nothing is downloaded), and runs ``hilbench check`` and ``hilbench run --no-live`` from an
empty folder: no checkout anywhere on the path.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path
from xml.etree import ElementTree

import pytest

ROOT = Path(__file__).resolve().parents[2]
IGNORE = shutil.ignore_patterns(
    ".venv", ".git", ".cache", "runs", ".hypothesis", "__pycache__", "*.egg-info", "build", ".pytest_cache", "dist"
)


def _run(cmd: list[str], cwd: Path, env: dict[str, str], timeout: float = 900) -> subprocess.CompletedProcess[str]:
    return subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout, check=False)


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, str]]:
    tmp = tmp_path_factory.mktemp("wheel")
    src = tmp / "src"
    shutil.copytree(ROOT, src, symlinks=True, ignore=IGNORE)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    r = _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp / "dist"), str(src)], tmp, env)
    assert r.returncode == 0, r.stderr[-3000:]
    (wheel,) = (tmp / "dist").glob("hilbench-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    for rel in (
        "configs/default.yaml",
        "configs/scenarios/ep_compound_45kmh.yaml",
        "configs/requirements/default.yaml",
        "dbc/hilbench.dbc",
    ):
        assert f"hilbench/data/{rel}" in names, rel
    venv = tmp / "venv"
    r = _run([sys.executable, "-m", "venv", str(venv)], tmp, env)
    assert r.returncode == 0, r.stderr[-3000:]
    py = venv / "bin" / "python"
    r = _run([str(py), "-m", "pip", "install", "-q", "--no-deps", "--no-index", str(wheel)], tmp, env)
    assert r.returncode == 0, r.stderr[-3000:]
    site = Path(
        _run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], tmp, env).stdout.strip()
    )
    (site / "zz_test_deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")  # numpy, numba, ... only
    env = {**env, "PATH": f"{venv / 'bin'}:{env.get('PATH', '')}", "NUMBA_CACHE_DIR": str(tmp / "numba")}
    return venv, env


@pytest.mark.slow
@pytest.mark.timeout(1800)
def test_installed_wheel_runs_check_and_a_session_from_an_empty_folder(installed, tmp_path: Path) -> None:
    venv, env = installed
    work = tmp_path / "empty"
    work.mkdir()
    code = (
        "import hilbench, hilbench.paths as p; print(hilbench.__file__); print(p.DEFAULT_CONFIG); print(p.DEFAULT_DBC)"
    )
    where = _run([str(venv / "bin" / "python"), "-c", code], work, env)
    assert where.returncode == 0, where.stderr
    pkg, cfg, dbc = (Path(x) for x in where.stdout.split())
    assert venv in pkg.parents and venv in cfg.parents and venv in dbc.parents
    assert ROOT not in cfg.parents and cfg.is_file() and dbc.is_file()
    r = _run([str(venv / "bin" / "hilbench"), "check"], work, env)
    assert r.returncode == 0, r.stderr
    assert f"{cfg}: OK" in r.stdout
    r = _run([str(venv / "bin" / "hilbench"), "run", "--no-live"], work, env, timeout=1500)
    out = work / "runs" / "ep_compound_45kmh"
    assert (out / "report.html").is_file() and (out / "summary.json").is_file() and (out / "trace.log").is_file()
    # exit code = the report's verdict (the calibrated train fails two service criteria: README)
    failures = sum(
        int(s.get("failures", 0)) for s in ElementTree.parse(out / "verdicts.xml").getroot().iter("testsuite")
    )
    assert r.returncode == (1 if failures else 0), r.stdout[-2000:] + r.stderr[-3000:]
    assert sorted(p.name for p in work.iterdir()) == ["runs"]  # nothing else written in the working folder
