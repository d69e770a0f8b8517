"""Fixtures for the replay tests: fixture traces, the CLI with only the replay verb, leak check."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

import hilbench.cli.main as cli_main


@pytest.fixture(autouse=True)
def _no_open_virtual_buses(can_leak_check: None) -> Iterator[None]:
    yield


@pytest.fixture(autouse=True)
def _own_dbc_cache(tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch) -> None:
    """The parsed-DBC cache of the tests in a temporary dir, not the user's."""
    monkeypatch.setenv("HILBENCH_DBC_CACHE", str(tmp_path_factory.mktemp("dbc-cache")))


CliRunner = Callable[..., tuple[int, str, str]]


@pytest.fixture
def cli(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> CliRunner:
    """``cli("replay", ...) -> (exit code, stdout, stderr)`` through the real ``main``."""
    monkeypatch.setattr(cli_main, "VERBS", ("replay",))

    def run(*args: object) -> tuple[int, str, str]:
        rc = cli_main.main([str(a) for a in args])
        out, err = capsys.readouterr()
        return rc, out, err

    return run


@pytest.fixture(scope="session")
def recorded_session(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A default ``hilbench run`` (EP compound stop from 45 km/h, lock-step, six emulated BCUs)."""
    out = tmp_path_factory.mktemp("session")
    saved = cli_main.VERBS
    cli_main.VERBS = ("run",)
    try:
        # exit 1 = a requirement failed, the session itself is complete: the calibrated train's
        # full-service (B7) blended stop misses the 0.8 m/s² service criterion (README Calibration)
        assert cli_main.main(["run", "--out", str(out)]) in (0, 1)
        assert (out / "summary.json").is_file()
    finally:
        cli_main.VERBS = saved
    return out
