"""Golden tests of ``hilbench check/run/emulate`` bad input: one line, exit code ≠ 0, before any loop."""

from __future__ import annotations

import re

import pytest

import hilbench.cli.main as cli
from hilbench.paths import DEFAULT_CONFIG, DEFAULT_DBC, SCENARIO_DIR
from hilbench.transport import bus as tbus


@pytest.fixture(autouse=True)
def only_my_verbs(monkeypatch):
    monkeypatch.setattr(cli, "VERBS", ("check", "run", "emulate"))


def config(tmp_path, bus_yaml):
    p = tmp_path / "cfg.yaml"
    p.write_text(f"extends: {DEFAULT_CONFIG}\nbus:\n{bus_yaml}")
    return p


NO_REFSPEED = re.sub(r" SG_ RefSpeed : .*\n", "", DEFAULT_DBC.read_text(), count=1)

# name: (bus section, files {name: text}, verb args, exit code, expected stderr line with {tmp}, {cfg})
GOLDEN = {
    "unknown_node": (
        "  nodes: {BCU1: emulated, BCU7: external}\n",
        {},
        ["check"],
        2,
        "{cfg}: bus: nodes: unknown node 'BCU7' (expected BCU1..BCU6)",
    ),
    "bad_role": (
        "  nodes: {BCU2: simulated}\n",
        {},
        ["check"],
        2,
        "{cfg}: bus.nodes.BCU2: expected one of 'emulated', 'external', got 'simulated'",
    ),
    "unknown_message": (
        "  command_source: bus\n  command_message: DRV_Nope\n",
        {},
        ["check"],
        2,
        "{cfg}: bus.command_message: unknown message 'DRV_Nope' (not in hilbench.dbc)",
    ),
    "unknown_signal": (
        "  command_source: bus\n  command_demand_signal: Decel\n",
        {},
        ["check"],
        2,
        "{cfg}: bus.command_demand_signal: message DRV_BrakeCtrl has no signal 'Decel' (it has: Mode, BrakeDemand)",
    ),
    "dbc_lacks_signal": (
        "  dbc: nodbc.dbc\n",
        {"nodbc.dbc": NO_REFSPEED},
        ["check"],
        2,
        "{tmp}/nodbc.dbc: DBC lacks signal RefSpeed in message PC_AxleSpeed_B1",
    ),
    "dbc_missing": (
        "  dbc: gone.dbc\n",
        {},
        ["check"],
        2,
        "{tmp}/gone.dbc: cannot read DBC (No such file or directory)",
    ),
    "cycle_mismatch": (
        "  cycle_s: 0.02\n",
        {},
        ["check"],
        2,
        "{cfg}: bus.cycle_s: expected the controller cycle control.cycle_s = 0.01 s, got 0.02",
    ),
    # issue 12 item 11: bus.interface is checked against the interfaces a bench uses (was exit 3 at open)
    "unknown_interface": (
        "  interface: nosuchbackend\n",
        {},
        ["run", "--out", "{tmp}/out"],
        2,
        "{cfg}: bus: interface: expected a bench CAN interface ("
        "canalystii, cantact, etas, gs_usb, iscan, ixxat, kvaser, neovi, nican, nixnet, pcan, robotell, seeedstudio, serial, slcan, socketcan, socketcan_ctypes, socketcan_native, systec, usb2can, vector, virtual), got 'nosuchbackend'",
    ),
}


@pytest.mark.parametrize("name", sorted(GOLDEN))
def test_golden_error(name, tmp_path, capsys):
    bus_yaml, files, args, code, line = GOLDEN[name]
    for fname, text in files.items():
        (tmp_path / fname).write_text(text)
    cfg = config(tmp_path, bus_yaml)
    argv = [a.format(tmp=tmp_path) for a in args]
    argv = [argv[0], str(cfg), *argv[1:]]
    assert cli.main(argv) == code
    err = capsys.readouterr().err
    assert err == f"hilbench: error: {line.format(tmp=tmp_path, cfg=cfg)}\n"
    assert not (tmp_path / "out").exists()  # nothing started, nothing written


def test_channel_that_cannot_be_opened(tmp_path, capsys):
    cfg = config(tmp_path, "  interface: socketcan\n  channel: nosuchcan9\n")
    assert cli.main(["run", str(cfg), "--out", str(tmp_path / "out")]) == 3
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1
    # here AF_CAN is missing (errno 97); on a kernel with CAN the device is missing (errno 19)
    assert re.fullmatch(
        r"hilbench: error: cannot open CAN channel 'nosuchcan9' with interface 'socketcan': "
        r"\[Errno (97|19)\] .+",
        err[0],
    ), err
    assert not (tmp_path / "out" / "trace.log").exists()


def test_emulate_with_a_bad_channel(tmp_path, capsys):
    cfg = config(tmp_path, "  interface: socketcan\n  channel: nosuchcan9\n")
    assert cli.main(["emulate", "--config", str(cfg), "--bcu", "2"]) == 3
    assert capsys.readouterr().err.startswith("hilbench: error: cannot open CAN channel 'nosuchcan9'")


def test_scenario_without_a_driver_command(tmp_path, capsys):
    s = SCENARIO_DIR / "axle_load_80kmh.yaml"
    assert cli.main(["run", "--scenario", str(s), "--out", str(tmp_path / "out")]) == 2
    assert capsys.readouterr().err == (
        f"hilbench: error: {s}: brake.kind: hilbench run needs a closed-loop driver "
        "command (kind: driver_demand), got 'constant_deceleration'\n"
    )


