"""Report generation on session folders: HTML self-contained, images decode, table = summary.json,
JUnit structure, missing/truncated inputs, comparison page, CLI."""

from __future__ import annotations

import base64
import io
import json
import re
import xml.etree.ElementTree as ET
from html.parser import HTMLParser
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest

from hilbench.cli import main as cli_main
from hilbench.errors import ConfigError
from hilbench.report.build import write_comparison, write_report
from tests.report.synth import Stop, write_session

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


class Cells(HTMLParser):
    """Collects data-metric/data-value cells, img sources, ids and external references."""

    def __init__(self) -> None:
        super().__init__()
        self.values: dict[str, float] = {}
        self.classes: dict[str, str] = {}
        self.imgs: list[str] = []
        self.ids: set[str] = set()
        self.external: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        if "id" in a:
            self.ids.add(str(a["id"]))
        if tag == "img":
            self.imgs.append(str(a.get("src")))
        if tag in ("script", "link", "iframe") or (tag == "img" and not str(a.get("src")).startswith("data:")):
            self.external.append(f"{tag} {a}")
        if "data-metric" in a and "data-value" in a:
            self.values[str(a["data-metric"])] = float(str(a["data-value"]))
            self.classes[str(a["data-metric"])] = str(a.get("class"))


def parse(html_text: str) -> Cells:
    c = Cells()
    c.feed(html_text)
    return c


@pytest.fixture
def passing_stop() -> Stop:
    return Stop(tr=1.6, release_after_stop_s=2.0)  # jerk 1/1.6 = 0.625 ≤ 0.75


def test_report_is_self_contained_images_decode_and_table_matches_summary(tmp_path: Path, passing_stop: Stop) -> None:
    write_session(tmp_path, passing_stop)
    res = write_report(tmp_path)
    text = res.html_path.read_text(encoding="utf-8")
    cells = parse(text)
    assert cells.external == []
    assert "http://" not in text and "https://" not in text
    assert {"verdicts", "metrics", "per-index", "inputs", "overall"} <= cells.ids
    assert len(cells.imgs) >= 6  # motion, BC, V1, e-brake, axle loads, valves
    for src in cells.imgs:
        head, b64 = src.split(",", 1)
        assert head == "data:image/png;base64"
        png = base64.b64decode(b64)
        assert png.startswith(PNG_SIGNATURE)
        img = mpimg.imread(io.BytesIO(png), format="png")
        assert img.ndim == 3 and img.shape[0] > 100 and img.shape[1] > 400
        assert float(np.std(img)) > 0.01  # not a blank canvas
    summary = json.loads((tmp_path / "summary.json").read_text())
    checked = 0
    for key, want in summary.items():
        if key in cells.values:
            # the summary holds closed-form answers; times may differ by one 10 ms sample
            assert cells.values[key] == pytest.approx(want, rel=5e-3, abs=0.0101), key
            assert "mismatch" not in cells.classes[key]
            checked += 1
    assert checked >= 7 + 12  # 7 train-level metrics + delay & build-up of 6 bogies
    assert res.mismatches == frozenset()
    assert res.exit_code == 0 and res.count("fail") == 0
    assert [v.status for v in res.verdicts if v.criterion.startswith("bc_release_")] == ["pass"] * 6


def test_summary_mismatch_is_flagged(tmp_path: Path) -> None:
    stop = Stop(tr=1.6, extra_summary={"stopping_distance_m": 150.0})
    write_session(tmp_path, stop)
    res = write_report(tmp_path)
    assert "stopping_distance_m" in res.mismatches
    assert "mismatch" in parse(res.html_path.read_text()).classes["stopping_distance_m"]


def _check_junit(path: Path, n_verdicts: int) -> ET.Element:
    root = ET.parse(path).getroot()
    assert root.tag == "testsuites"
    suites = root.findall("testsuite")
    assert len(suites) == 1
    ts = suites[0]
    for attr in ("name", "tests", "failures", "errors", "skipped"):
        assert attr in ts.attrib, attr
    cases = ts.findall("testcase")
    assert int(ts.get("tests")) == len(cases) == n_verdicts
    assert int(ts.get("failures")) == sum(1 for c in cases if c.find("failure") is not None)
    assert int(ts.get("skipped")) == sum(1 for c in cases if c.find("skipped") is not None)
    assert int(ts.get("errors")) == 0
    names = [c.get("name") for c in cases]
    assert len(set(names)) == len(names)
    for c in cases:
        assert c.get("classname") and c.get("name")
        assert len([e for e in c if e.tag in ("failure", "skipped", "error")]) <= 1
    for k in ("tests", "failures", "errors", "skipped"):
        assert root.get(k) == ts.get(k)
    return ts


