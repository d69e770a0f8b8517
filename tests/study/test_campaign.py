"""Type-test campaign: the matrix runs on the study engine, with the brake test report's verdicts."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from hilbench.cli.main import main
from hilbench.report import write_report
from hilbench.study.results import RESULTS, read_results

from .conftest import SCEN

# the first test of a process compiles the closed-loop and batched kernels (minutes on a loaded machine)
pytestmark = pytest.mark.timeout(1800)


def test_campaign_matrix_verdicts_and_worst_margins(tmp_path: Path, capsys):
    camp = tmp_path / "camp.yaml"
    camp.write_text(
        yaml.safe_dump(
            {
                "name": "mini",
                "scenario": str(SCEN / "ep_compound_45kmh.yaml"),
                "load_cases": ["AW0", "AW3"],
                "speeds_kmh": [20],
                "modes": ["emergency", "pure_air"],
                "adhesion": ["dry"],
                "time_limit_s": 30,
            }
        )
    )
    rc = main(["campaign", str(camp), "--out", str(tmp_path / "out"), "--keep", "0", "--keep", "3"])
    out = capsys.readouterr().out
    assert rc in (0, 1)
    rows = read_results(tmp_path / "out" / RESULTS).to_pylist()
    assert [r["label"] for r in rows] == [
        "AW0 20 km/h emergency dry",
        "AW0 20 km/h pure_air dry",
        "AW3 20 km/h emergency dry",
        "AW3 20 km/h pure_air dry",
    ]
    assert all(r["status"] == "ok" for r in rows)
    # emergency (not jerk-limited, emergency level) stops shorter than full service pure air
    for lc in (0, 2):
        assert rows[lc]["stopping_distance_m"] < rows[lc + 1]["stopping_distance_m"]
    # the verdict counts are those of the brake test report of the kept run's session folder
    for i in (0, 3):
        rep = write_report(tmp_path / "out" / "runs" / f"run-{i:06d}")
        for st in ("pass", "marginal", "fail"):
            assert rows[i][f"n_{st}"] == rep.count(st), (i, st)
    page = (tmp_path / "out" / "campaign.html").read_text()
    assert page.count("data-run=") == 4
    assert 'id="worst"' in page and "runs/run-000000/report.html" in page
    margins = [k for k in rows[0] if k.startswith("margin:")]
    assert margins and any(rows[0][k] is not None for k in margins)
    assert "campaign mini: 4 runs" in out
