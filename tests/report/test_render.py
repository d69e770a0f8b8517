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

pytestmark = pytest.mark.skipif(
    not CHROMIUM.exists(), reason="Debian chromium not installed (scripts/test installs it)"
)


def _chromium(tmp: Path, *args: str) -> subprocess.CompletedProcess[str]:
    cmd = [
        str(CHROMIUM),
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        f"--user-data-dir={tmp / 'profile'}",
        *args,
    ]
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


def _figures_in_dom(dom: str) -> list[dict[str, str]]:
    import html as _html
    import re

    out = []
    for m in re.finditer(r"<figure ([^>]*)>", dom):
        attrs = dict(re.findall(r'([\w-]+)="([^"]*)"', m.group(1)))
        out.append({k: _html.unescape(v) for k, v in attrs.items()})
    return out


UNIT = r".*\[[^\]]+\]\s*$"


def _check_plots(dom: str) -> int:
    import re

    figs = [f for f in _figures_in_dom(dom) if f.get("class") == "plot"]
    for f in figs:
        xs, ys = f["data-xlabels"].split("|"), f["data-ylabels"].split("|")
        assert xs and all(re.fullmatch(UNIT, x) for x in xs), f
        assert ys and all(re.fullmatch(UNIT, y) for y in ys), f
        assert f["data-legend-overlaps"] == "0", f
    return len(figs)


def test_report_and_compare_pages_axis_units_legends_outside_and_first_screen(tmp_path: Path) -> None:
    """From the DOM Chromium parsed: every plot has axis labels with units and no legend box over
    a plotted line (measured on the drawn matplotlib canvas, recorded per figure); the first
    screen is banner → stop figures → stop plot, provenance comes last."""
    from hilbench.report.build import write_comparison

    a, b = tmp_path / "a", tmp_path / "b"
    pairs = {
        "delays": (0.2, 0.2, 0.3, 0.3, 0.25, 0.4),
        "ramps": (1.0, 1.0, 1.1, 1.1, 1.2, 1.2),
        "p_final": (300.0, 300.0, 320.0, 320.0, 300.0, 300.0),
        "target_offset": (3.0, 3.0, -4.0, -4.0, 0.0, 0.0),
    }
    write_session(a, Stop(tr=1.6, **pairs))  # type: ignore[arg-type]
    write_session(b, Stop(tr=1.2, v0=14.0))
    res = write_report(a)
    dom = _chromium(tmp_path, "--dump-dom", res.html_path.resolve().as_uri())
    assert dom.returncode == 0, dom.stderr[-2000:]
    assert _check_plots(dom.stdout) >= 5
    text = dom.stdout
    order = [
        text.index(m)
        for m in ('id="overall"', 'id="stop"', "Stop: speed, deceleration", 'id="verdicts"', 'id="provenance"')
    ]
    assert order == sorted(order)
    # bogies 1–2 and 3–4 identical (5 and 6 differ in delay): said so, drawn once / named per panel
    assert "bogies 1–2 identical (drawn once); bogies 3–4 identical (drawn once)" in text
    assert "bogies 5" not in text.split('id="stop"')[1].split("</figure>")[0]
    page = write_comparison([a, b], tmp_path / "compare.html")
    dom = _chromium(tmp_path, "--dump-dom", page.resolve().as_uri())
    assert _check_plots(dom.stdout) == 2
    assert "<th>unit</th>" in dom.stdout and "<th>definition</th>" in dom.stdout
    assert "v_nom·t_e + (s − v0·t_e)·(v_nom/v0)²" in dom.stdout or "corrected_stopping_distance_m" not in dom.stdout


def test_faulted_session_banner_alarm_table_and_junit(tmp_path: Path) -> None:
    import xml.etree.ElementTree as ET

    alarm = {
        "node": "BCU1",
        "message": "BCU1_Demand",
        "reason": "timeout",
        "t_s": 10.31,
        "cycle": 1031,
        "last_valid_t_s": 10.24,
        "age_s": 0.07,
        "loop_lateness_s": 0.042,
        "max_loop_lateness_s": 0.042,
        "overruns_since_last_frame": 6,
    }
    sup = {
        "alarms": [alarm, {**alarm, "node": "BCU2", "message": "BCU2_Demand"}],
        "safe_state": "emergency",
        "safe_state_applied": True,
        "safe_state_time_s": 10.31,
    }
    write_session(tmp_path, Stop(tr=1.6, extra_summary={"supervision": sup, "verdict": "fault: BCU1"}))
    res = write_report(tmp_path)
    dom = _chromium(tmp_path, "--dump-dom", res.html_path.resolve().as_uri()).stdout
    assert "FAULT: BCU1 BCU1_Demand timeout at cycle 1031" in dom
    assert dom.index('id="overall"') < dom.index('id="alarms"') < dom.index('id="verdicts"')
    assert dom.count("<tr><td>BCU") == 2 and "<td>42.0</td>" in dom and "<td>70.0</td>" in dom
    by = {v.criterion: v for v in res.verdicts}
    assert by["supervision"].status == "fail"
    assert by["service_jerk"].status == "skipped"
    assert by["service_jerk"].message.startswith("not applicable: safe state at t = 10.310 s")
    cases = {c.get("name"): c for c in ET.parse(res.junit_path).getroot().iter("testcase")}
    assert cases["supervision"].find("failure") is not None
    assert res.exit_code == 1
