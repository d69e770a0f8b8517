"""The study's compiled metric pass (hilbench.study.fast_metrics via metrics.stop_figures) gives
the brake test report's figures: against closed forms on a synthetic record, and against the
report's numpy registry (an independent implementation of the same definitions) on every
shipped closed-loop scenario."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from hilbench.physics import train_layout as tl
from hilbench.sim import closed_loop as cl
from hilbench.sim.closed_loop import ClosedLoopRun
from hilbench.sim.recording import EV_INITIATED, EV_T_INIT, N_EV
from hilbench.study.kernel import step_batch
from hilbench.study.metrics import FAST_NAMES, fast_plan, run_figures, stop_figures
from hilbench.study.spec import study_from_data
from hilbench.study.variants import VariantBuilder
from hilbench.units import P_ATM_PA

from .test_batched import CLOSED_LOOP

pytestmark = pytest.mark.timeout(1800)

PER_BOGIE = [
    f"{m}_{b}" for m in ("bc_delay_time_s", "bc_build_up_time_s", "bc_final_pressure_kpa") for b in range(1, 7)
]
ALL = [*FAST_NAMES, *PER_BOGIE]


def _assert_same(fast: dict[str, float | None] | None, report: dict[str, float | None]) -> None:
    assert fast is not None
    for n in ALL:
        if report[n] is None:
            assert fast[n] is None, n
        else:
            assert fast[n] == pytest.approx(report[n], rel=1e-9, abs=1e-12), n


def _ramp(t: np.ndarray, t_a: float, t_b: float, level: float) -> np.ndarray:
    return np.clip((t - t_a) / (t_b - t_a), 0.0, 1.0) * level


def _synthetic() -> SimpleNamespace:
    """Brake at t0 = 1 s: speed 10 m/s falling at 1 m/s² to standstill at 11 s (record to 12 s); total brake force
    ramps 0 → 100 kN over 1.0–1.5 s; BC pressure of every bogie 0 → 300 kPa over 1.0–2.0 s,
    bogie 2 with WSP active from 1.5 s (before its BC pressure settles)."""
    t = np.arange(1201) * 0.01
    y = np.zeros((t.size, tl.N_Y))
    r = np.zeros((t.size, cl.N_R))
    u = np.clip(t - 1.0, 0.0, 10.0)  # at rest from 11 s
    y[:, tl.Y_TIME] = t
    y[:, tl.Y_SPEED] = 10.0 - u
    y[:, tl.Y_DISTANCE] = 10.0 * t - 0.5 * u * u  # 10 m/s until t0, then decelerating
    y[:, tl.Y_BRAKE_FORCE] = _ramp(t, 1.0, 1.5, 100e3)
    r[:, cl.R_DRIVER] = np.where(t >= 1.0, 1.0, 0.0)
    r[:, cl.R_BC : cl.R_BC + 6] = P_ATM_PA + 1e3 * _ramp(t, 1.0, 2.0, 300.0)[:, None]
    r[t >= 1.5, cl.R_WSP + 1] = 1.0
    ev = np.zeros(N_EV)
    ev[EV_INITIATED], ev[EV_T_INIT] = 1.0, 1.0
    return SimpleNamespace(out_y=y, out_r=r, rows=t.size, events=ev)


def test_closed_forms_on_a_synthetic_stop():
    f = stop_figures(_synthetic(), fast_plan(ALL))
    assert f is not None
    assert f["brake_initiation_time_s"] == 1.0
    assert f["initial_speed_m_s"] == pytest.approx(10.0, abs=1e-9)
    assert f["stopping_time_s"] == pytest.approx(10.0, abs=1e-9)  # v0 / a
    assert f["stopping_distance_m"] == pytest.approx(50.0, abs=1e-6)  # v0² / (2 a)
    assert f["mean_deceleration_m_s2"] == pytest.approx(1.0, abs=1e-8)
    # force: 10 % at 1.05 s, 90 % at 1.45 s → t_e = 0.05 + 0.4 / 2
    assert f["equivalent_response_time_s"] == pytest.approx(0.25, abs=1e-9)
    for b in (1, 3, 4, 5, 6):  # 30 kPa at 1.1 s, 270 kPa at 1.9 s, plateau 300 kPa
        assert f[f"bc_delay_time_s_{b}"] == pytest.approx(0.1, abs=1e-9)
        assert f[f"bc_build_up_time_s_{b}"] == pytest.approx(0.8, abs=1e-9)
        assert f[f"bc_final_pressure_kpa_{b}"] == pytest.approx(300.0, abs=1e-9)
    for m in ("bc_delay_time_s_2", "bc_build_up_time_s_2", "bc_final_pressure_kpa_2"):
        assert f[m] is None, m  # WSP before the plateau: not computed (as the report says)


def test_only_the_fast_names_take_the_fast_path():
    assert fast_plan(["stopping_distance_m", "bc_build_up_time_s_3"]) is not None
    for other in ("max_jerk_m_s3", "bc_overshoot_pct_3", "bc_build_up_time_s_7", "stopped"):
        assert fast_plan(["stopping_distance_m", other]) is None, other
    never = _synthetic()
    never.events[EV_INITIATED] = 0.0
    assert stop_figures(never, fast_plan(ALL)) is None  # no brake initiation: the report's path


@pytest.mark.parametrize("scenario", CLOSED_LOOP, ids=lambda p: p.stem)
def test_fast_pass_equals_the_report(scenario, tmp_path):
    spec = study_from_data(
        {
            "scenario": str(scenario),
            "design": {"kind": "list"},
            "metrics": ["stopping_distance_m"],
            "runs": [
                {"ep_brake.inlet_valve.orifice.diameter_m": d, "scenario.initial_speed_kmh": v}
                for d, v in ((0.0022, 30.0), (0.0034, 40.0))
            ],
        },
        tmp_path / "s.yaml",
    )
    b = VariantBuilder(spec)
    built = [b.build(tuple(r[p.text] for p in spec.params)) for r in spec.runs]
    runners = [ClosedLoopRun(sc, system) for sc, system in built]
    step_batch(runners)
    plan = fast_plan(ALL)
    for (sc, _), run in zip(built, runners):
        fast = stop_figures(run, plan)
        report, _ = run_figures(run.recording(), sc, ALL, None)
        _assert_same(fast, report)


def _registry(run: SimpleNamespace, names: list[str]) -> dict[str, float | None]:
    """The report's numpy registry on the same record (signals.csv columns, t0 from the summary)."""
    from hilbench.report.metrics import evaluate
    from hilbench.report.recording import Recording
    from hilbench.report.session import Signals

    col_names, data = cl.closed_loop_columns(run.out_y[: run.rows], run.out_r[: run.rows])
    rec = Recording(Signals({n: data[:, i] for i, n in enumerate(col_names)}), {"brake_initiation_time_s": 1.0})
    bases = sorted({n if n in FAST_NAMES else n.rsplit("_", 1)[0] for n in names})
    by_name = {v.name: v.value for v in evaluate(rec, bases)}
    return {n: by_name.get(n) for n in names}