def test_junit_has_one_testcase_per_criterion_and_correct_counts(tmp_path: Path) -> None:
    stop = Stop()  # jerk 1/1.2 = 0.83 > 0.75: one failure
    write_session(tmp_path, stop)
    res = write_report(tmp_path)
    ts = _check_junit(res.junit_path, len(res.verdicts))
    failures = [c.get("name") for c in ts.findall("testcase") if c.find("failure") is not None]
    assert failures == ["service_jerk"]
    skipped = {c.get("name") for c in ts.findall("testcase") if c.find("skipped") is not None}
    assert {"friction_substitution", "blending_continuity", "loop_overruns", "bc_release"} <= skipped
    # 6 bogies × (service build-up, setpoint, overshoot) are separate test cases
    names = {c.get("name") for c in ts.findall("testcase")}
    assert {f"bc_setpoint_{b}" for b in range(1, 7)} <= names
    assert res.exit_code == 1


def test_marginal_passes_in_junit_with_a_note(tmp_path: Path) -> None:
    write_session(tmp_path, Stop(tr=1.36))  # jerk 0.735: inside 0.75 but within the 0.05 band
    res = write_report(tmp_path)
    v = next(v for v in res.verdicts if v.criterion == "service_jerk")
    assert v.status == "marginal" and v.margin == pytest.approx(0.75 - 1 / 1.36, abs=1e-4)
    tc = next(c for c in ET.parse(res.junit_path).getroot().iter("testcase") if c.get("name") == "service_jerk")
    assert tc.find("failure") is None and "MARGINAL" in (tc.findtext("system-out") or "")
    assert res.exit_code == 0


def test_missing_signals_lists_inputs_and_uncomputed_metrics(tmp_path: Path) -> None:
    write_session(tmp_path, Stop())
    (tmp_path / "signals.csv").unlink()
    (tmp_path / "config.resolved.yaml").unlink()
    res = write_report(tmp_path)
    status = {s.name: s.status for s in res.inputs}
    assert status["signals.csv"] == "missing" and status["config.resolved.yaml"] == "missing"
    text = res.html_path.read_text()
    assert "Missing or damaged inputs" in text and "not-computed" in text
    assert all(mv.value is None for mv in res.values if mv.name != "brake_initiation_time_s")
    # required criteria fail when not computable; the others are skipped
    by = {v.criterion: v.status for v in res.verdicts}
    assert by["service_mean_deceleration"] == "fail"
    assert by["service_jerk"] == "skipped"
    _check_junit(res.junit_path, len(res.verdicts))
    assert res.exit_code == 1


def test_truncated_signals_and_summary_are_reported_not_fatal(tmp_path: Path, passing_stop: Stop) -> None:
    write_session(tmp_path, passing_stop)
    csv = tmp_path / "signals.csv"
    raw = csv.read_bytes()
    csv.write_bytes(raw[: len(raw) - 37])  # session killed mid-row
    summ = tmp_path / "summary.json"
    summ.write_text(summ.read_text()[:50])
    res = write_report(tmp_path)
    status = {s.name: (s.status, s.detail) for s in res.inputs}
    assert status["signals.csv"][0] == "truncated" and "last row" in status["signals.csv"][1]
    assert status["summary.json"][0] == "truncated"
    got = {mv.name: mv.value for mv in res.values}
    assert got["stopping_distance_m"] == pytest.approx(passing_stop.stopping_distance, abs=1e-3)
    # without summary.json the mode is unknown: mode-specific criteria do not apply
    assert not any(v.criterion.startswith("service_") for v in res.verdicts)


