"""Live view renderer (plain lines and ANSI frame), operator keys, snapshot slot, progress bar — headless."""

from __future__ import annotations

import io
import os
import re
import time

import pytest

from hilbench.report.live import (
    KEY_HELP,
    KeyReader,
    LiveSnapshot,
    LiveView,
    LiveViewThread,
    OperatorCommand,
    OperatorConsole,
    ProgressBar,
    SnapshotSlot,
    render_ansi,
    render_plain,
)

ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]")


class FakeClock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def snap(**kw: object) -> LiveSnapshot:
    base: dict[str, object] = dict(
        t_s=12.5,
        speed_m_s=20.0,
        distance_m=123.45,
        command="B7",
        bc_pressure_kpa=(250.0, 301.0, 320.0, 319.0, 0.0, 500.0),
        bc_target_kpa=(300.0,) * 6,
        ebrake_force_kn=(50.0, 0.0, 48.0),
        ebrake_demand_kn=(60.0, 0.0, 60.0),
        wsp_active=(False, True, False, False, False, True),
        lateness_s=2.5e-4,
        lateness_p99_s=1.2e-3,
        overruns=3,
        frames_per_s=1800.0,
        bus_errors=1,
        t_init_s=1.0,
    )
    base.update(kw)
    return LiveSnapshot(**base)  # type: ignore[arg-type]


def test_plain_line_has_every_field_and_no_control_characters() -> None:
    line = render_plain(snap(alarms=("BCU 3 lost", "overrun burst")))
    assert "\x1b" not in line and "\n" not in line
    assert line == (
        "t=12.50s v=72.0km/h s=123.5m(t0=1.00s) cmd=B7 bc=250/301/320/319/0/500kPa ed=50/0/48kN wsp=2,6 "
        "late=0.25ms p99=1.20ms overruns=3 fps=1800 buserr=1 state=running "
        "ALARM=BCU 3 lost;overrun burst"
    )
    assert render_plain(LiveSnapshot(t_s=0.0, speed_m_s=0.0, distance_m=0.0)) == (
        "t=0.00s v=0.0km/h s=0.0m(t0=-s) cmd=- late=-ms p99=-ms overruns=0 fps=- buserr=0 state=running"
    )


def test_ansi_frame_layout_and_bars() -> None:
    frame = render_ansi(snap(alarms=("BCU 3 lost",)), width=80, bc_full_kpa=500.0)
    assert frame.startswith("\x1b[H") and frame.endswith("\x1b[J")
    lines = [ANSI.sub("", ln) for ln in frame.split("\n")]
    bc = [ln for ln in lines if ln.startswith("BC ")]
    assert len(bc) == 6
    # bar width = 80 − 40 = 40 cells: 250 of 500 kPa fills half, 500 fills all, 0 none
    assert bc[0].count("█") == 20 and bc[5].count("█") == 40 and bc[4].count("█") == 0
    assert "WSP" in bc[1] and "WSP" not in bc[0]
    assert sum(ln.startswith("ED ") for ln in lines) == 3
    assert any("ALARM BCU 3 lost" in ln for ln in lines)
    assert any("overruns 3" in ln and "frames/s 1800" in ln and "bus errors 1" in ln for ln in lines)
    assert KEY_HELP in lines
    assert "72.0 km/h" in lines[1] and "since brake initiation t0 = 1.00 s" in lines[1]
    # every row clears to end of line so a shorter value never leaves stale characters
    assert frame.count("\x1b[K") == len(lines) - 1


def test_live_view_plain_is_rate_limited_with_one_line_per_interval() -> None:
    out, clock = io.StringIO(), FakeClock()
    view = LiveView(out, tty=False, plain_interval_s=1.0, clock=clock)
    written = []
    for t in (0.0, 0.3, 0.99, 1.0, 1.5, 2.2):
        clock.t = t
        written.append(view.offer(snap(t_s=t)))
    assert written == [True, False, False, True, False, True]
    lines = out.getvalue().splitlines()
    assert [ln.split()[0] for ln in lines] == ["t=0.00s", "t=1.00s", "t=2.20s"]
    view.close()
    assert "\x1b" not in out.getvalue()


def test_live_view_tty_hides_cursor_once_and_restores_it() -> None:
    out, clock = io.StringIO(), FakeClock()
    view = LiveView(out, tty=True, interval_s=0.25, clock=clock, width=80)
    view.offer(snap())
    clock.t = 0.3
    view.offer(snap())
    view.close()
    text = out.getvalue()
    assert text.startswith("\x1b[?25l\x1b[2J\x1b[H") and text.count("\x1b[?25l") == 1
    assert text.count("\x1b[H") == 2 and text.endswith("\x1b[?25h\n")


