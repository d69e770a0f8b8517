"""The report renders in headless Chromium (Debian ``chromium``): DOM intact, screenshot not blank."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest

from hilbench.report.build import write_report
from tests.report.synth import Stop, write_session

CHROMIUM = Path("/usr/bin/chromium")

pytestmark = pytest.mark.skipif(not CHROMIUM.exists(), reason="Debian chromium not installed (scripts/test installs it)")


def _chromium(tmp: Path, *args: str) -> subprocess.CompletedProcess[str]:
    cmd = [str(CHROMIUM), "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
           "--disable-background-networking", "--disable-component-update", "--disable-sync",
           f"--user-data-dir={tmp / 'profile'}", *args]
    env = {k: v for k, v in os.environ.items() if k != "DBUS_SESSION_BUS_ADDRESS"}
    return subprocess.run(cmd, capture_output=True, text=True, timeout=180, env=env, check=False)


def test_report_renders_in_headless_chromium(tmp_path: Path) -> None:
    session = tmp_path / "session"
    write_session(session, Stop(tr=1.6, release_after_stop_s=2.0))
    res = write_report(session)
    url = res.html_path.resolve().as_uri()

    dom = _chromium(tmp_path, "--dump-dom", url)
    assert dom.returncode == 0, dom.stderr[-2000:]
    # the browser parsed the whole page: verdict table, metric tables and every embedded image
    for marker in ('id="verdicts"', 'id="metrics"', 'id="per-index"', "</html>"):
        assert marker in dom.stdout, marker
    assert dom.stdout.count("data:image/png;base64,") == res.html_path.read_text().count("data:image/png;base64,")
    assert "CONSOLE" not in dom.stderr and "Uncaught" not in dom.stderr

    shot = tmp_path / "shot.png"
    r = _chromium(tmp_path, f"--screenshot={shot}", "--window-size=1280,2000", url)
    assert r.returncode == 0 and shot.is_file(), r.stderr[-2000:]
    img = mpimg.imread(shot)
    assert img.shape[:2] == (2000, 1280)
    gray = img[..., :3].mean(axis=2)
    assert float(np.var(gray)) > 1e-3  # not blank
    assert float(np.mean(gray < 0.5)) > 0.005  # there is dark text/lines on the page
    # the verdict banner is coloured (pass green / fail red): some strongly non-gray pixels
    sat = img[..., :3].max(axis=2) - img[..., :3].min(axis=2)
    assert float(np.mean(sat > 0.05)) > 0.001
