"""Small studies for the study-engine tests (the machine is shared: keep them short)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
SCEN = ROOT / "configs" / "scenarios"


def write_study(path: Path, **data: Any) -> Path:
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


@pytest.fixture
def short_study(tmp_path: Path) -> Path:
    """8 LHS variants of the emergency stop from ~20 km/h (≈ 3 s stops), 3 per chunk."""
    return write_study(
        tmp_path / "short.yaml",
        scenario=str(SCEN / "emergency_80kmh.yaml"),
        design={"kind": "lhs", "samples": 8, "seed": 3},
        parameters={
            "ep_brake.inlet_valve.orifice.diameter_m": {"low": 0.002, "high": 0.0035},
            "scenario.initial_speed_kmh": {"low": 15, "high": 22},
        },
        metrics=["stopping_distance_m", "bc_build_up_time_s_3", "equivalent_response_time_s"],
        chunk_size=3,
    )
