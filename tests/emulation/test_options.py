"""Bench options over CAN: controller-only BCU, PWM valve test, brake command from a driver node."""

from __future__ import annotations

from dataclasses import replace

import can
import numpy as np
import pytest

from hilbench.protocol import layout as lay
from hilbench.protocol.codec import TxFrame
from hilbench.runtime.session import RunSpec, Session
from hilbench.units import P_ATM_PA


def with_bus(bench, **changes):
    """``bench`` with changed ``bus`` settings (and the message layout that follows from them)."""
    cfg = replace(bench.setup.config, **changes)
    layout = replace(
        bench.layout,
        controller_only=tuple(int(n[3]) for n in cfg.controller_only),
        command_message=cfg.command_message if cfg.command_source == "bus" else None,
    )
    lay.check_bench(bench.dbc, layout)
    return replace(bench, setup=replace(bench.setup, config=cfg), layout=layout)


def pure_air_service(t):
    """Service brake 1.0 m/s² from 0.2 s in pure air, so motor bogie 2 fills its cylinder too (in a
    blended stop it stays released at speed while the electric brake carries its demand)."""
    return (1.0, 1.0, 0.0) if t >= 0.2 - 1e-9 else (0.0, 0.0, 0.0)


def test_controller_only_bcu_gets_its_pressures_from_the_pc(bench, short_spec, tmp_path):
    spec = replace(short_spec(time_limit_s=3.0), command=pure_air_service)
    ref = Session(bench, spec, lockstep=True, out_dir=tmp_path / "ref")
    ref.run()
    co = with_bus(bench, controller_only=("BCU2",))
    s = Session(co, spec, lockstep=True, out_dir=tmp_path / "co")
    summary = s.run()
    assert summary["verdict"] == "pass"
    assert s.emulators["BCU2"].controller_only and not s.emulators["BCU1"].controller_only
    frames = summary["bus"]["emulator_frames"]["bcus"]["BCU2"]["messages"]["PC_SimPressure_B2"]
    assert frames["usable"] == s.cycles
    names, data = s.samples.columns()
    names_r, data_r = ref.samples.columns()
    bc = data[:, names.index("bc_pressure_kpa_2")]
    bc_ref = data_r[:, names_r.index("bc_pressure_kpa_2")]
    # the same EP model, run by the PC one cycle behind the valve decisions: same pressure course
    assert bc.max() > 100.0
    assert np.max(np.abs(bc - bc_ref)) < 0.1 * bc_ref.max()
    # BCU2's status echoes the simulated pressure the PC sent it (within the 0.25 kPa resolution)
    assert s.pc.status[1, 1] == pytest.approx((s.pc.bc_now[1] - P_ATM_PA) / 1e3, abs=0.5)


def test_pwm_valve_test_over_can(bench, tmp_path):
    period, on = 1.6, 0.4
    spec = RunSpec(
        name="pwm",
        initial_speed_m_s=0.0,
        brake_initiation_time_s=0.2,
        time_limit_s=3.4,
        stop_at_standstill=False,
        command=lambda t: (3.0, 0.0, 0.0) if t >= 0.2 else (0.0, 0.0, 0.0),
        valve_test=((period, on, 1.0),) * 6,
    )
    s = Session(replace(bench, layout=replace(bench.layout, valve_test=True)), spec, lockstep=True, out_dir=tmp_path)
    summary = s.run()
    assert summary["verdict"] == "pass"
    names, data = s.samples.columns()
    t = data[:, names.index("time_s")]
    for b in range(1, 7):
        inlet = data[:, names.index(f"inlet_valve_{b}")]
        bc = data[:, names.index(f"bc_pressure_kpa_{b}")]
        on_s = inlet.sum() * 0.01
        assert on_s == pytest.approx(2 * on, abs=0.03)  # two pulses of 0.4 s within 3.4 s
        after1 = bc[np.searchsorted(t, 0.2 + period - 0.05)]
        after2 = bc[np.searchsorted(t, 0.2 + 2 * period - 0.05)]
        assert 30.0 < after1 < after2  # staircase: each pulse adds pressure, held in between
        assert data[:, names.index(f"exhaust_valve_{b}")].max() == 0.0


def test_brake_command_from_a_driver_node(bench, tmp_path):
    drv_bench = with_bus(bench, command_source="bus")
    drv = can.Bus(interface="virtual", channel=bench.bus.channel, ignore_config=True)
    tx = TxFrame(bench.dbc, "DRV_BrakeCtrl")

    def plan(k, emulators):
        if k < 150:  # the driver's controller: release, then service 0.9 m/s² from cycle 30; then it dies
            drv.send(
                can.Message(
                    arbitration_id=tx.frame_id,
                    data=tx.encode((1.0, 0.9) if k >= 30 else (0.0, 0.0)),
                    is_extended_id=False,
                )
            )

    spec = RunSpec(
        name="driver",
        initial_speed_m_s=10.0,
        time_limit_s=3.0,
        brake_initiation_time_s=99.0,
        command=lambda t: (0.0, 0.0, 1.0),
    )
    try:
        s = Session(drv_bench, spec, lockstep=True, out_dir=tmp_path, fault_plan=plan)
        summary = s.run()
    finally:
        drv.shutdown()
    names, data = s.samples.columns()
    demand = data[:, names.index("brake_demand_m_s2")]
    assert demand[20] == 0.0 and demand[100] == pytest.approx(0.9)
    assert summary["brake_initiation_time_s"] == pytest.approx(0.31, abs=0.011)  # first service command
    (alarm,) = summary["supervision"]["alarms"]
    assert (alarm["node"], alarm["message"], alarm["reason"]) == ("DRV", "DRV_BrakeCtrl", "timeout")
    assert alarm["cycle"] <= 149 + 3 and summary["supervision"]["safe_state_applied"]