def _cut_before_standstill(run: SimpleNamespace) -> None:
    run.rows = 801  # record ends at 8 s, the train still moving


def _released_early(run: SimpleNamespace) -> None:
    t = run.out_y[:, tl.Y_TIME]
    run.out_r[t >= 1.8, cl.R_DRIVER] = 0.0  # release command before the BC pressure settles


def _never_quite_stops(run: SimpleNamespace) -> None:
    v = run.out_y[:, tl.Y_SPEED]
    run.out_y[:, tl.Y_SPEED] = np.maximum(v, 0.005)  # sensor floor: standstill is ≤ 0.01 m/s


def _slow_force(run: SimpleNamespace) -> None:
    t = run.out_y[:, tl.Y_TIME]
    run.out_y[:, tl.Y_BRAKE_FORCE] = 100e3 * (1.0 - np.exp(-np.clip(t - 1.0, 0.0, None) / 0.7))


@pytest.mark.parametrize("edit", [_cut_before_standstill, _released_early, _never_quite_stops, _slow_force])
def test_fast_pass_equals_the_report_on_edge_cases(edit):
    run = _synthetic()
    edit(run)
    fast = stop_figures(run, fast_plan(ALL))
    report = _registry(run, ALL)
    _assert_same(fast, report)
    if edit is _cut_before_standstill:
        assert fast["stopping_distance_m"] is None
        assert fast["equivalent_response_time_s"] is not None
    if edit is _released_early:
        assert fast["bc_build_up_time_s_1"] is None  # the plateau search ends at the release


def test_a_chunk_with_mixed_metrics_gives_the_report_figures(short_study):
    """Fast names through the compiled pass, the others (jerk, overshoot) through the report:
    each row equals the report's figures of the same run computed alone."""
    from hilbench.study.chunk import ChunkTask, run_chunk
    from hilbench.study.design import design_values
    from hilbench.study.spec import load_study

    names = ["stopping_distance_m", "max_jerk_m_s3", "bc_build_up_time_s_3", "bc_overshoot_pct_3", "stopped"]
    spec = load_study(short_study)
    spec = study_from_data({**_study_data(spec), "metrics": names}, spec.path)
    runs = tuple(enumerate(design_values(spec)))[:3]
    rows = run_chunk(ChunkTask(spec, runs))
    b = VariantBuilder(spec)
    for (_, v), row in zip(runs, rows):
        sc, system = b.build(v)
        single = ClosedLoopRun(sc, system)
        single.run()
        report, _ = run_figures(single.recording(), sc, names, None)
        for n in names:
            if report[n] is None:
                assert row[n] is None, n
            else:
                assert row[n] == pytest.approx(report[n], rel=1e-9, abs=1e-12), n


def _study_data(spec):
    import yaml

    with open(spec.path, encoding="utf-8") as f:
        return yaml.safe_load(f)
