"""``hilbench valve-test``: complete outputs, and one-line errors (golden)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from hilbench.cli import main as cli
from hilbench.paths import DEFAULT_CONFIG


@pytest.fixture
def only_valve_test(monkeypatch: pytest.MonkeyPatch) -> None:
    """Parse with this verb alone (the other verbs are not under test here)."""
    assert "valve_test" in cli.VERBS
    monkeypatch.setattr(cli, "VERBS", ("valve_test",))


def scenario(tmp_path: Path, extra: str = "") -> Path:
    f = tmp_path / "short_pwm.yaml"
    f.write_text(
        f"name: short_pwm\nconfig: {DEFAULT_CONFIG}\nperiod_s: 1.6\non_time_s: 0.4\nmax_duration_s: 5.0\n{extra}"
    )
    return f


def test_writes_signals_summary_and_plot(
    tmp_path: Path, only_valve_test: None, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    assert cli.main(["valve-test", str(scenario(tmp_path)), "--out", str(out)]) == 0
    assert "short_pwm: 3 pulses" in capsys.readouterr().out
    with (out / "signals.csv").open() as f:
        rows = list(csv.DictReader(f))
    for name in (
        "time_s",
        "output_chamber_pressure_kpa_1",
        "bc_pressure_kpa_1",
        "inlet_valve_1",
        "exhaust_valve_1",
        "output_chamber_temperature_k_1",
        "bc_temperature_k_1",
    ):
        assert name in rows[0]
    t = [float(r["time_s"]) for r in rows]
    assert t[0] == 0.0 and t[-1] == pytest.approx(5.0) and t[1] - t[0] == pytest.approx(0.01)
    assert {r["inlet_valve_1"] for r in rows} == {"0", "1"}
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scenario"] == "short_pwm" and len(summary["config_hash"]) == 64
    assert summary["n_pulses"] == 3  # pulses at 0.1, 1.7, 3.3 s complete within 5 s
    for key in ("v2_step_kpa", "hold_decay_kpa", "v1_jump_kpa", "v1_rise_time_s"):
        assert all(key in q for q in summary["pulses"])
    assert "time_to_90pct_supply_s" in summary
    assert (out / "valve_test.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "ep_brake:" in (out / "config.resolved.yaml").read_text()


@pytest.mark.parametrize(
    "extra, message",
    [
        (
            "perod_s: 2.0\n",
            "short_pwm.yaml: perod_s: unknown key (expected one of: name, config, period_s, "
            "on_time_s, first_pulse_s, stop_fraction_of_supply, max_duration_s, step_s, "
            "sample_period_s, bogies)",
        ),
        ("step_s: 0.0015\n", "short_pwm.yaml: period_s: expected a multiple of step_s 0.0015, got 1.6"),
    ],
)
def test_bad_scenario_is_one_line_error(
    tmp_path: Path, only_valve_test: None, capsys: pytest.CaptureFixture[str], extra: str, message: str
) -> None:
    rc = cli.main(["valve-test", str(scenario(tmp_path, extra)), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 2
    assert err == f"hilbench: error: {tmp_path / message}\n"


def test_train_scenario_is_the_wrong_kind(
    tmp_path: Path, only_valve_test: None, capsys: pytest.CaptureFixture[str]
) -> None:
    """Defect (issue 11.9): a driver scenario gave 'initial_speed_kmh: unknown key'."""
    from hilbench.paths import SCENARIO_DIR

    s = SCENARIO_DIR / "ep_compound_45kmh.yaml"
    assert cli.main(["valve-test", str(s), "--out", str(tmp_path / "o")]) == 2
    assert capsys.readouterr().err == (
        f"hilbench: error: {s}: expected a valve-test scenario (period_s, on_time_s, max_duration_s; e.g. "
        "scenarios/pwm_valve_test.yaml), got a train scenario (brake.kind driver_demand) for hilbench sim/run\n"
    )
    assert not (tmp_path / "o").exists()