def test_bitrate_mismatch(monkeypatch):
    ip_json = (
        '[{"ifname":"can0","linkinfo":{"info_kind":"can","info_data":{"bittiming":{"bitrate":250000,'
        '"sample_point":"0.875"}}}}]'
    )

    class Done:
        returncode, stdout = 0, ip_json

    monkeypatch.setattr(tbus.shutil, "which", lambda name: "/sbin/ip")
    monkeypatch.setattr(tbus.subprocess, "run", lambda *a, **k: Done())
    with pytest.raises(tbus.TransportError) as e:
        tbus.check_socketcan_bitrate("can0", 500_000)
    assert str(e.value) == (
        "can0: bitrate mismatch: the device runs at 250000 bit/s, bus.bitrate is 500000 "
        "(set it with: ip link set can0 down; ip link set can0 type can bitrate 500000; "
        "ip link set can0 up)"
    )
    assert tbus.socketcan_bitrate('[{"ifname":"vcan0","linkinfo":{"info_kind":"vcan"}}]') is None
    tbus.check_socketcan_bitrate("can0", 250_000)  # matching: no error


def test_check_prints_the_bus_load(capsys):
    assert cli.main(["check"]) == 0
    out = capsys.readouterr().out
    assert f"{DEFAULT_CONFIG}: OK" in out
    m = re.search(r"bus load, session frame set: ([\d.]+) % worst case", out)
    assert m and float(m.group(1)) <= 50.0


def test_emulate_refuses_the_virtual_bus(capsys):
    """Defect (issue 11.7): a standalone emulator on the in-process virtual bus waited forever
    (no PC frame can reach it, so --max-cycles never counted)."""
    assert cli.main(["emulate", "--max-cycles", "10"]) == 2
    assert capsys.readouterr().err == (
        f"hilbench: error: {DEFAULT_CONFIG}: bus.interface: hilbench emulate needs a bus other processes share "
        "(socketcan), got 'virtual' (in-process only: hilbench run emulates the BCUs itself)\n"
    )


@pytest.mark.parametrize("verb", ["run", "sim"])
def test_bad_requirements_refused_before_any_session(verb, tmp_path, capsys, monkeypatch):
    """Defect (issue 11.6): the requirements file was read only after the session."""
    monkeypatch.setattr(cli, "VERBS", ("run", "sim"))
    out = tmp_path / "out"
    args = ["run", "--no-live"] if verb == "run" else ["sim", str(SCENARIO_DIR / "ep_compound_45kmh.yaml")]
    assert cli.main([*args, "--out", str(out), "--requirements", str(tmp_path / "nope.yaml")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(tmp_path / "nope.yaml") in err
    assert not out.exists()


def test_operator_stop_is_a_normal_end_with_its_own_exit_code(tmp_path, capsys, monkeypatch):
    """Defect (issue 11.2): 'q' ended in KeyError: 'operator', exit 1, no report, complete: false."""
    import json

    from hilbench.cli.run import EXIT_OPERATOR_STOP
    from hilbench.runtime import session as rs

    step = rs.Session._step

    def step_then_q(self, k, deadline_ns):
        if k == 150:
            self.flag.request(rs.OPERATOR_STOP)  # what the live view's key q does
        return step(self, k, deadline_ns)

    monkeypatch.setattr(rs.Session, "_step", step_then_q)
    out = tmp_path / "out"
    assert cli.main(["run", "--no-live", "--out", str(out)]) == EXIT_OPERATOR_STOP == 5
    printed = capsys.readouterr().out
    assert "stopped by the operator at t = 1.5" in printed
    s = json.loads((out / "summary.json").read_text())
    assert s["complete"] is True and s["interrupted"] == "operator" and s["verdict"] == "pass"
    assert (out / "report.html").is_file() and (out / "verdicts.xml").is_file()
    assert "STOPPED BY THE OPERATOR" in (out / "report.html").read_text()


def test_help_never_breaks_a_path(capsys, monkeypatch):
    """issue 11.11: `run --help` wrapped paths mid-word."""
    import os

    monkeypatch.setenv("COLUMNS", "60")
    with pytest.raises(SystemExit):
        cli.main(["run", "--help"])
    text = capsys.readouterr().out
    words = set(text.split())
    for piece in ("configs/default.yaml", "scenarios/ep_compound_45kmh.yaml)", "runs/<scenario"):
        assert any(piece in w for w in words), piece
    assert os.sep + "\n" not in text


def test_run_and_sim_name_the_brake_mode_alike():
    """issue 11.11: sim said 'service, blended', run 'service, ep_compound' for the same scenario."""
    from hilbench.runtime.bench import load_bench
    from hilbench.runtime.command import run_spec
    from hilbench.sim.closed_loop import ClosedLoopRun
    from hilbench.sim.scenario import load_scenario

    expected = {
        "ep_compound_45kmh": "service, blended",
        "pure_air_43kmh": "service, pure air",
        "emergency_80kmh": "emergency, pure air",
    }
    for name, mode in expected.items():
        sc = load_scenario(SCENARIO_DIR / f"{name}.yaml")
        bench = load_bench(sc.config_path)
        assert run_spec(sc, bench.control).mode == mode
        assert ClosedLoopRun(sc).recording().meta["mode"] == mode
