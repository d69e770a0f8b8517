"""Live terminal view of a running session, operator keys, and a progress bar.

Kept out of the real-time path: the loop only ``put``s an immutable
:class:`LiveSnapshot` into a :class:`SnapshotSlot` (latest wins, no lock, no I/O);
a :class:`LiveViewThread` takes it at a few Hz, renders (ANSI dashboard on a TTY,
one plain line per interval otherwise, for CI logs) and turns keys into
:class:`OperatorCommand` objects handed to the session's callback::

    slot = SnapshotSlot()
    cmds: queue.SimpleQueue[OperatorCommand] = queue.SimpleQueue()
    viewer = LiveViewThread(slot, LiveView(sys.stdout), on_command=cmds.put,
                            keys=KeyReader(sys.stdin) if sys.stdin.isatty() else None)
    viewer.start()
    ... in the loop: slot.put(LiveSnapshot(...)); drain cmds at a fixed point of the cycle ...
    viewer.stop()
"""

from __future__ import annotations

import os
import select
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import IO, Any, Literal

__all__ = [
    "LiveSnapshot",
    "SnapshotSlot",
    "OperatorCommand",
    "OperatorConsole",
    "KeyReader",
    "LiveView",
    "LiveViewThread",
    "ProgressBar",
    "render_plain",
    "render_ansi",
    "format_hms",
    "KEY_HELP",
]

MAX_STEP = 7  # service steps B1..B7 (physics.md §3.1)
KEY_HELP = "[r] release  [1-7] brake step  [+/-] step up/down  [e] emergency  [q] stop session"

_RESET, _BOLD, _RED, _YEL, _GRN, _DIM = "\x1b[0m", "\x1b[1m", "\x1b[31m", "\x1b[33m", "\x1b[32m", "\x1b[2m"


@dataclass(frozen=True, slots=True)
class LiveSnapshot:
    """What the live view shows; built by the session from its state (SI + kPa/kN display units)."""

    t_s: float
    speed_m_s: float
    distance_m: float  # since brake initiation (0 before it)
    command: str = ""  # e.g. "release", "B4", "EB"
    bc_pressure_kpa: tuple[float, ...] = ()  # per bogie, gauge
    bc_target_kpa: tuple[float, ...] = ()
    ebrake_force_kn: tuple[float, ...] = ()  # achieved, per car
    ebrake_demand_kn: tuple[float, ...] = ()
    wsp_active: tuple[bool, ...] = ()
    alarms: tuple[str, ...] = ()
    lateness_s: float | None = None  # last cycle
    lateness_p99_s: float | None = None
    overruns: int = 0
    frames_per_s: float | None = None
    bus_errors: int = 0
    state: str = "running"
    t_init_s: float | None = None  # brake initiation t0 (None: not yet)


class SnapshotSlot:
    """Latest-value mailbox between the real-time loop (``put``) and the viewer (``take``)."""

    def __init__(self) -> None:
        self._snap: LiveSnapshot | None = None
        self._seq = 0
        self._taken = 0

    def put(self, snap: LiveSnapshot) -> None:
        self._snap = snap  # one reference store: atomic under the GIL, never blocks
        self._seq += 1

    def take(self) -> LiveSnapshot | None:
        """The newest snapshot if it changed since the last take, else None."""
        seq = self._seq
        if seq == self._taken:
            return None
        self._taken = seq
        return self._snap


# ---------------------------------------------------------------- operator commands
@dataclass(frozen=True, slots=True)
class OperatorCommand:
    action: Literal["release", "brake_step", "emergency", "stop"]
    step: int = 0  # 1..7 for brake_step

    def __str__(self) -> str:
        return f"B{self.step}" if self.action == "brake_step" else self.action


