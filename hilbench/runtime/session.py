"""``hilbench run``: one CAN session — PC side, emulated BCUs, recorder, session folder.

Modes:

* **lock-step** (virtual time, CI): the PC advances one cycle only when every BCU that
  is not in fault has answered it (``BCUn_Status.Cycle`` = the cycle of the last
  ``PC_TrainCmd``).  In-process emulators are driven from the PC's wait loop (no
  threads: deterministic); external BCUs are waited for up to
  ``bus.lockstep_timeout_s`` of wall time.
* **real time**: the PC loop runs on absolute deadlines (``MonotonicClock``), never
  waits for answers; in-process emulators serve the bus from their own thread.

Per cycle: drain the bus → supervision (alarm → safe state) → mechanics → sample row →
send the PC's frames (``PC_TrainCmd`` last) → (lock-step) wait for the answers.

Recording (README "Recordings"): the session holds ``DIR/.lock`` for its lifetime.  At
the start it writes ``config.resolved.yaml`` and a provisional ``summary.json``
(``provisional: true``, ``complete: false``); the trace and ``signals.csv`` are streamed
and flushed every ``bus.flush_every_cycles`` cycles (whole lines, one ``write``), so
SIGKILL loses at most that last interval.  Signals never raise inside :meth:`Session.run`
(they set the stop flag, also during start-up and write-out); ``finally`` writes the final
``summary.json`` and ``timing.json`` (atomic replace), so Ctrl-C, SIGTERM or an error
leave a complete, readable session folder.
"""

from __future__ import annotations

import datetime as _dt
import logging
import math
import os
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import can
import numpy as np

from hilbench import __version__
from hilbench.emulation.bank import EmulatorBank
from hilbench.emulation.node import EmulatedBcu
from hilbench.errors import HilbenchError, RealtimeError
from hilbench.folder_lock import lock_folder
from hilbench.interrupt import Interrupted, StopFlag, stop_on_signals
from hilbench.physics import train as tr
from hilbench.physics.train_params import Track
from hilbench.protocol.supervision import Alarm
from hilbench.report.live import alarm_text
from hilbench.runtime.bench import Bench
from hilbench.runtime.clock import Clock, MonotonicClock, VirtualClock
from hilbench.runtime.live_link import LiveLink
from hilbench.runtime.pc import MODE_EMERGENCY, S_EXHAUST, S_INLET, S_TARGET, S_V1, S_WSP, Command, PcNode
from hilbench.runtime.recorder import TRACE_SUFFIX, TraceRecorder
from hilbench.runtime.row_kernels import samples_row
from hilbench.runtime.rtsetup import realtime_setup
from hilbench.runtime.scheduler import Scheduler, TickLog, percentiles_us
from hilbench.runtime.signal_rows import RowFormatter
from hilbench.runtime.timing import CycleTimeStats
from hilbench.sim.columns import train_columns
from hilbench.sim.outputs import (
    RESOLVED_CONFIG,
    SIGNALS_CSV,
    SUMMARY_JSON,
    SignalsStream,
    write_summary_json,
    write_text_atomic,
)
from hilbench.sim.recording import SimRecording
from hilbench.sim.summary import summarize
from hilbench.transport.bus import frame_filters, open_bus
from hilbench.transport.busmonitor import BusMonitor
from hilbench.transport.config import BCU_NAMES
from hilbench.transport.frame_io import FrameIO
from hilbench.transport.guard import listen_before_send

__all__ = ["RunSpec", "Session", "Samples", "TIMING_JSON", "OPERATOR_STOP", "build_emulators", "FaultPlan"]

log = logging.getLogger(__name__)

TIMING_JSON = "timing.json"
OPERATOR_STOP = "operator"
"""``summary.interrupted`` of a session the operator stopped (live view key q): a normal end."""
LIVE_P99_EVERY = 100
"""Cycles between recomputations of the live view's lateness p99 (1 s at 10 ms: the view renders at a few Hz)."""
FaultPlan = Callable[[int, Mapping[str, EmulatedBcu]], None]
"""Called at the start of every cycle k with the in-process emulators (fault injection)."""