def test_garbage_files_do_not_crash(tmp_path: Path) -> None:
    (tmp_path / "signals.csv").write_text("speed,x\n1,2\n")
    (tmp_path / "summary.json").write_text("[1, 2]")
    (tmp_path / "timing.json").write_text('{"overruns": "many"}')
    res = write_report(tmp_path)
    status = {s.name: s.status for s in res.inputs}
    assert status["signals.csv"] == "invalid" and status["summary.json"] == "invalid"
    assert res.html_path.is_file() and res.junit_path.is_file()


def test_missing_folder_is_one_line_error(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"session folder not found$"):
        write_report(tmp_path / "nope")


def test_timing_evidence_with_dbc_cycle_times(tmp_path: Path) -> None:
    dbc = tmp_path / "bench.dbc"
    dbc.write_text(
        'VERSION ""\n\nNS_ :\n\nBS_:\n\nBU_: BCU1 MODEL\n\n'
        'BO_ 256 BcuStatus: 8 BCU1\n SG_ Pressure : 0|16@1+ (0.1,0) [0|1000] "kPa" MODEL\n\n'
        'BO_ 512 TrainCmd: 8 MODEL\n SG_ Demand : 0|16@1+ (0.001,0) [0|2] "m/s2" BCU1\n\n'
        'BA_DEF_ BO_ "GenMsgCycleTime" INT 0 10000;\nBA_DEF_DEF_ "GenMsgCycleTime" 0;\n'
        'BA_ "GenMsgCycleTime" BO_ 256 10;\nBA_ "GenMsgCycleTime" BO_ 512 20;\n'
    )
    timing = {
        "period_s": 0.001,
        "cycles": 30000,
        "overruns": 2,
        "lateness_s": {"p50": 2e-5, "p99": 3e-4, "max": 1.2e-3},
        "lateness_histogram": {"edges_s": [0, 1e-4, 2e-4, 5e-4, 2e-3], "counts": [25000, 4000, 990, 10]},
        "messages": {
            "BcuStatus": {"count": 3000, "mean_s": 0.0103, "min_s": 0.008, "max_s": 0.013},
            "TrainCmd": {"count": 1500, "mean_s": 0.0200, "dbc_cycle_s": 0.02},
        },
    }
    write_session(tmp_path, Stop(tr=1.6), timing=timing)
    res = write_report(tmp_path, dbc=dbc)
    got = {mv.name: mv.value for mv in res.values}
    assert got["loop_overruns"] == 2
    assert got["loop_lateness_p99_s"] == pytest.approx(3e-4)
    assert got["cycle_time_max_deviation_pct"] == pytest.approx(3.0, abs=1e-9)  # 10.3 ms vs 10 ms from the DBC
    by = {v.criterion: v.status for v in res.verdicts}
    assert by["loop_overruns"] == "fail" and by["cycle_time"] == "pass"
    cells = parse(res.html_path.read_text())
    assert "cycle-times" in cells.ids
    assert len(cells.imgs) == 8  # stop, distance, BC, V1, e-brake, axle loads, valves + lateness histogram


def test_comparison_page_overlays_sessions(tmp_path: Path) -> None:
    dirs = []
    for k, v0 in enumerate((16.0, 20.0, 24.0)):
        d = tmp_path / f"v{k}"
        write_session(d, Stop(v0=v0, tr=1.6, scenario=f"study_v{v0:g}"))
        dirs.append(d)
    out = write_comparison(dirs, tmp_path / "compare.html")
    text = out.read_text()
    cells = Cells()
    cells.feed(text)
    assert cells.external == [] and len(cells.imgs) == 2
    for src in cells.imgs:
        assert base64.b64decode(src.split(",", 1)[1]).startswith(PNG_SIGNATURE)
    assert len(re.findall(r"<th>v\d \(service, AW2\)</th>", text)) == 3  # one column per session
    # each session's stopping distance is in the table (closed form)
    vals = re.findall(r'data-metric="stopping_distance_m" data-value="([^"]+)"', text)
    want = [Stop(v0=v, tr=1.6).stopping_distance for v in (16.0, 20.0, 24.0)]
    assert [float(x) for x in vals] == pytest.approx(want, abs=1e-3)


# ---- CLI -----------------------------------------------------------------------------------------
@pytest.fixture
def cli(monkeypatch: pytest.MonkeyPatch):  # type: ignore[no-untyped-def]
    monkeypatch.setattr(cli_main, "VERBS", ("report",))  # only this verb: independent of the others
    return cli_main.main


