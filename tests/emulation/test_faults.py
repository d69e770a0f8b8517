"""Faults of one BCU: each detected within 3 cycles, alarm names BCU/message/reason, safe state applied."""

from __future__ import annotations

import can
import pytest

from hilbench.runtime.session import Session

ONSET = 40


def s_max_delta():
    from hilbench.transport.config import BusConfig

    return BusConfig().e2e_max_delta_counter  # fault starts with the frames of this cycle


CYCLE_S = 0.01


def faults(kind):
    def plan(k, emulators):
        b = emulators["BCU3"]
        if k != ONSET:
            return
        if kind == "silence":
            b.silence()
        elif kind == "delay":
            b.delay(2)
        elif kind == "skip":  # beyond bus.e2e_max_delta_counter (a jump up to it is lost frames)
            b.disturb("BCU3_Status", kind, gap=s_max_delta())
        else:
            b.disturb("BCU3_Status", kind)

    return plan


@pytest.mark.parametrize(
    "kind,reason",
    [
        ("silence", "timeout"),
        ("freeze", "counter frozen"),
        ("skip", "counter skipped"),
        ("corrupt_crc", "CRC error"),
        ("delay", "delayed (echoes cycle 40, expected 42)"),
    ],
)
def test_fault_detected_within_three_cycles_and_safe_state(bench, short_spec, tmp_path, kind, reason):
    s = Session(bench, short_spec(), lockstep=True, out_dir=tmp_path, fault_plan=faults(kind))
    summary = s.run()
    sup = summary["supervision"]
    assert len(sup["alarms"]) == 1
    a = sup["alarms"][0]
    assert (a["node"], a["message"], a["reason"]) == ("BCU3", "BCU3_Status", reason)
    # the last good status is that of cycle ONSET-1 (sent during cycle ONSET-1, at t = (ONSET-1)·cycle)
    assert a["last_valid_t_s"] == pytest.approx((ONSET - 1) * CYCLE_S)
    assert a["t_s"] - a["last_valid_t_s"] <= 3 * CYCLE_S + 1e-9
    assert sup["safe_state_applied"] and sup["safe_state_time_s"] == pytest.approx(a["t_s"])
    assert summary["verdict"].startswith("fault: BCU3: BCU3_Status:") and "safe state emergency" in summary["verdict"]
    # frames with a bad CRC/counter/echo never became data: BCU3's status values froze at the last good one
    rx = s.pc.rx_status[2]
    assert rx.usable == ONSET
    # safe state on the bus: every PC_TrainCmd after the alarm commands emergency, before it service
    with can.LogReader(tmp_path / "trace.log") as reader:
        cmds = [s.bench.dbc.cantools_message("PC_TrainCmd").decode(m.data) for m in reader if m.arbitration_id == 0x100]
    alarm_cycle = a["cycle"]
    assert all(c["Mode"] == "Emergency" for c in cmds[alarm_cycle + 1 :])
    assert all(c["Mode"] == "Service" for c in cmds[21 : alarm_cycle + 1])
    # the remaining BCUs saw it: pure-air emergency raises their BC targets above the blended service level
    names, data = s.samples.columns()
    for b in (1, 2, 4, 5, 6):
        target = data[:, names.index(f"bc_target_kpa_{b}")]
        assert target[-1] > target[alarm_cycle] + 20.0, b
    assert summary["bus"]["frames"]["messages"]["BCU1_Status"]["usable"] == len(cmds)


def test_safe_state_none_only_records(bench, short_spec, tmp_path):
    from dataclasses import replace

    cfg = replace(bench.setup.config, safe_state="none")
    quiet = replace(bench, setup=replace(bench.setup, config=cfg))
    summary = Session(quiet, short_spec(), lockstep=True, out_dir=tmp_path, fault_plan=faults("silence")).run()
    assert summary["supervision"]["alarms"][0]["reason"] == "timeout"
    assert not summary["supervision"]["safe_state_applied"]
    assert summary["verdict"].startswith("fault: BCU3")


def test_master_silenced_others_brake_pure_air(bench, short_spec, tmp_path):
    def plan(k, emulators):
        if k == ONSET:
            emulators["BCU1"].silence()

    s = Session(bench, short_spec(), lockstep=True, out_dir=tmp_path, fault_plan=plan)
    summary = s.run()
    assert summary["supervision"]["alarms"][0]["node"] == "BCU1"
    bcu2 = s.emulators["BCU2"]
    assert not bcu2.rx_air.fresh(bcu2.now_ns)  # its allocation went stale: it brakes its own demand