class OperatorConsole:
    """Maps keys to commands like a driver's brake controller (remembers the current step)."""

    def __init__(self) -> None:
        self.step = 0

    def key(self, ch: str) -> OperatorCommand | None:
        if ch in ("r", "R", "0"):
            self.step = 0
            return OperatorCommand("release")
        if len(ch) == 1 and ch in "1234567":
            self.step = int(ch)
            return OperatorCommand("brake_step", self.step)
        if ch in ("+", "="):
            self.step = min(MAX_STEP, self.step + 1)
            return OperatorCommand("brake_step", self.step)
        if ch == "-":
            self.step = max(0, self.step - 1)
            return OperatorCommand("brake_step", self.step) if self.step else OperatorCommand("release")
        if ch in ("e", "E", " "):
            return OperatorCommand("emergency")
        if ch in ("q", "Q", "\x03", "\x1b"):
            return OperatorCommand("stop")
        return None


class KeyReader:
    """Non-blocking single-key input from a terminal (cbreak mode while open)."""

    def __init__(self, stream: IO[str] | int) -> None:
        self.fd = stream if isinstance(stream, int) else stream.fileno()
        self._saved: Any = None

    def __enter__(self) -> KeyReader:
        if os.isatty(self.fd):
            import termios
            import tty

            self._saved = termios.tcgetattr(self.fd)
            tty.setcbreak(self.fd)
        return self

    def __exit__(self, *exc: object) -> None:
        if self._saved is not None:
            import termios

            termios.tcsetattr(self.fd, termios.TCSADRAIN, self._saved)
            self._saved = None

    def poll(self, timeout_s: float) -> str | None:
        ready, _, _ = select.select([self.fd], [], [], max(0.0, timeout_s))
        if not ready:
            return None
        data = os.read(self.fd, 1)
        return data.decode("utf-8", "replace") if data else None


# ---------------------------------------------------------------- rendering
def _f(v: float | None, fmt: str, scale: float = 1.0) -> str:
    return "-" if v is None else format(v * scale, fmt)


def alarm_text(a: dict[str, Any]) -> str:
    """One supervision event (summary.json alarm record) as the operator reads it: who, what, when,
    and whether the PC was late (loop lateness) or the BCU silent (age of its last usable frame)."""
    age = a.get("age_s")
    late, worst = a.get("loop_lateness_s"), a.get("max_loop_lateness_s")
    text = (
        f"{a.get('node')} {a.get('message')}: {a.get('reason')} at t = {a.get('t_s', float('nan')):.3f} s "
        f"(cycle {a.get('cycle')}), "
        + ("never received" if age is None else f"last usable frame {age * 1e3:.0f} ms before")
    )
    if late is not None:
        text += f", loop lateness {late * 1e3:.1f} ms then"
    if worst is not None:
        text += f", {worst * 1e3:.1f} ms max since that frame"
    return text


def render_plain(s: LiveSnapshot) -> str:
    """One log line (no control characters)."""
    parts = [
        f"t={s.t_s:.2f}s",
        f"v={s.speed_m_s * 3.6:.1f}km/h",
        f"s={s.distance_m:.1f}m(t0={_f(s.t_init_s, '.2f')}s)",
        f"cmd={s.command or '-'}",
    ]
    if s.bc_pressure_kpa:
        parts.append("bc=" + "/".join(f"{p:.0f}" for p in s.bc_pressure_kpa) + "kPa")
    if s.ebrake_force_kn:
        parts.append("ed=" + "/".join(f"{f:.0f}" for f in s.ebrake_force_kn) + "kN")
    if any(s.wsp_active):
        parts.append("wsp=" + ",".join(str(i + 1) for i, a in enumerate(s.wsp_active) if a))
    parts += [
        f"late={_f(s.lateness_s, '.2f', 1e3)}ms",
        f"p99={_f(s.lateness_p99_s, '.2f', 1e3)}ms",
        f"overruns={s.overruns}",
        f"fps={_f(s.frames_per_s, '.0f')}",
        f"buserr={s.bus_errors}",
        f"state={s.state}",
    ]
    if s.alarms:
        parts.append("ALARM=" + ";".join(s.alarms))
    return " ".join(parts)


def _bar(value: float, full: float, width: int) -> str:
    n = 0 if full <= 0 else max(0, min(width, round(width * value / full)))
    return "█" * n + "·" * (width - n)


