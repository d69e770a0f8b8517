"""Physics through the study engine: orifice vs BC build-up, Sobol indices vs an analytic answer."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hilbench.study.engine import run_study
from hilbench.study.report import sensitivity
from hilbench.study.results import RESULTS, read_results
from hilbench.study.spec import load_study

from .conftest import SCEN, write_study

# the first test of a process compiles the closed-loop and batched kernels (minutes on a loaded machine)
pytestmark = pytest.mark.timeout(1800)


def test_bc_build_up_time_falls_as_the_inlet_orifice_grows(tmp_path):
    """Emergency fill (not jerk-limited): a larger inlet orifice passes more air, so the brake
    cylinder's 10→90 % build-up is shorter — strictly, on every bogie.  From 35 km/h the stop
    lasts long enough for the BC plateau the build-up time is measured to (from 20 km/h the
    train stands before the cylinders settle and the metric is not computable)."""
    diam = [0.002, 0.0025, 0.003, 0.0035, 0.004]
    study = write_study(
        tmp_path / "orifice.yaml",
        scenario=str(SCEN / "emergency_80kmh.yaml"),
        design={"kind": "grid"},
        parameters={
            "ep_brake.inlet_valve.orifice.diameter_m": {"values": diam},
            "scenario.initial_speed_kmh": {"values": [35]},
        },
        metrics=[f"bc_build_up_time_s_{b}" for b in range(1, 7)],
        chunk_size=6,
    )
    run_study(load_study(study), tmp_path / "out", local_parallel=False)
    rows = read_results(tmp_path / "out" / RESULTS).to_pylist()
    assert [r["ep_brake.inlet_valve.orifice.diameter_m"] for r in rows] == diam
    assert all(r["status"] == "ok" for r in rows)
    for b in range(1, 7):
        t = [r[f"bc_build_up_time_s_{b}"] for r in rows]
        assert all(x is not None for x in t), t
        assert all(later < earlier for earlier, later in zip(t, t[1:])), (b, t)


def _analytic_sobol(v1, v2, a1, a2):
    """Sobol indices of f(v, a) = v²/(2a), v ~ U[v1, v2], a ~ U[a1, a2] independent (closed form):
    f = g(v)·h(a), V_v = Var g·(E h)², V_a = (E g)²·Var h, Var f = E g²·E h² − (E g)²(E h)²."""
    eg = (v2**3 - v1**3) / (3 * (v2 - v1))
    eg2 = (v2**5 - v1**5) / (5 * (v2 - v1))
    eh = math.log(a2 / a1) / (2 * (a2 - a1))
    eh2 = (1 / a1 - 1 / a2) / (4 * (a2 - a1))
    var = eg2 * eh2 - eg**2 * eh**2
    s_v = (eg2 - eg**2) * eh**2 / var
    s_a = eg**2 * (eh2 - eh**2) / var
    return {"S1": [s_v, s_a], "ST": [1 - s_a, 1 - s_v]}


def test_sobol_indices_match_the_analytic_answer(tmp_path):
    """Constant-deceleration stops (model only: the brake chain is inverted so the train
    decelerates at the target): the stopping distance is v0²/(2a); its Sobol indices over
    v0 and a have the closed form above, which the Saltelli study must reproduce within its CIs."""
    scen = tmp_path / "const.yaml"
    scen.write_text(
        "name: const\nconfig: %s\ninitial_speed_kmh: 30\nload_case: AW0\ntime_limit_s: 40\n"
        "brake_initiation_time_s: 0.0\nbrake: {kind: constant_deceleration, deceleration_m_s2: 1.0}\n"
        % (SCEN.parent / "default.yaml"),
        encoding="utf-8",
    )
    v1, v2, a1, a2 = 20.0, 40.0, 0.6, 1.2
    study = write_study(
        tmp_path / "sobol.yaml",
        scenario=str(scen),
        design={"kind": "saltelli", "samples": 128, "seed": 7},
        parameters={
            "scenario.initial_speed_kmh": {"low": v1, "high": v2},
            "scenario.brake.deceleration_m_s2": {"low": a1, "high": a2},
        },
        metrics=["stopping_distance_m"],
        chunk_size=128,
    )
    spec = load_study(study)
    run_study(spec, tmp_path / "out", local_parallel=False)
    rows = read_results(tmp_path / "out" / RESULTS).to_pylist()
    assert len(rows) == 128 * 4 and all(r["status"] == "ok" for r in rows)
    # the metric is the physics' v0²/(2a) (independent check of what the indices are computed on)
    v = np.array([r["scenario.initial_speed_kmh"] for r in rows]) / 3.6
    a = np.array([r["scenario.brake.deceleration_m_s2"] for r in rows])
    s = np.array([r["stopping_distance_m"] for r in rows])
    np.testing.assert_allclose(s, v**2 / (2 * a), rtol=0.02)
    got = sensitivity(spec, rows, "stopping_distance_m")
    want = _analytic_sobol(v1, v2, a1, a2)
    for key in ("S1", "ST"):
        for j in range(2):
            est, ci = float(got[key][j]), float(got[f"{key}_conf"][j])
            assert abs(est - want[key][j]) <= ci, (key, j, est, ci, want[key][j])
            assert ci < 0.25, (key, j, ci)  # informative: N = 128 gives CIs ≈ 0.1–0.2, the indices differ by more
