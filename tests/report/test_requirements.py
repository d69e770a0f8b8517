"""Requirements file: strict loading, applicability, verdict/margin arithmetic, shipped defaults."""

from __future__ import annotations

from pathlib import Path

import pytest

from hilbench.errors import ConfigError
from hilbench.report.build import DEFAULT_REQUIREMENTS
from hilbench.report.metrics import METRICS, MetricValue
from hilbench.report.recording import Recording
from hilbench.report.requirements import adhesion_class, applicable, judge, load_requirements, not_applicable
from hilbench.report.session import Signals
from tests.report.synth import Stop


def write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "req.yaml"
    p.write_text(text, encoding="utf-8")
    return p


def mv(name: str, value: float | None, index: int | None = None) -> MetricValue:
    full = name if index is None else f"{name}_{index}"
    return MetricValue(full, name, index, value, METRICS[name].unit, "" if value is not None else "no data")


def rec(mode: str = "service", load_case: str = "AW2", a_f: float = 1.0) -> Recording:
    st = Stop(mode=mode, load_case=load_case, a_f=a_f)
    return Recording(Signals(st.columns()), st.summary())


def test_unknown_metric_refused_with_known_names_on_one_line(tmp_path: Path) -> None:
    p = write(tmp_path, "criteria:\n  - metric: mean_decel\n    min: 0.8\n")
    with pytest.raises(ConfigError) as e:
        load_requirements(p)
    msg = str(e.value)
    assert msg.startswith(f"{p}: criteria[0].metric: unknown metric 'mean_decel' (known: ")
    assert "\n" not in msg
    assert all(name in msg for name in METRICS)


@pytest.mark.parametrize(
    "body, expect",
    [
        ("  - metric: max_jerk_m_s3\n    maxx: 1\n", "criteria[0].maxx: unknown key"),
        ("  - metric: max_jerk_m_s3\n", "criteria[0]: expected at least one limit"),
        ("  - metric: max_jerk_m_s3\n    min: 2\n    max: 1\n", "criteria[0]: min (2) > max (1)"),
        ("  - metric: max_jerk_m_s3\n    max: 1\n    marginal: -0.1\n", "criteria[0].marginal: expected a value >= 0"),
        ("  - metric: max_jerk_m_s3\n    max: fast\n", "criteria[0].max: expected a number"),
        (
            "  - metric: max_jerk_m_s3\n    max: 1\n  - metric: max_jerk_m_s3\n    max: 2\n",
            "duplicate id 'max_jerk_m_s3'",
        ),
    ],
)
def test_bad_requirements_are_one_line_errors(tmp_path: Path, body: str, expect: str) -> None:
    p = write(tmp_path, "criteria:\n" + body)
    with pytest.raises(ConfigError) as e:
        load_requirements(p)
    assert str(e.value).startswith(f"{p}: ") and expect in str(e.value) and "\n" not in str(e.value)


def test_pass_marginal_fail_and_margins(tmp_path: Path) -> None:
    p = write(
        tmp_path,
        """
criteria:
  - {id: lo, metric: mean_deceleration_m_s2, min: 0.8, marginal: 0.05}
  - {id: hi, metric: max_jerk_m_s3, max: 0.75, marginal: 0.05}
  - {id: band, metric: bc_setpoint_error_kpa, max_abs: 10, marginal: 2, index: [1, 2, 3]}
""",
    )
    reqs = load_requirements(p)
    r = rec()
    cases = [
        (0.90, 0.74, "pass", 0.10, "marginal", 0.01),
        (0.82, 0.70, "marginal", 0.02, "pass", 0.05),
        (0.79, 0.76, "fail", -0.01, "fail", -0.01),
    ]
    for decel, jerk, s1, m1, s2, m2 in cases:
        vals = [
            mv("mean_deceleration_m_s2", decel),
            mv("max_jerk_m_s3", jerk),
            mv("bc_setpoint_error_kpa", -9.0, 1),
            mv("bc_setpoint_error_kpa", 11.0, 2),
            mv("bc_setpoint_error_kpa", 3.0, 3),
            mv("bc_setpoint_error_kpa", 50.0, 4),
        ]
        out = {v.criterion: v for v in judge(reqs, r, vals)}
        assert (out["lo"].status, out["hi"].status) == (s1, s2)
        assert out["lo"].margin == pytest.approx(m1) and out["hi"].margin == pytest.approx(m2)
        # per-index: one verdict per selected bogie (4 not selected)
        assert {k: (v.status, v.margin) for k, v in out.items() if k.startswith("band")} == {
            "band_1": ("marginal", pytest.approx(1.0)),
            "band_2": ("fail", pytest.approx(-1.0)),
            "band_3": ("pass", pytest.approx(7.0)),
        }


