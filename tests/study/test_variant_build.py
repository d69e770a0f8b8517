"""Variant build without re-resolving the config per run: the same system as the strict loader,
the same refusals; and reused record buffers leave a chunk's results unchanged."""

from __future__ import annotations

import numpy as np
import pytest

from hilbench.errors import ConfigError
from hilbench.sim.closed_loop import ClosedLoopRun
from hilbench.study import chunk as chunk_mod
from hilbench.study.chunk import ChunkTask, run_chunk
from hilbench.study.design import design_values
from hilbench.study.spec import load_study, study_from_data
from hilbench.study.variants import VariantBuilder

from .conftest import SCEN

pytestmark = pytest.mark.timeout(1800)

PARAMS = {
    "ep_brake.inlet_valve.orifice.diameter_m": {"low": 0.002, "high": 0.004},
    "ep_brake.output_chamber.volume_m3": {"low": 1.0e-4, "high": 3.0e-4},
    "control.demand.jerk_max_m_s3": {"low": 0.6, "high": 0.9},
}


def _spec(tmp_path, params=PARAMS, samples=6):
    return study_from_data(
        {
            "scenario": str(SCEN / "emergency_80kmh.yaml"),
            "design": {"kind": "lhs", "samples": samples, "seed": 2},
            "parameters": params,
            "metrics": ["stopping_distance_m"],
        },
        tmp_path / "s.yaml",
    )


def test_patched_sections_equal_the_strict_loader(tmp_path):
    spec = _spec(tmp_path)
    b = VariantBuilder(spec)
    values = design_values(spec)
    for v in values:
        sc, system = b.build(v)
        sc_s, system_s = b.build_strict(v)
        assert system == system_s
        assert sc == sc_s
        assert system.ep_brake.inlet_valve.orifice.diameter_m == v[0]
        assert system.ep_brake.output_chamber.volume_m3 == v[1]
        assert system.control.demand.jerk_max_m_s3 == v[2]
    assert b.fast is True  # the first build was compared with the strict one and agreed


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("ep_brake.inlet_valve.orifice.diameter_m", -0.001),
        ("ep_brake.output_chamber.volume_m3", 0.0),
        ("ep_brake.output_chamber.volume_m3", "big"),
    ],
)
def test_a_value_the_loader_refuses_gives_its_message(tmp_path, key, value):
    spec = study_from_data(
        {
            "scenario": str(SCEN / "emergency_80kmh.yaml"),
            "design": {"kind": "list"},
            "runs": [{key: value}],
            "metrics": ["stopping_distance_m"],
        },
        tmp_path / "l.yaml",
    )
    b = VariantBuilder(spec)
    with pytest.raises(ConfigError) as strict:
        b.build_strict((value,))
    with pytest.raises(ConfigError) as fast:
        b.build((value,))
    assert str(fast.value) == str(strict.value)
    assert key.split(".")[-1] in str(fast.value)


def test_a_chunk_run_again_on_reused_records_gives_the_same_rows(short_study):
    spec = load_study(short_study)
    task = ChunkTask(spec, tuple(enumerate(design_values(spec)))[:3])
    first = run_chunk(task)  # its record buffers go back to the pool afterwards
    assert chunk_mod._POOL.free, "the chunk's record buffers were not kept"
    b = VariantBuilder(spec)
    runner = ClosedLoopRun(*b.build(task.runs[0][1]))
    chunk_mod._POOL.lend(runner)
    assert not np.any(runner.out_y) and not np.any(runner.out_r)  # a lent buffer is all zeros again
    chunk_mod._POOL.free.setdefault((runner.out_y.shape, runner.out_r.shape), []).append(
        (runner.out_y, runner.out_r, 0)
    )
    again = run_chunk(task)  # on reused buffers
    for a, b2 in zip(first, again):
        assert {k: v for k, v in a.items() if k != "wall_time_s"} == {k: v for k, v in b2.items() if k != "wall_time_s"}
    assert all(r["status"] == "ok" for r in first)
