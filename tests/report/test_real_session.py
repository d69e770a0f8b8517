"""Report on a real session folder written by ``hilbench sim`` (the shipped axle-load scenario)."""

from __future__ import annotations

import base64
import io
import json
from pathlib import Path

import matplotlib.image as mpimg
import pytest

from hilbench.paths import SCENARIO_DIR
from hilbench.report.build import write_report
from tests.report.test_render import CHROMIUM, _chromium
from tests.report.test_report import PNG_SIGNATURE, parse

SCENARIO = SCENARIO_DIR / "axle_load_80kmh.yaml"


@pytest.fixture(scope="module")
def sim_session(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from hilbench.sim.session import run_scenario  # what `hilbench sim SCENARIO --out DIR` runs

    out = tmp_path_factory.mktemp("sim") / "session"
    run_scenario(SCENARIO, out)
    return out


def test_report_of_a_sim_session_matches_its_summary(sim_session: Path) -> None:
    res = write_report(sim_session)
    cells = parse(res.html_path.read_text(encoding="utf-8"))
    assert cells.external == [] and len(cells.imgs) >= 4
    for src in cells.imgs:
        png = base64.b64decode(src.split(",", 1)[1])
        assert png.startswith(PNG_SIGNATURE)
        assert mpimg.imread(io.BytesIO(png), format="png").shape[0] > 100
    summary = json.loads((sim_session / "summary.json").read_text())
    dt = 0.01  # the scenario's output period
    compared = [k for k, v in summary.items() if k in cells.values and isinstance(v, float)]
    assert {"stopping_distance_m", "mean_deceleration_m_s2", "equivalent_response_time_s", "max_jerk_m_s3",
            "bc_delay_time_s_1", "bc_build_up_time_s_6"} <= set(compared)
    for k in compared:
        # the session knows the exact standstill step (1 ms); the record resolves it to one 10 ms sample
        tol = dt * 1.01 if k.endswith("_s") else 5e-3 * abs(summary[k])
        assert cells.values[k] == pytest.approx(summary[k], abs=tol), k
    assert res.mismatches == frozenset()
    assert not any(v.status == "fail" for v in res.verdicts)


@pytest.mark.skipif(not CHROMIUM.exists(), reason="Debian chromium not installed (scripts/test installs it)")
def test_report_of_a_sim_session_renders(sim_session: Path, tmp_path: Path) -> None:
    res = write_report(sim_session)
    shot = tmp_path / "shot.png"
    r = _chromium(tmp_path, f"--screenshot={shot}", "--window-size=1280,2000", res.html_path.resolve().as_uri())
    assert r.returncode == 0 and shot.is_file(), r.stderr[-2000:]
    gray = mpimg.imread(shot)[..., :3].mean(axis=2)
    assert float(gray.var()) > 1e-3
