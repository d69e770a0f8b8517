"""Batched integration: a chunk of variants stepped together gives each variant exactly the
run it gets alone through ``hilbench sim``'s runner — for every shipped closed-loop scenario."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from hilbench.sim.closed_loop import ClosedLoopRun
from hilbench.sim.driver_demand import DriverDemand
from hilbench.sim.recording import EV_STOPPED
from hilbench.sim.scenario import load_scenario
from hilbench.study.kernel import step_batch
from hilbench.study.metrics import run_figures
from hilbench.study.spec import study_from_data
from hilbench.study.variants import VariantBuilder

from .conftest import SCEN

# the first test of a process compiles the closed-loop and batched kernels (minutes on a loaded machine)
pytestmark = pytest.mark.timeout(1800)

CLOSED_LOOP = sorted(
    p
    for p in SCEN.glob("*.yaml")
    if (yaml.safe_load(p.read_text()).get("brake") or {}).get("kind") == DriverDemand.KIND
)
METRICS = [
    "stopping_distance_m",
    "mean_deceleration_m_s2",
    "equivalent_response_time_s",
    "max_jerk_m_s3",
    "bc_delay_time_s_1",
    "bc_build_up_time_s_3",
    "bc_final_pressure_kpa_5",
    "wsp_event_count",
    "stopping_time_s",
]


def test_every_closed_loop_scenario_is_covered():
    assert {p.stem for p in CLOSED_LOOP} >= {
        "ep_compound_45kmh",
        "emergency_80kmh",
        "pure_air_43kmh",
        "wsp_low_adhesion_60kmh",
    }


@pytest.mark.parametrize("scenario", CLOSED_LOOP, ids=lambda p: p.stem)
def test_batched_equals_one_at_a_time(scenario, tmp_path):
    spec = study_from_data(
        {
            "scenario": str(scenario),
            "design": {"kind": "list"},
            "metrics": METRICS,
            "runs": [
                {"ep_brake.inlet_valve.orifice.diameter_m": d, "scenario.initial_speed_kmh": v}
                for d, v in ((0.0028, 40.0), (0.0022, 30.0), (0.0034, 25.0))
            ],
        },
        tmp_path / "s.yaml",
    )
    b = VariantBuilder(spec)
    values = [tuple(r[p.text] for p in spec.params) for r in spec.runs]
    batch = [ClosedLoopRun(*b.build(v)) for v in values]
    step_batch(batch)
    for v, rb in zip(values, batch):
        sc, system = b.build(v)
        single = ClosedLoopRun(sc, system)
        single.run()
        assert rb.rows == single.rows
        for a, s in ((rb.out_y, single.out_y), (rb.out_r, single.out_r)):
            np.testing.assert_allclose(a[: rb.rows], s[: single.rows], rtol=1e-9, atol=0.0)
        fb, _ = run_figures(rb.recording(), sc, METRICS, None)
        fs, _ = run_figures(single.recording(), sc, METRICS, None)
        assert fb.keys() == fs.keys()
        for k in fb:
            if fs[k] is None:
                assert fb[k] is None, k
            else:
                assert fb[k] == pytest.approx(fs[k], rel=1e-9, abs=0.0), k
        assert fs["stopping_distance_m"] is not None


@pytest.mark.parametrize("name", ["ep_compound_45kmh", "wsp_low_adhesion_60kmh"])
def test_more_variants_than_lanes_bit_for_bit(name, tmp_path):
    """Seven variants through the four lanes (lanes refilled as variants stop, stops at
    different times, one variant with a longer e-brake dead time, i.e. another ring size):
    every record and final state equal bit for bit to the variant run alone."""
    spec = study_from_data(
        {
            "scenario": str(SCEN / f"{name}.yaml"),
            "design": {"kind": "list"},
            "metrics": METRICS,
            "runs": [
                {
                    "ep_brake.inlet_valve.orifice.diameter_m": d,
                    "scenario.initial_speed_kmh": v,
                    "train.car_types.Mc.electric_brake.dead_time_s": td,
                }
                for d, v, td in ((0.0028, 40.0, 0.15), (0.0022, 30.0, 0.15), (0.0034, 25.0, 0.15),
                                 (0.0030, 55.0, 0.35), (0.0025, 20.0, 0.15), (0.0031, 35.0, 0.15),
                                 (0.0027, 45.0, 0.15))
            ],
        },
        tmp_path / "s.yaml",
    )  # fmt: skip
    b = VariantBuilder(spec)
    values = [tuple(r[p.text] for p in spec.params) for r in spec.runs]
    batch = [ClosedLoopRun(*b.build(v)) for v in values]
    step_batch(batch)
    stop_rows = set()
    for v, rb in zip(values, batch):
        single = ClosedLoopRun(*b.build(v))
        single.run()
        assert rb.rows == single.rows
        stop_rows.add(rb.rows)
        np.testing.assert_array_equal(rb.out_y[: rb.rows], single.out_y[: single.rows])
        np.testing.assert_array_equal(rb.out_r[: rb.rows], single.out_r[: single.rows])
        np.testing.assert_array_equal(rb.events, single.events)
        np.testing.assert_array_equal(rb.st.xe, single.st.xe)
        np.testing.assert_array_equal(rb.st.x, single.st.x)
    assert len(stop_rows) == len(values)  # every variant stopped at its own row


def test_base_variant_is_the_hilbench_sim_run(tmp_path):
    """No parameter changed → the study's in-memory build is the scenario file's own run."""
    path = SCEN / "ep_compound_45kmh.yaml"
    spec = study_from_data(
        {
            "scenario": str(path),
            "design": {"kind": "list"},
            "metrics": METRICS,
            "runs": [{"scenario.initial_speed_kmh": 45}],
        },
        tmp_path / "s.yaml",
    )
    b = VariantBuilder(spec)
    [rb] = batch = [ClosedLoopRun(*b.build((45,)))]
    step_batch(batch, parallel=True)
    ref = ClosedLoopRun(load_scenario(path))  # loads its config from the file, as hilbench sim does
    ref.run()
    assert rb.rows == ref.rows
    np.testing.assert_array_equal(rb.out_y[: rb.rows], ref.out_y[: ref.rows])
    np.testing.assert_array_equal(rb.out_r[: rb.rows], ref.out_r[: ref.rows])


def _one_variant(tmp_path, **values):
    spec = study_from_data(
        {
            "scenario": str(SCEN / "ep_compound_45kmh.yaml"),
            "design": {"kind": "list"},
            "metrics": METRICS,
            "runs": [values],
        },
        tmp_path / "s.yaml",
    )
    return VariantBuilder(spec), tuple(values.values())


def test_a_variant_at_its_time_limit_fills_its_record_and_stops_there(tmp_path):
    """The lanes write each record in place up to its last row (the time limit), then end the
    variant, as the single run does."""
    b, v = _one_variant(tmp_path, **{"scenario.time_limit_s": 3.0})
    [rb] = batch = [ClosedLoopRun(*b.build(v))]
    step_batch(batch)
    single = ClosedLoopRun(*b.build(v))
    single.run()
    assert rb.rows == single.rows == rb.out_y.shape[0]  # every row of the record, no stop before
    assert rb.events[EV_STOPPED] == 0.0
    np.testing.assert_array_equal(rb.out_y, single.out_y)
    np.testing.assert_array_equal(rb.out_r, single.out_r)


def test_a_record_the_lanes_cannot_write_in_place_is_refused(tmp_path):
    b, v = _one_variant(tmp_path, **{"scenario.initial_speed_kmh": 30.0})
    r = ClosedLoopRun(*b.build(v))
    r.out_y = np.asfortranarray(r.out_y)
    with pytest.raises(ValueError, match="C-contiguous float64"):
        step_batch([r])


def test_a_runner_whose_record_is_full_is_refused(tmp_path):
    """The lanes write the next row unchecked: a runner at the end of its record is not passed in."""
    b, v = _one_variant(tmp_path, **{"scenario.time_limit_s": 1.5})
    r = ClosedLoopRun(*b.build(v))
    step_batch([r])
    assert r.rows == r.out_y.shape[0]
    rows = r.rows
    with pytest.raises(ValueError, match="record is full"):
        step_batch([r])
    assert r.rows == rows
