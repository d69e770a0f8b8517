"""Shared fixtures. The test tree mirrors the package."""

from __future__ import annotations

import os
import socket
from collections.abc import Iterator
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
#: Third-party traces and DBCs (python-can's and cantools' test files), read in place:
#: HILBENCH_SHARED_TRACES or ../shared/traces of the checkout.
SHARED_TRACES = Path(os.environ.get("HILBENCH_SHARED_TRACES") or ROOT.parent / "shared" / "traces")
THIRD_PARTY = SHARED_TRACES / "third-party"
THIRD_PARTY_ABSENT = f"{THIRD_PARTY} is absent (third-party traces/DBCs; set HILBENCH_SHARED_TRACES)"


def pytest_configure(config: pytest.Config) -> None:
    """Hypothesis: CI runs a fixed, derandomised example set (reproducible); locally the default
    random search.  Select with HYPOTHESIS_PROFILE=ci (.ci/run does) or CI=1.  Not in the
    socketcan tier run alone (tests.socketcan.lean: no hypothesis test there, and importing
    hypothesis costs 0.2 s of host CPU, seconds under the VM's tcg)."""
    if config.pluginmanager.has_plugin("tests.socketcan.lean"):
        return
    from hypothesis import settings

    settings.register_profile("ci", derandomize=True, deadline=None, database=None, print_blob=True)
    settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE") or ("ci" if os.environ.get("CI") else "default"))


def have_socketcan() -> bool:
    try:
        s = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)  # type: ignore[attr-defined]
    except (OSError, AttributeError):
        return False
    try:
        s.bind(("vcan0",))
    except OSError:
        return False
    finally:
        s.close()
    return True


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if have_socketcan():
        return
    skip = pytest.mark.skip(reason="no SocketCAN with vcan0 on this kernel (run via scripts/vcan-vm)")
    for item in items:
        if "socketcan" in item.keywords:
            item.add_marker(skip)


@pytest.fixture(scope="session", autouse=True)
def _session_dbc_cache(tmp_path_factory: pytest.TempPathFactory) -> Iterator[None]:
    """The parsed-DBC cache (hilbench/replay/dbccache.py) of the whole run, subprocesses included,
    in a temporary dir instead of the user's ~/.cache/hilbench/dbc (tests/replay: one per test)."""
    old = os.environ.get("HILBENCH_DBC_CACHE")
    os.environ["HILBENCH_DBC_CACHE"] = str(tmp_path_factory.mktemp("dbc-cache-session"))
    yield
    if old is None:
        os.environ.pop("HILBENCH_DBC_CACHE", None)
    else:
        os.environ["HILBENCH_DBC_CACHE"] = old


@pytest.fixture
def repo_root() -> Path:
    return ROOT


@pytest.fixture
def can_leak_check():
    """Fails the test if it leaves a python-can virtual channel open (use via a dir's autouse fixture)."""
    from can.interfaces import virtual

    before = {k: len(v) for k, v in virtual.channels.items()}
    yield
    after = {k: len(v) for k, v in virtual.channels.items()}
    leaked = {k: n - before.get(k, 0) for k, n in after.items() if n > before.get(k, 0)}
    assert not leaked, f"virtual CAN buses left open: {leaked}"


# --- a skip for absent third-party traces is a failure where they should be there ------------
_trace_skips: list[str] = []


def pytest_runtest_logreport(report: pytest.TestReport) -> None:
    if report.skipped and isinstance(report.longrepr, tuple) and THIRD_PARTY_ABSENT in str(report.longrepr[2]):
        _trace_skips.append(report.nodeid)


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    """HILBENCH_REQUIRE_TRACES=1 (scripts/test sets it when the folder exists): any test
    skipped because the third-party traces are absent fails the run."""
    if _trace_skips and os.environ.get("HILBENCH_REQUIRE_TRACES") == "1":
        tr = session.config.pluginmanager.get_plugin("terminalreporter")
        if tr is not None:
            tr.write_line(
                f"HILBENCH_REQUIRE_TRACES=1 but {len(_trace_skips)} test(s) skipped: {THIRD_PARTY_ABSENT}", red=True
            )
        session.exitstatus = pytest.ExitCode.TESTS_FAILED