def test_cli_report_exit_codes_and_output(tmp_path: Path, cli, capsys: pytest.CaptureFixture[str]) -> None:  # type: ignore[no-untyped-def]
    good, bad = tmp_path / "good", tmp_path / "bad"
    write_session(good, Stop(tr=1.6))
    write_session(bad, Stop())
    assert cli(["report", str(good)]) == 0
    out = capsys.readouterr().out
    assert out.strip().endswith("verdicts.xml") and "0 fail" in out
    assert cli(["report", str(bad), "--compare", str(good)]) == 1
    out = capsys.readouterr().out
    assert "FAIL     service_jerk: measured 0.8333 m/s³, limit ≤ 0.75 m/s³" in out
    assert (bad / "compare.html").is_file()


def test_cli_golden_errors(tmp_path: Path, cli, capsys: pytest.CaptureFixture[str]) -> None:  # type: ignore[no-untyped-def]
    assert cli(["report", str(tmp_path / "absent")]) == 2
    assert capsys.readouterr().err == f"hilbench: error: {tmp_path / 'absent'}: session folder not found\n"
    write_session(tmp_path / "s", Stop())
    req = tmp_path / "req.yaml"
    req.write_text("criteria:\n  - metric: stoping_distance_m\n    max: 200\n")
    assert cli(["report", str(tmp_path / "s"), "--requirements", str(req)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(
        f"hilbench: error: {req}: criteria[0].metric: unknown metric 'stoping_distance_m' "
        "(known: bc_build_up_time_s, bc_delay_time_s, "
    )
    assert err.count("\n") == 1 and "stopping_distance_m" in err


def test_timing_json_as_written_by_hilbench_run(tmp_path: Path) -> None:
    # the runtime's form: lateness in µs, per-message statistics in ms, no histogram
    timing = {
        "clock": "monotonic (real time)",
        "period_s": 0.01,
        "cycles": 2000,
        "overruns": 0,
        "lateness_us": {"p50": 80.0, "p90": 150.0, "p99": 900.0, "p99.9": 2500.0, "max": 4100.0, "mean": 95.0},
        "message_cycle_times": {
            "BCU1_Status": {
                "frames": 2000,
                "dbc_cycle_ms": 10.0,
                "mean_ms": 10.5,
                "min_ms": 9.1,
                "max_ms": 14.0,
                "violations": 3,
            }
        },
    }
    write_session(tmp_path, Stop(tr=1.6), timing=timing)
    res = write_report(tmp_path)
    got = {mv.name: mv.value for mv in res.values}
    assert got["loop_lateness_p99_s"] == pytest.approx(900e-6)
    assert got["loop_lateness_max_s"] == pytest.approx(4.1e-3)
    assert got["cycle_time_max_deviation_pct"] == pytest.approx(5.0)
    by = {v.criterion: v.status for v in res.verdicts}
    assert by["loop_overruns"] == "pass" and by["cycle_time"] == "pass"  # 5 % vs ≤ 10 % (band 2 %)
    text = res.html_path.read_text()
    assert "Loop lateness percentiles" in text and len(parse(text).imgs) == 8
    assert re.search(r"<td>BCU1_Status</td><td class=num>2000</td><td class=num>10.5</td>.*?<td class=num>3</td>", text)


class Rows(HTMLParser):
    """Text of the rows of every table, by table id (header table: no id → "")."""

    def __init__(self) -> None:
        super().__init__()
        self.tables: dict[str, list[list[str]]] = {}
        self._stack: list[str] = []
        self._cell: list[str] | None = None

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        if tag == "table":
            self._stack.append(str(dict(attrs).get("id") or ""))
            self.tables.setdefault(self._stack[-1], [])
        elif tag == "tr" and self._stack:
            self.tables[self._stack[-1]].append([])
        elif tag in ("td", "th") and self._stack:
            self._cell = []

    def handle_endtag(self, tag: str) -> None:
        if tag == "table" and self._stack:
            self._stack.pop()
        elif tag in ("td", "th") and self._cell is not None and self._stack:
            self.tables[self._stack[-1]][-1].append("".join(self._cell).strip())
            self._cell = None

    def handle_data(self, data: str) -> None:
        if self._cell is not None:
            self._cell.append(data)


def rows_of(path: Path) -> dict[str, list[list[str]]]:
    r = Rows()
    r.feed(path.read_text(encoding="utf-8"))
    return r.tables


def test_header_shows_mode_load_case_adhesion_v0_and_config_hash(tmp_path: Path) -> None:
    stop = Stop(tr=1.6, v0=16.0, mode="service, blended", load_case="AW3", extra_summary={"adhesion": 0.05})
    write_session(tmp_path, stop)
    res = write_report(tmp_path)
    header = {r[0]: r[1] for r in rows_of(res.html_path)["provenance"] if len(r) == 2}
    assert header["brake mode"] == "service, blended" and header["load case"] == "AW3"
    assert header["initial speed v0"] == "16.000 m/s (57.6 km/h)"
    assert header["config hash"] == "sha256:" + "ab" * 32
    assert header["adhesion"] == "μ = 0.05 → class low"
    # a low-adhesion stop: the dry-rail deceleration criterion is listed as not applicable, with why
    na = {r[0]: r[1] for r in rows_of(res.html_path)["not-applicable"][1:]}
    assert na["service_mean_deceleration"] == "adhesion class low is not dry"
    assert "service_mean_deceleration" not in {v.criterion for v in res.verdicts}


def test_skipped_verdicts_show_their_reason_in_the_table(tmp_path: Path, passing_stop: Stop) -> None:
    write_session(tmp_path, passing_stop)
    res = write_report(tmp_path)
    rows = {r[0]: r for r in rows_of(res.html_path)["verdicts"][1:]}
    # the synthetic stop has no electric brake: substitution is skipped, and the row says why
    assert rows["friction_substitution"][-2] == "skipped"
    assert "no electric-force step" in rows["friction_substitution"][3]


def test_cli_folder_without_session_files_and_missing_dbc(
    tmp_path: Path, cli, capsys: pytest.CaptureFixture[str]
) -> None:  # type: ignore[no-untyped-def]
    """Defect (issue 11.9): both wrote a report with exit code 0."""
    (tmp_path / "empty").mkdir()
    assert cli(["report", str(tmp_path / "empty")]) == 2
    assert capsys.readouterr().err == (
        f"hilbench: error: {tmp_path / 'empty'}: expected a session folder (with "
        "signals.csv or summary.json), found neither\n"
    )
    assert not (tmp_path / "empty" / "report.html").exists()
    write_session(tmp_path / "s", Stop(tr=1.6))
    assert cli(["report", str(tmp_path / "s"), "--dbc", str(tmp_path / "missing.dbc")]) == 2
    assert capsys.readouterr().err == f"hilbench: error: {tmp_path / 'missing.dbc'}: DBC file not found\n"


def test_provenance_has_one_session_row_and_the_banner_verdict(tmp_path: Path) -> None:
    """issue 11: two 'session' rows (folder and summary.json's lockstep) and a 'verdict: pass' row
    under a FAIL banner."""
    write_session(tmp_path, Stop(extra_summary={"session": "lockstep", "verdict": "pass"}))  # jerk fails
    res = write_report(tmp_path)
    rows = [r for r in rows_of(res.html_path)["provenance"] if len(r) == 2]
    assert [k for k, _ in rows].count("session") == 1
    header = dict(rows)
    assert header["session"].endswith("(lockstep)")
    banner = res.html_path.read_text().split('id="overall">', 1)[1].split("<", 1)[0]
    assert banner.startswith("FAIL") and header["verdict"].startswith(banner)
    assert header["supervision verdict (summary.json)"] == "pass"


def test_numbers_that_look_wrong_are_explained(tmp_path: Path) -> None:
    """issue 11: corrected_stopping_distance_m (scaled to v_nom) and lock-step lateness 0 carry a note."""
    write_session(tmp_path, Stop(tr=1.6, extra_summary={"session": "lockstep"}))
    res = write_report(tmp_path)
    notes = res.html_path.read_text().split('id="notes"', 1)[1].split("</div>", 1)[0]
    corr = next(mv.value for mv in res.values if mv.name == "corrected_stopping_distance_m")
    assert corr is not None and f"corrected_stopping_distance_m = {corr:.1f} m" in notes
    assert "not a measured distance" in notes and "0 by construction" in notes