def test_applicability_by_mode_load_case_scenario_and_demand(tmp_path: Path) -> None:
    p = write(
        tmp_path,
        """
criteria:
  - {id: svc, metric: max_jerk_m_s3, max: 1, mode: service}
  - {id: eb, metric: max_jerk_m_s3, max: 1, mode: [Emergency]}
  - {id: crush, metric: max_jerk_m_s3, max: 1, load_case: [aw3]}
  - {id: scen, metric: max_jerk_m_s3, max: 1, scenario: ["synthetic_*"]}
  - {id: full, metric: max_jerk_m_s3, max: 1, min_demand_m_s2: 0.95}
""",
    )
    reqs = load_requirements(p)
    vals = [mv("max_jerk_m_s3", 0.5)]
    ids = lambda r: {v.criterion for v in judge(reqs, r, vals)}  # noqa: E731
    assert ids(rec()) == {"svc", "scen", "full"}
    assert ids(rec(mode="emergency", load_case="AW3")) == {"eb", "crush", "scen", "full"}
    assert ids(rec(a_f=0.5)) == {"svc", "scen"}  # a B3-like step is not full service
    # the runtime records modes like "service, blended": every word of the criterion's mode must be there
    assert ids(rec(mode="service, blended")) == {"svc", "scen", "full"}
    assert ids(rec(mode="model_only")) == {"scen", "full"}


def test_missing_metric_is_skipped_unless_required(tmp_path: Path) -> None:
    p = write(
        tmp_path,
        """
criteria:
  - {id: opt, metric: friction_substitution_time_s, max: 1.5}
  - {id: req, metric: stopping_distance_m, max: 300, required: true}
""",
    )
    out = {
        v.criterion: v
        for v in judge(
            load_requirements(p), rec(), [mv("friction_substitution_time_s", None), mv("stopping_distance_m", None)]
        )
    }
    assert out["opt"].status == "skipped" and "not computed: no data" in out["opt"].message
    assert out["req"].status == "fail"


def test_shipped_default_requirements_load_and_document_every_limit() -> None:
    reqs = load_requirements(DEFAULT_REQUIREMENTS)
    assert reqs.settings.nominal_initial_speed_m_s == pytest.approx(80 / 3.6, abs=1e-3)
    by = {c.id: c for c in reqs.criteria}
    assert by["service_mean_deceleration"].min == 0.8 and by["service_mean_deceleration"].mode == ("service",)
    assert by["emergency_mean_deceleration"].min == 1.2 and by["emergency_mean_deceleration"].mode == ("emergency",)
    assert by["service_jerk"].max == 0.75 and "emergency" not in by["service_jerk"].mode
    assert not any(c.metric == "max_jerk_m_s3" and "emergency" in c.mode for c in reqs.criteria)
    assert {"emergency_bc_build_up", "service_bc_build_up"} <= set(by)
    for c in reqs.criteria:
        assert any(tag in c.source for tag in ("[S", "[M]", "[G]", "[spec]")), c.id


# ---- rail condition (adhesion) -------------------------------------------------------------------------
def rec_on(adhesion: object, mode: str = "service") -> Recording:
    extra = {} if adhesion is None else {"adhesion": adhesion}
    st = Stop(mode=mode, extra_summary=extra)
    return Recording(Signals(st.columns()), st.summary())


@pytest.mark.parametrize(
    "adhesion, expect",
    [
        ("dry", "dry"),
        ("wet", "wet"),
        ("DRY", "dry"),
        (0.30, "dry"),
        (0.16, "dry"),
        (0.159, "low"),
        (0.05, "low"),
        (1, "dry"),
        (None, "dry"),  # not recorded: the scenario default
        ("icy", ""),
        (True, ""),
        (float("nan"), ""),
    ],
)
def test_adhesion_class(adhesion: object, expect: str) -> None:
    assert adhesion_class(adhesion, 0.16) == expect


def test_numeric_adhesion_is_unclassified_without_a_threshold() -> None:
    assert adhesion_class(0.3, None) == "" and adhesion_class("wet", None) == "wet"