def test_snapshot_slot_latest_wins() -> None:
    slot = SnapshotSlot()
    assert slot.take() is None
    slot.put(snap(t_s=1.0))
    slot.put(snap(t_s=2.0))
    got = slot.take()
    assert got is not None and got.t_s == 2.0
    assert slot.take() is None  # unchanged since the last take


def test_operator_keys_map_to_commands_like_a_brake_controller() -> None:
    c = OperatorConsole()
    seq = "3+-----" + "+" * 10 + "ex?q"
    got = [None if (cmd := c.key(ch)) is None else str(cmd) for ch in seq]
    assert got == [
        "B3",
        "B4",
        "B3",
        "B2",
        "B1",
        "release",
        "release",
        "B1",
        "B2",
        "B3",
        "B4",
        "B5",
        "B6",
        "B7",
        "B7",
        "B7",
        "B7",
        "emergency",
        None,
        None,
        "stop",
    ]
    assert c.key("r") == OperatorCommand("release") and c.step == 0
    assert c.key("") is None


def test_key_reader_on_a_pty_and_view_thread_step() -> None:
    master, slave = os.openpty()
    try:
        with KeyReader(slave) as keys:
            assert keys.poll(0.0) is None
            os.write(master, b"5")
            assert keys.poll(2.0) == "5"
            received: list[OperatorCommand] = []
            slot, out = SnapshotSlot(), io.StringIO()
            th = LiveViewThread(
                slot, LiveView(out, tty=False, plain_interval_s=0.0), keys=keys, on_command=received.append
            )
            slot.put(snap(command="B5"))
            os.write(master, b"e")
            assert th.step(2.0) == OperatorCommand("emergency")
            assert received == [OperatorCommand("emergency")]
            assert "cmd=B5" in out.getvalue()
    finally:
        os.close(master)
        os.close(slave)


def test_view_thread_renders_outside_the_caller_and_stops() -> None:
    slot, out = SnapshotSlot(), io.StringIO()
    th = LiveViewThread(slot, LiveView(out, tty=False, plain_interval_s=0.0), rate_hz=50.0)
    slot.put(snap(t_s=3.0))
    th.start()
    deadline = time.monotonic() + 10.0
    while "t=3.00s" not in out.getvalue() and time.monotonic() < deadline:
        time.sleep(0.01)
    th.stop()
    assert "t=3.00s" in out.getvalue() and not th.is_alive()


def test_progress_bar_rate_eta_and_bar() -> None:
    out, clock = io.StringIO(), FakeClock()
    bar = ProgressBar(100, "sim", out, tty=False, clock=clock, plain_interval_s=5.0, width=30, unit="stops")
    clock.t = 5.0
    bar.update(25)  # 25 in 5 s: 5/s, 75 left: 15 s
    assert bar.rate == pytest.approx(5.0) and bar.eta_s == pytest.approx(15.0)
    assert bar.line() == "sim  [" + "#" * 8 + "·" * 22 + "]  25/100   25.0%  5 stops/s  ETA 0:00:15"
    clock.t = 6.0
    bar.update(5)  # within the plain interval: not printed
    clock.t = 20.0
    bar.update(70)  # finished: printed
    bar.close()  # already printed at 100 %: no duplicate
    lines = out.getvalue().splitlines()
    assert len(lines) == 2 and lines[-1].endswith("100/100  100.0%  5 stops/s  ETA 0:00:00")


def test_progress_bar_tty_redraws_in_place_and_unknown_total() -> None:
    out, clock = io.StringIO(), FakeClock()
    with ProgressBar(None, "decode", out, tty=True, clock=clock, interval_s=0.2, unit="frames") as bar:
        for k in range(1, 5):
            clock.t = 0.25 * k
            bar.update(1000)
    text = out.getvalue()
    assert text.count("\r") == 5 and text.endswith("\n") and "ETA" not in text and "[" not in text.replace("\x1b[K", "")
    assert "decode  4000  4000 frames/s" in text


def test_alarm_text_says_who_when_and_whether_the_pc_was_late() -> None:
    """issue 11.4: what the live view and the summary line print for a supervision event."""
    from hilbench.report.live import alarm_text

    a = {
        "node": "BCU1",
        "message": "BCU1_Demand",
        "reason": "timeout",
        "t_s": 10.31,
        "cycle": 1031,
        "last_valid_t_s": 10.24,
        "age_s": 0.07,
        "loop_lateness_s": 0.0425,
        "max_loop_lateness_s": 0.042,
    }
    assert alarm_text(a) == (
        "BCU1 BCU1_Demand: timeout at t = 10.310 s (cycle 1031), last usable frame 70 ms "
        "before, loop lateness 42.5 ms then, 42.0 ms max since that frame"
    )
    assert alarm_text({**a, "age_s": None, "loop_lateness_s": None, "max_loop_lateness_s": None}).endswith(
        "(cycle 1031), never received"
    )