def render_ansi(s: LiveSnapshot, *, width: int = 80, bc_full_kpa: float = 500.0, ed_full_kn: float = 100.0) -> str:
    """A full dashboard frame: cursor home, one cleared line per row, clear the rest."""
    bw = max(10, width - 40)
    head = f"{_BOLD}hilbench live{_RESET}  t {s.t_s:8.2f} s  state {s.state}  command {_BOLD}{s.command or '-'}{_RESET}"
    since = "brake not initiated" if s.t_init_s is None else f"since brake initiation t0 = {s.t_init_s:.2f} s"
    rows = [head, f"speed {s.speed_m_s * 3.6:6.1f} km/h   distance {s.distance_m:8.1f} m {since}", ""]
    for i, p in enumerate(s.bc_pressure_kpa):
        tgt = s.bc_target_kpa[i] if i < len(s.bc_target_kpa) else None
        wsp = f" {_YEL}WSP{_RESET}" if i < len(s.wsp_active) and s.wsp_active[i] else ""
        rows.append(f"BC {i + 1} {p:6.0f} kPa {_GRN}{_bar(p, bc_full_kpa, bw)}{_RESET} set {_f(tgt, '4.0f')}{wsp}")
    for k, f in enumerate(s.ebrake_force_kn):
        dem = s.ebrake_demand_kn[k] if k < len(s.ebrake_demand_kn) else None
        rows.append(f"ED {k + 1} {f:6.1f} kN  {_bar(f, ed_full_kn, bw)} dem {_f(dem, '5.1f')}")
    rows.append("")
    late = _f(s.lateness_s, ".2f", 1e3)
    p99 = _f(s.lateness_p99_s, ".2f", 1e3)
    ovr = f"{_RED}{s.overruns}{_RESET}" if s.overruns else "0"
    rows.append(
        f"loop lateness {late} ms (p99 {p99} ms)  overruns {ovr}  "
        f"frames/s {_f(s.frames_per_s, '.0f')}  bus errors {s.bus_errors}"
    )
    rows += [f"{_RED}{_BOLD}ALARM {a}{_RESET}" for a in s.alarms] or [f"{_DIM}no alarms{_RESET}"]
    rows.append(f"{_DIM}{KEY_HELP}{_RESET}")
    return "\x1b[H" + "".join(r + "\x1b[K\n" for r in rows) + "\x1b[J"


class LiveView:
    """Renders snapshots to ``stream`` at most every ``interval_s`` (ANSI) or ``plain_interval_s``."""

    def __init__(
        self,
        stream: IO[str] | None = None,
        *,
        tty: bool | None = None,
        interval_s: float = 0.25,
        plain_interval_s: float = 1.0,
        clock: Callable[[], float] = time.monotonic,
        width: int | None = None,
    ) -> None:
        self.stream = stream or sys.stdout
        self.tty = self.stream.isatty() if tty is None else tty
        self.interval_s = interval_s if self.tty else plain_interval_s
        self.clock = clock
        self.width = width or (os.get_terminal_size().columns if self.tty and _has_size(self.stream) else 80)
        self._last = -float("inf")
        self._started = False

    def render(self, snap: LiveSnapshot) -> str:
        return render_ansi(snap, width=self.width) if self.tty else render_plain(snap) + "\n"

    def offer(self, snap: LiveSnapshot, force: bool = False) -> bool:
        """Render ``snap`` if the interval has passed (or ``force``); True if written."""
        now = self.clock()
        if not force and now - self._last < self.interval_s:
            return False
        self._last = now
        if self.tty and not self._started:
            self.stream.write("\x1b[?25l\x1b[2J")  # hide cursor, clear once
            self._started = True
        self.stream.write(self.render(snap))
        self.stream.flush()
        return True

    def close(self) -> None:
        if self.tty and self._started:
            self.stream.write("\x1b[?25h\n")
            self.stream.flush()


def _has_size(stream: IO[str]) -> bool:
    try:
        os.get_terminal_size(stream.fileno())
        return True
    except (OSError, ValueError, AttributeError):
        return False