@dataclass(frozen=True, slots=True, kw_only=True)
class RunSpec:
    """What to run: initial state, track, time base and the brake command profile."""

    name: str
    initial_speed_m_s: float
    load_case: str = "AW0"
    track: Track = field(default_factory=Track)
    time_limit_s: float = 120.0
    brake_initiation_time_s: float = 1.0
    command: Command
    """session time (s) → (mode, demand m/s², blended 0/1)."""
    mode: str = ""
    """Brake mode recorded in summary.json (e.g. ``service, blended``)."""
    valve_test: tuple[tuple[float, float, float], ...] | None = None
    """Per bogie (period s, on-time s, valve 0/1/2) in mode ValveTest."""
    scenario_file: str = ""
    stop_at_standstill: bool = True
    stop_when: Callable[[PcNode], bool] | None = None
    """Checked after every cycle: True ends the session (e.g. a valve test that reached its level)."""


def build_emulators(bench: Bench, names: tuple[str, ...]) -> list[EmulatedBcu]:
    cfg = bench.bus
    return [
        EmulatedBcu(
            bench.dbc,
            BCU_NAMES.index(n) + 1,
            bench.control_p,
            None if n in cfg.controller_only else bench.ep,
            master=n == cfg.blending_master,
            motor_cars=bench.motor_cars,
            cycle_s=cfg.cycle_s,
            mechanics_dt_s=cfg.mechanics_dt_s,
            stale_after_cycles=cfg.stale_after_cycles,
            electric_handover=cfg.safe_state_electric,
            max_delta_counter=cfg.e2e_max_delta_counter,
        )
        for n in names
    ]


_STATUS_BLOCKS = np.array([S_V1, S_TARGET, S_INLET, S_EXHAUST])
"""Status signals of the sample columns 6..29, in column order (one block of six bogies each)."""


class Samples:
    """Preallocated sample rows: train outputs y and the BCU-side columns."""

    N_EXTRA = 6 * 6 + 3 + 1

    def __init__(self, rows: int) -> None:
        self.y = np.zeros((max(rows, 16), tr.N_Y))
        self.extra = np.zeros((max(rows, 16), self.N_EXTRA))
        self.n = 0

    def add(self, pc: PcNode, emergency_decel: float) -> None:
        if self.n == self.y.shape[0]:
            self.y = np.concatenate([self.y, np.zeros_like(self.y)])
            self.extra = np.concatenate([self.extra, np.zeros_like(self.extra)])
        i = self.n
        mode, demand, _ = pc.command
        self._row_into(self.y[i], self.extra[i], pc, emergency_decel if mode == MODE_EMERGENCY else demand)
        self.n = i + 1

    def warm_up(self, pc: PcNode) -> None:
        """Compile/load the row kernel (into scratch rows: nothing stored changes)."""
        self._row_into(np.zeros_like(self.y[0]), np.zeros_like(self.extra[0]), pc, 0.0)

    @staticmethod
    def _row_into(y_row: np.ndarray, e_row: np.ndarray, pc: PcNode, brake_value: float) -> None:
        # y; then BC gauge kPa, V1, target, inlet, exhaust (6 bogies each), WSP active, e-brake kN, demand
        samples_row(y_row, e_row, pc.y, pc.bc_prev, pc.status, _STATUS_BLOCKS, S_WSP, pc.ebrake_cmd, brake_value)

    def columns(self, start: int = 0) -> tuple[tuple[str, ...], np.ndarray]:
        """Rows ``start`` .. ``n`` as signals.csv columns (names, data)."""
        cols = train_columns(self.y[start : self.n])
        ex = self.extra[start : self.n]
        n = ex.shape[0]

        def block(base: str, j: int, count: int = 6) -> list[tuple[str, np.ndarray]]:
            return [(f"{base}_{i + 1}", ex[:, j + i]) for i in range(count)]

        cols[4:4] = block("bc_pressure_kpa", 0)
        cols += block("output_chamber_pressure_kpa", 6) + block("bc_target_kpa", 12)
        cols += block("inlet_valve", 18) + block("exhaust_valve", 24) + block("wsp_active", 30)
        cols += block("ebrake_demand_kn", 36, 3) + [("brake_demand_m_s2", ex[:, 39])]
        names = tuple(c for c, _ in cols)
        data = np.column_stack([v for _, v in cols]) if n else np.zeros((0, len(cols)))
        return names, data


