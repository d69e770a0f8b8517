"""BusMonitor against hand-counted bus traffic (issue 12 item 10).

The load a window should show is computed here from the frame count, the DLC and the
bitrate (1.2 × (47 + 8·DLC) bits per frame), independently of the monitor's arithmetic.
"""

from __future__ import annotations

from pathlib import Path

from hilbench.transport.busmonitor import BusMonitor

BITRATE = 500_000
CYCLE_NS = 10_000_000


def bits(n: int, dlc: int) -> float:
    return n * 1.2 * (47 + 8 * dlc)


def monitor(**kw: object) -> BusMonitor:
    return BusMonitor(bitrate=BITRATE, max_load=0.8, max_unknown_per_s=50.0, window_s=0.1, **kw)  # type: ignore[arg-type]


def run_cycles(m: BusMonitor, n_cycles: int, frames_per_cycle: int, *, wall_per_cycle_ns: int) -> list[str]:
    """n cycles of known 8-byte frames; cycle k's deadline k·10 ms, its wall time k·wall_per_cycle."""
    alarms = []
    for k in range(n_cycles):
        for _ in range(frames_per_cycle):
            m.note(8, True)
        if (r := m.check(k * wall_per_cycle_ns, k * CYCLE_NS)) is not None:
            alarms.append(r)
    return alarms


def test_the_load_of_a_window_is_its_frame_bits_over_the_bitrate() -> None:
    # 30 frames of 8 bytes per 10 ms cycle: 30 × 133.2 bit / 10 ms = 399.6 kbit/s = 79.9 % (under 80 %)
    per_cycle = 30
    expected = bits(per_cycle, 8) / (CYCLE_NS * 1e-9) / BITRATE
    assert 0.79 < expected < 0.8
    m = monitor()
    assert run_cycles(m, 50, per_cycle, wall_per_cycle_ns=CYCLE_NS) == []
    assert abs(m.peak_load - expected) < 1e-9
    m = monitor()
    assert run_cycles(m, 50, per_cycle + 1, wall_per_cycle_ns=CYCLE_NS)  # 82.5 %: alarmed


def test_a_pc_catching_up_after_a_stall_is_not_a_bus_overload() -> None:
    """Cycles run back to back (2 ms apart on the wall clock, each one 10 ms of schedule).  Before
    the fix the window was the wall time only: 5 × the load, a false `bus load` alarm that sent
    a fault-free real-time session into emergency on a loaded host (measured: 80–81 % at 47 %
    nominal)."""
    per_cycle = 20  # 53 % nominal
    m = monitor()
    assert run_cycles(m, 100, per_cycle, wall_per_cycle_ns=2_000_000) == []
    assert abs(m.peak_load - bits(per_cycle, 8) / 0.01 / BITRATE) < 1e-9


def test_a_stalled_pc_measures_over_the_wall_time() -> None:
    """The window is the longer of both spans: frames arriving while the PC stalls are spread
    over the stall's wall time, not crammed into the cycles' schedule."""
    m = monitor()
    m.check(0, 0)
    for _ in range(60):
        m.note(8, False)
    assert m.check(300_000_000, 100_000_000) is not None  # 60 unknown in 0.3 s = 200/s
    assert abs(m.peak_unknown_per_s - 200.0) < 1e-9


def _write_stats(root: Path, packets: int, nbytes: int) -> None:
    d = root / "vcan0" / "statistics"
    d.mkdir(parents=True, exist_ok=True)
    (d / "rx_packets").write_text(f"{packets}\n")
    (d / "rx_bytes").write_text(f"{nbytes}\n")


def test_kernel_filtered_frames_are_counted_from_the_interface_counters(tmp_path: Path) -> None:
    """The kernel counts every frame on the interface; the PC notes the known ones.  Known
    frames in flight at a window's end (counted by the kernel, drained by the PC one cycle
    later) are counted as unknown at most once in all (the balance's high-water mark), never
    once per window; frames the filter dropped (a babbler) are all counted."""
    m = monitor(sysfs_channel="vcan0", sysfs_root=tmp_path)
    packets = nbytes = babbled = pending = 0
    in_flight = 4
    alarms = []
    for k in range(101):
        foreign = 3 if k >= 50 else 0  # from cycle 50: 300 frames/s of a 2-byte foreign ID
        babbled += foreign
        packets += 10 + foreign
        nbytes += 10 * 8 + foreign * 2
        late = in_flight if k % 10 == 0 and k > 0 else 0  # at each window's end
        for _ in range(10 - late + pending):
            m.note(8, True)
        pending = late
        _write_stats(tmp_path, packets, nbytes)
        m.sample(k * CYCLE_NS) if k % 2 else m.sample()  # with the cycle's time: read at window ends only
        if (r := m.check(k * CYCLE_NS)) is not None:
            alarms.append((k, r))
    assert babbled <= m.kernel_unknown_frames <= babbled + in_flight
    assert alarms and all(k >= 50 for k, _ in alarms)
    assert alarms[0][1].startswith("unknown-ID rate")