class LiveViewThread(threading.Thread):
    """Daemon thread: takes snapshots at ``rate_hz``, renders, polls keys → ``on_command``."""

    def __init__(
        self,
        slot: SnapshotSlot,
        view: LiveView,
        *,
        on_command: Callable[[OperatorCommand], None] | None = None,
        keys: KeyReader | None = None,
        rate_hz: float = 4.0,
    ) -> None:
        super().__init__(name="hilbench-live", daemon=True)
        self.slot, self.view, self.keys, self.on_command = slot, view, keys, on_command
        self.period_s = 1.0 / rate_hz
        self.console = OperatorConsole()
        self._stop_evt = threading.Event()

    def step(self, timeout_s: float = 0.0) -> OperatorCommand | None:
        """One iteration (also used by tests): render the newest snapshot, handle one key."""
        snap = self.slot.take()
        if snap is not None:
            self.view.offer(snap)
        if self.keys is None:
            if timeout_s:
                self._stop_evt.wait(timeout_s)
            return None
        ch = self.keys.poll(timeout_s)
        cmd = self.console.key(ch) if ch else None
        if cmd is not None and self.on_command is not None:
            self.on_command(cmd)
        return cmd

    def run(self) -> None:
        if self.keys is not None:
            self.keys.__enter__()
        try:
            while not self._stop_evt.is_set():
                self.step(self.period_s)
        finally:
            if self.keys is not None:
                self.keys.__exit__(None, None, None)
            self.view.close()

    def stop(self, timeout_s: float = 2.0) -> None:
        self._stop_evt.set()
        if self.is_alive():
            self.join(timeout_s)


# ---------------------------------------------------------------- progress bar
class ProgressBar:
    """``label [#####·····] 45/100  45.0%  12.3/s  ETA 0:00:04`` for long offline work.

    On a TTY the line is redrawn in place (``\\r``) at most every ``interval_s``;
    otherwise a plain line is printed every ``plain_interval_s`` and at the end.
    """

    def __init__(
        self,
        total: int | None,
        label: str = "",
        stream: IO[str] | None = None,
        *,
        tty: bool | None = None,
        clock: Callable[[], float] = time.monotonic,
        interval_s: float = 0.2,
        plain_interval_s: float = 5.0,
        width: int = 30,
        unit: str = "it",
    ) -> None:
        self.total, self.label, self.unit, self.width = total, label, unit, width
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty() if tty is None else tty
        self.interval_s = interval_s if self.tty else plain_interval_s
        self.clock = clock
        self.t_start = clock()
        self.done = 0
        self._last = -float("inf")
        self._written = -1

    @property
    def rate(self) -> float | None:
        dt = self.clock() - self.t_start
        return self.done / dt if dt > 0 and self.done > 0 else None

    @property
    def eta_s(self) -> float | None:
        r = self.rate
        return None if r is None or self.total is None else max(0.0, (self.total - self.done) / r)

    def line(self) -> str:
        r, eta = self.rate, self.eta_s
        parts = [self.label] if self.label else []
        if self.total:
            frac = min(1.0, self.done / self.total)
            n = round(self.width * frac)
            parts += [f"[{'#' * n}{'·' * (self.width - n)}]", f"{self.done}/{self.total}", f"{100 * frac:5.1f}%"]
        else:
            parts.append(f"{self.done}")
        parts.append("-" if r is None else f"{r:.0f} {self.unit}/s" if r >= 100 else f"{r:.3g} {self.unit}/s")
        if self.total:
            parts.append("ETA " + ("-" if eta is None else format_hms(eta)))
        return "  ".join(parts)

    def update(self, n: int = 1) -> None:
        self.done += n
        finished = self.total is not None and self.done >= self.total
        now = self.clock()
        if finished or now - self._last >= self.interval_s:
            self._last = now
            self._write(final=False)

    def _write(self, final: bool) -> None:
        self._written = self.done
        if self.tty:
            self.stream.write("\r" + self.line() + "\x1b[K" + ("\n" if final else ""))
        else:
            self.stream.write(self.line() + "\n")
        self.stream.flush()

    def close(self) -> None:
        """Final line (on a TTY: ends the redrawn line; plain: only if not already printed)."""
        if self.tty or self._written != self.done:
            self._write(final=True)

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def format_hms(s: float) -> str:
    """``s`` seconds as ``H:MM:SS`` (rounded to the second), for progress lines."""
    s = int(round(s))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"