_Samples = Samples  # older name (hilbench.replay.resim)


class Session:
    """One run of ``spec`` on ``bench``; :meth:`run` returns the summary."""

    def __init__(
        self,
        bench: Bench,
        spec: RunSpec,
        *,
        lockstep: bool,
        out_dir: str | Path,
        fault_plan: FaultPlan | None = None,
        trace_format: str | None = None,
        live: LiveLink | None = None,
        force: bool = False,
    ) -> None:
        self.bench = bench
        self.force = force
        """Send even if another node already sends one of this session's IDs (live-bus guard)."""
        self.live = live
        """Live view + operator commands (``spec.command`` must then be ``live.override``)."""
        self.spec = spec
        self.lockstep = lockstep
        self.out = Path(out_dir)
        self.fault_plan = fault_plan
        self.trace_format = trace_format or bench.bus.trace_format
        self.flag = StopFlag()
        cfg = bench.bus
        self.cycle_ns = round(cfg.cycle_s * 1e9)
        self.pc = PcNode(
            bench,
            initial_speed_m_s=spec.initial_speed_m_s,
            load_case=spec.load_case,
            track=spec.track,
            lockstep=lockstep,
            init_time_s=spec.brake_initiation_time_s,
        )
        self.pc.valve_test = list(spec.valve_test) if spec.valve_test is not None else None
        self.emulators = {b.name: b for b in build_emulators(bench, cfg.emulated)}
        self.clock: Clock = VirtualClock() if lockstep else MonotonicClock()
        self.ticks = TickLog(int(spec.time_limit_s / cfg.cycle_s) + 2)
        self.pc_cpu = TickLog(int(spec.time_limit_s / cfg.cycle_s) + 2)
        """PC side only (cpu_ns): the cycle minus what in-process emulators used in lock-step."""
        self._emu_cpu_ns = 0
        self.cycle_times = CycleTimeStats(bench.dbc)
        self.monitor = BusMonitor(
            bitrate=cfg.bitrate,
            max_load=cfg.max_bus_load,
            max_unknown_per_s=cfg.max_unknown_frames_per_s,
            window_s=0.1,
            sysfs_channel=cfg.channel if cfg.interface == "socketcan" else None,
        )
        self._known_ids = frozenset(bench.dbc.by_id)
        self.samples = Samples(int(spec.time_limit_s / cfg.cycle_s) + 2)
        self.alarms: list[Alarm] = []
        self.bus: can.BusABC | None = None
        self.io: FrameIO | None = None
        """The loop's send/drain on ``bus`` (python-can; its virtual bus without deep copies)."""
        self.bank: EmulatorBank | None = None
        self.recorder: TraceRecorder | None = None
        self.signals: SignalsStream | None = None
        self._rows_streamed = 0
        self._row_lines: list[str] = []
        self._rows = RowFormatter(self.samples)
        self._epoch = time.time()
        self._t0_ns = 0
        self.rt_notes: list[str] = []
        self._live_p99: tuple[int, float] | None = None
        """(cycles, s) of the lateness p99 the live view shows (recomputed every LIVE_P99_EVERY cycles)."""
        self.wall_s = 0.0
        """Wall time of the cycle loop (the kernels' compile/load before it: ``warm_up_s``)."""
        self.warm_up_s = 0.0
        self.cycles = 0

    # --- frames ---------------------------------------------------------------------------
    def _stamp(self, t_ns: int) -> float:
        return self._epoch + (t_ns - self._t0_ns) / 1e9

    def _open_bus(self) -> can.BusABC:
        if self.bus is None:
            raise RealtimeError("session: bus used before run() opened it")
        return self.bus

    def _open_recorder(self) -> TraceRecorder:
        if self.recorder is None:
            raise RealtimeError("session: trace recorder used before run() opened it")
        return self.recorder

    def _on_msg(self, msg: can.Message, now_ns: int) -> None:
        self._on_msgs((msg,), now_ns)

    def _on_msgs(self, msgs: Sequence[can.Message], now_ns: int) -> None:
        """Received frames: trace, cycle times, bus monitor of each, then the PC takes them all (in order)."""
        recorder = self._open_recorder()
        note_time, note_bus = self.cycle_times.note, self.monitor.note
        known = self._known_ids
        if self.lockstep:
            stamp = self._stamp(now_ns)
            for msg in msgs:
                msg.timestamp = stamp
        recorder.on_messages_received(msgs)
        for msg in msgs:
            fid = msg.arbitration_id
            note_time(fid, now_ns)
            note_bus(len(msg.data), not msg.is_extended_id and fid in known)
        self.pc.on_frames(msgs, now_ns)

    def _drain(self, now_ns: int) -> int:
        if self.io is None:
            raise RealtimeError("session: bus used before run() opened it")
        msgs = self.io.drain()
        if msgs:
            self._on_msgs(msgs, now_ns)
        return len(msgs)

    def _send(self, frames: Sequence[tuple[int, bytes | bytearray]], now_ns: int) -> None:
        recorder = self._open_recorder()
        if self.io is None:
            raise RealtimeError("session: bus used before run() opened it")
        send, record = self.io.send, recorder.record
        note_time, note_bus = self.cycle_times.note, self.monitor.note
        channel = self.bench.bus.channel
        stamp = self._stamp(now_ns) if self.lockstep else None
        if self.io.batched:  # python-can's virtual bus: the cycle's frames in one operation
            ts = time.time() if stamp is None else stamp
            self.io.send_all(frames, ts)
            recorder.record_sent(ts, frames, channel=channel)
            for fid, data in frames:
                note_time(fid, now_ns)
                note_bus(len(data), True)
            return
        for fid, data in frames:
            ts = time.time() if stamp is None else stamp
            try:
                send(fid, data, ts)
            except can.CanError as e:
                log.warning("send of %03X failed: %s", fid, e)
                continue
            record(ts, fid, data, rx=False, channel=channel)
            note_time(fid, now_ns)
            note_bus(len(data), True)

    def _wait_answers(self, now_ns: int) -> None:
        """Lock-step: until every BCU not in fault echoed this cycle (or cannot any more)."""
        bus = self._open_bus()
        pc = self.pc
        failed = {BCU_NAMES.index(n) for n in pc.supervisor.failed if n in BCU_NAMES}
        in_process = {BCU_NAMES.index(n) for n in self.emulators}
        deadline = time.perf_counter() + self.bench.bus.lockstep_timeout_s
        while True:
            if self.bank is not None:
                c0 = time.thread_time_ns()
                progressed = self.bank.poll()
                self._emu_cpu_ns += time.thread_time_ns() - c0
            else:
                progressed = 0
            progressed += self._drain(now_ns)
            pending = pc.pending(failed)
            if not pending:
                return
            if set(pending) <= in_process:
                if progressed == 0:
                    return  # in-process BCUs that do not answer (silenced, delayed)
                continue
            remaining = deadline - time.perf_counter()
            if remaining <= 0 or self.flag.requested:
                return
            msg = bus.recv(min(remaining, 0.001 if self.bank is not None else 0.05))
            if msg is not None:
                self._on_msg(msg, now_ns)

    def _supervise(self, k: int, now_ns: int, lateness_ns: int = 0) -> None:
        on_time = True
        if not self.lockstep:  # answers to the previous cycle's PC_TrainCmd: both cycles on time?
            half = self.cycle_ns // 2
            n = self.ticks.n
            prev_ok = n == 0 or (self.ticks.lateness_ns[n - 1] < half and not self.ticks.overrun[n - 1])
            on_time = prev_ok and lateness_ns < half
        new = self.pc.supervisor.check(now_ns, k, on_time=on_time, lateness_ns=lateness_ns)
        if (reason := self.monitor.check(now_ns, now_ns - lateness_ns)) is not None:
            kind = "bus_load" if reason.startswith("bus load") else "babbling"
            a = self.pc.supervisor.external("BUS", self.bench.bus.channel, reason, kind, now_ns, k, lateness_ns)
            if a is not None:
                new.append(a)
        for a in new:
            log.warning("supervision alarm: %s", a.text())
            self.alarms.append(a)
            if a.node in BCU_NAMES:
                self.pc.bcu_lost(BCU_NAMES.index(a.node), a.last_valid_t_s, a.t_s)
            if self.bench.bus.safe_state == "emergency":
                self.pc.enter_safe_state(a.t_s)

    # --- live view (every live.every cycles; a reference store, the render is in its thread) --
    def _live_update(self, k: int, now_ns: int) -> None:
        if self.live is None:
            raise RealtimeError("session: live update without a live view")
        n = self.ticks.n
        late = float(self.ticks.lateness_ns[n - 1]) * 1e-9 if n and not self.lockstep else None
        if n and not self.lockstep and (self._live_p99 is None or n - self._live_p99[0] >= LIVE_P99_EVERY):
            # a percentile sorts every cycle so far: once per LIVE_P99_EVERY cycles, not per snapshot
            self._live_p99 = (n, float(np.percentile(self.ticks.lateness_ns[:n], 99)) * 1e-9)
        p99 = self._live_p99[1] if self._live_p99 is not None else None
        elapsed_s = (now_ns - self._t0_ns) * 1e-9
        frames = self.recorder.frames if self.recorder is not None else 0
        table = self.pc.table
        bad = (
            sum(table.unknown_ids.values())
            + table.error_frames
            + sum(rx.frames - rx.usable for rx in table.by_id.values())
        )
        self.live.on_cycle(
            k,
            self.pc,
            late,
            self.ticks.overruns,
            frames / elapsed_s if elapsed_s > 0 else None,
            bad,
            tuple(alarm_text(self._alarm_record(a)) for a in self.alarms),
            lateness_p99_s=p99,
        )

    # --- the cycle --------------------------------------------------------------------------
    def _step(self, k: int, deadline_ns: int) -> bool:
        pc = self.pc
        now = self.clock.now_ns()
        c0 = time.thread_time_ns()
        self._emu_cpu_ns = 0
        if self.fault_plan is not None:
            self.fault_plan(k, self.emulators)
        if not self.lockstep:
            self.monitor.sample(now, deadline_ns)  # the kernel's interface counters before the drain
            self._drain(now)
            self._supervise(k, now, now - deadline_ns)
        pc.mechanics(now)
        self.samples.add(pc, self.bench.control.demand.emergency_decel_m_s2)
        if self.live is not None and k % self.live.every == 0:
            self._live_update(k, now)
        elif self.live is not None:
            self.live.drain()
        t_s = pc.time_s
        self._send(pc.frames(k, self.spec.command), now)
        if self.lockstep:
            self._wait_answers(now)
            self._supervise(k, now)
        recorder = self._open_recorder()
        self._row_lines.append(self._rows.line(self.samples.n - 1))
        if recorder.end_batch():
            self._stream_signals()
        self.pc_cpu.add(0, time.thread_time_ns() - c0 - self._emu_cpu_ns, 0, False)
        self.cycles = k + 1
        if self.spec.stop_at_standstill and pc.stopped:
            return False
        if self.spec.stop_when is not None and self.spec.stop_when(pc):
            return False
        return t_s < self.spec.time_limit_s - 1e-9

    def run(self) -> dict[str, Any]:
        """Run to standstill, the time limit, Ctrl-C/SIGTERM or an error; write the folder.

        :raises FolderLocked: another session holds ``out_dir`` (nothing is touched).
        """
        with lock_folder(self.out), stop_on_signals(self.flag):
            return self._run()

    def _run(self) -> dict[str, Any]:
        cfg = self.bench.bus
        error: str | None = None
        thread: threading.Thread | None = None
        emu_bus: can.BusABC | None = None
        # live-bus guard, then the buses: a busy or unopenable channel fails before anything is written
        ours = {
            **self.pc.tx_names,
            **{tx.frame_id: tx.info.name for b in self.emulators.values() for tx in b.tx.values()},
        }
        listen_before_send(
            cfg.interface, cfg.channel, ours, window_s=cfg.guard_window_s, force=self.force, what="this session"
        )
        # kernel-side filters on the session's IDs (SocketCAN only: python-can's software filter makes
        # recv(0) return None at the first filtered frame); the babbling rest is counted by BusMonitor
        self.bus = open_bus(
            cfg, can_filters=frame_filters(sorted(self._known_ids)) if cfg.interface == "socketcan" else None
        )
        self.io = FrameIO(self.bus, channel=cfg.channel)
        if self.emulators:
            ids = sorted({fid for b in self.emulators.values() for fid in b.table.by_id})
            # kernel filters on SocketCAN only: python-can's software filtering makes recv(0)
            # return None at the first filtered frame, which would stall the lock-step poll
            filters = frame_filters(ids) if cfg.interface == "socketcan" else None
            try:
                emu_bus = open_bus(cfg, can_filters=filters)
            except BaseException:
                self.bus.shutdown()
                raise
            self.bank = EmulatorBank(self.bench.dbc, emu_bus, list(self.emulators.values()))
        start = time.perf_counter()
        loop_start = start
        try:
            try:
                self._begin_folder()
            except OSError as e:
                raise HilbenchError(f"{e.filename or self.out}: cannot write session output ({e.strerror})") from e
            self.recorder = TraceRecorder(
                self.out / f"trace{TRACE_SUFFIX[self.trace_format]}",
                self.trace_format,
                channel=cfg.channel,
                flush_every=cfg.flush_every_cycles,
            )
            self.pc.warm_up()
            self.samples.warm_up(self.pc)
            self._rows.warm_up()
            for emu in self.emulators.values():
                emu.warm_up()
            if self.bank is not None and not self.lockstep:
                bank = self.bank
                stop_emulators = threading.Event()
                thread = threading.Thread(
                    target=bank.serve, args=(stop_emulators.is_set, 0.05), name="emulators", daemon=True
                )
                thread.start()
            if self.live is not None:
                self.live.start()
            with realtime_setup(cfg.realtime) as notes:
                self.rt_notes = notes
                loop_start = time.perf_counter()
                self.warm_up_s = loop_start - start
                self._t0_ns = self.clock.now_ns()
                self.pc.supervisor.arm(self._t0_ns)
                sched = Scheduler(self.clock, self.cycle_ns, self.ticks, self.flag)
                sched.run(self._step)
        except Interrupted as e:  # a second Ctrl-C (escape hatch): the folder is still written
            self.flag.request(e.name)
        except BaseException as e:
            error = f"{type(e).__name__}: {e}"
            raise
        finally:
            self.flag.escape = False  # from here on a signal only sets the flag: the files get finished
            self.wall_s = time.perf_counter() - loop_start
            if self.live is not None:
                self.live.stop()
            if thread is not None:
                stop_emulators.set()
                thread.join(timeout=2.0)
            if self.recorder is not None:
                self.recorder.stop()
            for b in (self.bus, emu_bus):
                if b is not None:
                    b.shutdown()
            try:
                summary = self._write(error)
            except OSError as e:
                raise HilbenchError(f"{e.filename or self.out}: cannot write session output ({e.strerror})") from e
        return summary

    # --- recording while running ------------------------------------------------------------
    def _begin_folder(self) -> None:
        """Stale outputs of an earlier session removed; config, provisional summary, signals header."""
        for name in (TIMING_JSON, "report.html", "verdicts.xml"):
            try:
                (self.out / name).unlink()
            except FileNotFoundError:
                pass
        write_text_atomic(self.out / RESOLVED_CONFIG, self.bench.resolved.text)
        cfg = self.bench.bus
        write_summary_json(
            self.out / SUMMARY_JSON,
            {
                "provisional": True,
                "complete": False,
                "interrupted": None,
                "error": None,
                "verdict": "incomplete: the session is running (or was killed before its end)",
                "scenario": self.spec.name,
                "scenario_file": self.spec.scenario_file,
                "load_case": self.spec.load_case,
                "mode": self.spec.mode,
                "session": "lockstep" if self.lockstep else "realtime",
                "pid": os.getpid(),
                "started_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
                "flush_every_cycles": cfg.flush_every_cycles,
                "cycle_s": cfg.cycle_s,
                "config_file": str(self.bench.resolved.path),
                "config_hash": self.bench.resolved.sha256,
                "dbc_file": str(self.bench.dbc.path),
                "dbc_hash": self.bench.dbc.sha256,
                "hilbench_version": __version__,
                "trace": f"trace{TRACE_SUFFIX[self.trace_format]}",
            },
        )
        self.signals = SignalsStream(self.out / SIGNALS_CSV, self._rows.names)
        self._rows_streamed = 0

    def _stream_signals(self) -> None:
        """The lines formatted since the last flush, in one write."""
        if self.signals is None:
            return
        n = self.samples.n
        if len(self._row_lines) != n - self._rows_streamed:  # a cycle ended early (error): format the rest
            self._row_lines = [self._rows.line(i) for i in range(self._rows_streamed, n)]
        self.signals.append_lines(self._row_lines)
        self._rows_streamed = n
        self._row_lines = []

    # --- outputs ----------------------------------------------------------------------------
    def _alarm_record(self, a: Alarm) -> dict[str, Any]:
        """The alarm's fields plus what tells a late PC from a silent BCU: the age of the last
        usable frame at detection and the loop's lateness (at the detection cycle and the worst
        since that frame); None where not measured (lock-step runs on virtual time)."""
        d = a.as_dict()
        d.setdefault("age_s", None if a.last_valid_t_s is None else a.t_s - a.last_valid_t_s)
        n = self.ticks.n
        if self.lockstep or not 0 <= a.cycle < n:
            d.setdefault("loop_lateness_s", None)
            d.setdefault("max_loop_lateness_s", None)
            return d
        period = self.bench.bus.cycle_s
        k0 = 0 if a.last_valid_t_s is None else max(0, int(a.last_valid_t_s / period))
        window = self.ticks.lateness_ns[k0 : a.cycle + 1]
        d.setdefault("loop_lateness_s", d.get("lateness_s", float(self.ticks.lateness_ns[a.cycle]) * 1e-9))
        d.setdefault("max_loop_lateness_s", float(window.max()) * 1e-9 if window.size else None)
        d.setdefault("overruns_since_last_frame", int(self.ticks.overrun[k0 : a.cycle + 1].sum()))
        return d

    def _write(self, error: str | None) -> dict[str, Any]:
        if self.signals is not None:
            self._stream_signals()
            self.signals.close()
        names, data = self.samples.columns()
        pc = self.pc
        rec = SimRecording(names=names, data=data, n_rows=self.samples.n, events=pc.ev.copy())
        summary = summarize(rec)
        first = self.alarms[0] if self.alarms else None
        verdict = (
            "pass"
            if first is None and error is None
            else (
                f"fault: {first.text()}" + (f"; safe state {self.bench.bus.safe_state}" if pc.safe_state else "")
                if first is not None
                else f"error: {error}"
            )
        )
        summary.update(
            scenario=self.spec.name,
            scenario_file=self.spec.scenario_file,
            load_case=self.spec.load_case,
            mode=self.spec.mode,
            session="lockstep" if self.lockstep else "realtime",
            gradient_permille=self.spec.track.gradient_permille,
            adhesion=self.spec.track.adhesion,
            time_limit_s=self.spec.time_limit_s,
            # an operator stop (live view key q) is a normal end; a signal or an error is not
            complete=error is None and (not self.flag.requested or self.flag.reason == OPERATOR_STOP),
            interrupted=self.flag.reason,
            error=error,
            config_file=str(self.bench.resolved.path),
            config_hash=self.bench.resolved.sha256,
            dbc_file=str(self.bench.dbc.path),
            dbc_hash=self.bench.dbc.sha256,
            hilbench_version=__version__,
            verdict=verdict,
            supervision={
                "alarms": [self._alarm_record(a) for a in self.alarms],
                "safe_state": self.bench.bus.safe_state,
                "pc_overrun_misses": pc.supervisor.overrun_misses,
                "safe_state_electric": self.bench.bus.safe_state_electric,
                "safe_state_applied": pc.safe_state,
                "safe_state_time_s": pc.safe_state_t_s,
            },
            bus={
                "interface": self.bench.bus.interface,
                "channel": self.bench.bus.channel,
                "bitrate": self.bench.bus.bitrate,
                "bus_load_worst_case": self.bench.bus_load().load,
                "emulated": sorted(self.emulators),
                "frames": pc.table.stats(),
                "emulator_frames": self.bank.stats() if self.bank is not None else None,
            },
            trace=f"trace{TRACE_SUFFIX[self.trace_format]}",
            trace_frames=self.recorder.frames if self.recorder else 0,
        )
        timing = self.ticks.summary(self.bench.bus.cycle_s, self.lockstep)
        sim_s = self.cycles * self.bench.bus.cycle_s
        timing.update(
            wall_time_s=self.wall_s,
            warm_up_s=self.warm_up_s,
            simulated_time_s=sim_s,
            real_time_factor=sim_s / self.wall_s if self.wall_s > 0 else math.nan,
            pc_cpu_per_cycle_us=percentiles_us(self.pc_cpu.cpu_ns[: self.pc_cpu.n]),
            realtime_setup=self.rt_notes,
            message_cycle_times=self.cycle_times.summary(),
            bus_monitor={
                "peak_load": self.monitor.peak_load,
                "peak_unknown_frames_per_s": self.monitor.peak_unknown_per_s,
                "kernel_filtered_frames": self.monitor.kernel_unknown_frames,
            },
            supervision={
                "freshness_limits_s": pc.supervisor.limits(),
                "pc_overrun_misses": pc.supervisor.overrun_misses,
                "events": [a.as_dict() for a in self.alarms] + pc.supervisor.overrun_events,
            },
        )
        if self.signals is None:  # failed before the folder was begun: nothing streamed
            write_text_atomic(self.out / RESOLVED_CONFIG, self.bench.resolved.text)
            from hilbench.sim.outputs import write_signals_csv

            write_signals_csv(self.out / SIGNALS_CSV, names, data)
        write_summary_json(self.out / TIMING_JSON, timing)
        write_summary_json(self.out / SUMMARY_JSON, summary)  # last: its complete/interrupted are the verdict
        return summary
