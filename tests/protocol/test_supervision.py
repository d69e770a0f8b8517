"""Supervision: each fault kind raises its alarm within 3 cycle times of the last good frame."""

from __future__ import annotations

import pytest

from hilbench.paths import DEFAULT_DBC
from hilbench.protocol.codec import RxFrame, RxTable, TxFrame
from hilbench.protocol.dbc import load_bench_dbc
from hilbench.protocol.freshness import Freshness
from hilbench.protocol.supervision import Supervisor

DBC = load_bench_dbc(DEFAULT_DBC)
CYCLE_NS = 10_000_000


def run(fault, fault_cycle=20, cycles=40):
    """BCU2 sends its status every 10 ms; from ``fault_cycle`` on, ``fault`` disturbs it."""
    tx = TxFrame(DBC, "BCU2_Status")
    rx = RxFrame(DBC, "BCU2_Status", stale_after_cycles=3)
    table = RxTable(DBC, [rx])
    sup = Supervisor({"BCU2": [rx]})
    sup.arm(0)
    alarms = []
    for k in range(cycles):
        now = k * CYCLE_NS
        data = tx.encode([300.0, 290.0, 300.0, 0, 0, 0, 0, k % 256])
        if k == fault_cycle and fault in ("freeze", "skip", "corrupt_crc"):
            tx.e2e.inject(fault)
        if k >= fault_cycle and fault == "silence":
            data = None
        if k >= fault_cycle and fault == "dlc":
            data = data[:6]
        if data is not None:
            table.feed(rx.frame_id, data, now)
        alarms += sup.check(now, k)
    return alarms, rx


@pytest.mark.parametrize(
    "fault,reason",
    [
        ("silence", "timeout"),
        ("freeze", "counter frozen"),
        ("skip", "counter skipped"),
        ("corrupt_crc", "CRC error"),
        ("dlc", "wrong DLC"),
    ],
)
def test_alarm_within_three_cycles(fault, reason):
    alarms, rx = run(fault)
    assert len(alarms) == 1
    a = alarms[0]
    assert (a.node, a.message, a.reason) == ("BCU2", "BCU2_Status", reason)
    last_good = fault_cycle = 20  # faults start with frame 21 (injected after encoding frame 20)
    if fault in ("silence", "dlc"):
        last_good = fault_cycle - 1  # these start with frame 20
    assert a.last_valid_t_s == pytest.approx(last_good * 0.01)
    assert 0 < a.t_s - a.last_valid_t_s <= 0.03 + 1e-12
    assert a.cycle == last_good + 3
    assert rx.usable == last_good + 1


def test_no_alarm_for_a_single_lost_frame():
    tx = TxFrame(DBC, "BCU1_Status")
    rx = RxFrame(DBC, "BCU1_Status")
    sup = Supervisor({"BCU1": [rx]})
    sup.arm(0)
    for k in range(30):
        data = tx.encode([1, 1, 1, 0, 0, 0, 0, k])
        if k != 10:
            rx.accept(data, k * CYCLE_NS)
        assert sup.check(k * CYCLE_NS, k) == []
    assert rx.faults["counter skipped"] == 1


def test_startup_grace_and_never_received():
    rx = RxFrame(DBC, "BCU5_Status")
    sup = Supervisor({"BCU5": [rx]})
    assert sup.check(10 * CYCLE_NS, 10) == []  # not armed yet
    sup.arm(100 * CYCLE_NS, t0_ns=0)
    assert sup.check(102 * CYCLE_NS, 102) == []
    (a,) = sup.check(103 * CYCLE_NS, 103)
    assert a.reason == "timeout" and a.last_valid_t_s is None and a.t_s == pytest.approx(1.03)
    assert sup.check(200 * CYCLE_NS, 200) == []  # once per node
    assert not sup.ok("BCU5")


def test_freshness_limit():
    f = Freshness(0.02, 3)
    assert f.is_fresh(0, 59_999_999) and f.is_stale(0, 60_000_000) and f.is_stale(-1, 0)
    with pytest.raises(ValueError):
        Freshness(0.0, 3)