def test_criteria_apply_by_rail_condition_and_say_why_not(tmp_path: Path) -> None:
    p = write(
        tmp_path,
        """
settings: {dry_adhesion_min: 0.16}
criteria:
  - {id: perf, metric: mean_deceleration_m_s2, min: 0.8, adhesion: dry}
  - {id: wsp, metric: wsp_max_dump_time_s, max: 7, adhesion: [wet, low]}
  - {id: any, metric: max_jerk_m_s3, max: 1}
""",
    )
    reqs = load_requirements(p)
    vals = [mv("mean_deceleration_m_s2", 0.9), mv("wsp_max_dump_time_s", 1.0), mv("max_jerk_m_s3", 0.5)]
    ids = lambda r: {v.criterion for v in judge(reqs, r, vals)}  # noqa: E731
    assert ids(rec_on("dry")) == ids(rec_on(0.25)) == ids(rec_on(None)) == {"perf", "any"}
    assert ids(rec_on("wet")) == ids(rec_on(0.05)) == {"wsp", "any"}
    assert not_applicable(reqs, rec_on(0.05)) == [("perf", "adhesion class low is not dry")]
    assert not_applicable(reqs, rec_on("dry")) == [("wsp", "adhesion class dry is not wet / low")]


def test_other_not_applicable_reasons_name_the_session_value(tmp_path: Path) -> None:
    p = write(
        tmp_path,
        """
criteria:
  - {id: eb, metric: max_jerk_m_s3, max: 1, mode: emergency}
  - {id: full, metric: max_jerk_m_s3, max: 1, min_demand_m_s2: 0.95}
  - {id: crush, metric: max_jerk_m_s3, max: 1, load_case: AW3}
""",
    )
    why = dict(not_applicable(load_requirements(p), rec(a_f=0.5)))
    assert why == {
        "eb": "mode 'service' is not emergency",
        "full": "commanded deceleration peaks at 0.5 m/s² < 0.95 m/s²",
        "crush": "load case AW2 is not AW3",
    }


@pytest.mark.parametrize(
    "text, expect",
    [
        (
            "criteria:\n  - {metric: max_jerk_m_s3, max: 1, adhesion: dry}\n",
            "criteria[0].adhesion: needs settings.dry_adhesion_min",
        ),
        (
            "settings: {dry_adhesion_min: 0.16}\ncriteria:\n  - {metric: max_jerk_m_s3, max: 1, adhesion: [dry, icy]}\n",
            "criteria[0]: adhesion: expected classes from dry, wet, low, got 'icy'",
        ),
        (
            "settings: {dry_adhesion_min: 1.5}\ncriteria:\n  - {metric: max_jerk_m_s3, max: 1}\n",
            "settings.dry_adhesion_min: expected a value <= 1",
        ),
    ],
)
def test_bad_adhesion_settings_are_one_line_errors(tmp_path: Path, text: str, expect: str) -> None:
    p = write(tmp_path, text)
    with pytest.raises(ConfigError) as e:
        load_requirements(p)
    assert str(e.value).startswith(f"{p}: ") and expect in str(e.value) and "\n" not in str(e.value)


PERFORMANCE = {
    "service_mean_deceleration",
    "emergency_mean_deceleration",
    "service_jerk",
    "emergency_equivalent_response_time",
    "blending_continuity",
    "friction_substitution",
}
WSP = {"wsp_safety_timer", "wsp_activation", "wsp_distance_penalty"}
PNEUMATIC = {
    "emergency_bc_delay",
    "emergency_bc_build_up",
    "service_bc_build_up",
    "bc_setpoint",
    "bc_overshoot",
    "bc_release",
}


def test_shipped_defaults_split_dry_performance_from_low_adhesion_wsp() -> None:
    reqs = load_requirements(DEFAULT_REQUIREMENTS)
    assert reqs.settings.dry_adhesion_min == pytest.approx(0.16)
    by = {c.id: c for c in reqs.criteria}
    assert PERFORMANCE | WSP | PNEUMATIC <= set(by)
    assert all(by[i].adhesion == ("dry",) for i in PERFORMANCE)
    assert all(set(by[i].adhesion) == {"wet", "low"} for i in WSP)
    assert all(by[i].adhesion == () for i in PNEUMATIC)  # BC control is judged on any rail
    assert by["wsp_no_spurious_activation"].adhesion == ("dry",) and by["wsp_no_spurious_activation"].max == 0
    # no limit was relaxed: the figures the requirements were written with
    assert by["service_mean_deceleration"].min == 0.8 and by["emergency_mean_deceleration"].min == 1.2
    assert by["service_jerk"].max == 0.75 and by["bc_setpoint"].max_abs == 15.0 and by["bc_overshoot"].max == 10.0
    # a μ = 0.05 WSP stop is judged on WSP, not on the dry-rail deceleration
    low = {c.id for c in reqs.criteria if applicable(c, rec_on(0.05), reqs.settings.dry_adhesion_min)}
    assert "service_mean_deceleration" not in low and "service_jerk" not in low
    assert {"wsp_safety_timer", "bc_setpoint", "bc_overshoot"} <= low
