"""The live view's link to a running session (outside the real-time path).

The loop calls :meth:`LiveLink.on_cycle` once per cycle: every ``every_cycles`` it stores a
:class:`~hilbench.report.live.LiveSnapshot` reference in the slot (no lock, no I/O) — the
viewer thread renders it at a few Hz.  Operator keys (release, brake steps B1..B7, emergency,
stop) arrive from the viewer thread through a queue that the loop drains at a fixed point of
its cycle; the brake command then comes from the operator, as from a driver's brake
controller, instead of the scenario profile.
"""

from __future__ import annotations

import queue
import sys
from collections.abc import Callable
from typing import IO, Any

import numpy as np

from hilbench.control.layout import MODE_EMERGENCY, MODE_RELEASE, MODE_SERVICE
from hilbench.physics import train as tr
from hilbench.report.live import KeyReader, LiveSnapshot, LiveView, LiveViewThread, OperatorCommand, SnapshotSlot
from hilbench.runtime.pc import S_TARGET as _S_TARGET
from hilbench.runtime.pc import S_WSP as _S_WSP
from hilbench.sim.recording import EV_INITIATED, EV_T_INIT, EV_X_INIT
from hilbench.units import P_ATM_PA

__all__ = ["LiveLink", "OperatorOverride"]

Command = Callable[[float], tuple[float, float, float]]


class OperatorOverride:
    """The scenario's command until the first operator action, then the operator's command."""

    def __init__(
        self, profile: Command, a_service_max_m_s2: float, service_steps: int, a_emergency_m_s2: float
    ) -> None:
        self.profile = profile
        self.a_max, self.steps, self.a_em = a_service_max_m_s2, service_steps, a_emergency_m_s2
        self.override: tuple[float, float] | None = None
        self.label = ""

    def apply(self, cmd: OperatorCommand) -> None:
        if cmd.action == "release":
            self.override = (float(MODE_RELEASE), 0.0)
        elif cmd.action == "brake_step":
            step = max(0, min(self.steps, cmd.step))
            self.override = (
                (float(MODE_SERVICE), step / self.steps * self.a_max) if step else (float(MODE_RELEASE), 0.0)
            )
        elif cmd.action == "emergency":
            self.override = (float(MODE_EMERGENCY), self.a_em)
        self.label = str(cmd)

    def __call__(self, t_s: float) -> tuple[float, float, float]:
        mode, demand, blended = self.profile(t_s)
        if self.override is None:
            return mode, demand, blended
        return self.override[0], self.override[1], blended if self.override[0] == MODE_SERVICE else 0.0


class LiveLink:
    """Snapshot slot + viewer thread + operator queue for one session."""

    def __init__(
        self,
        override: OperatorOverride,
        stop: Callable[[str], None],
        *,
        stream: IO[str] | None = None,
        keys: bool | None = None,
        every_cycles: int = 10,
    ) -> None:
        self.override = override
        self._stop = stop
        self.every = max(1, every_cycles)
        self.slot = SnapshotSlot()
        self.commands: queue.SimpleQueue[OperatorCommand] = queue.SimpleQueue()
        stream = stream or sys.stdout
        use_keys = sys.stdin.isatty() if keys is None else keys
        self.thread = LiveViewThread(
            self.slot, LiveView(stream), on_command=self.commands.put, keys=KeyReader(sys.stdin) if use_keys else None
        )
        self.alarms: tuple[str, ...] = ()

    def start(self) -> None:
        self.thread.start()

    def stop(self) -> None:
        self.thread.stop()

    def drain(self) -> None:
        """Apply queued operator commands (called by the loop at a fixed point of the cycle)."""
        while True:
            try:
                cmd = self.commands.get_nowait()
            except queue.Empty:
                return
            if cmd.action == "stop":
                self._stop("operator")
            else:
                self.override.apply(cmd)

    def on_cycle(
        self,
        k: int,
        pc: Any,
        lateness_s: float | None,
        overruns: int,
        frames_per_s: float | None,
        bus_errors: int,
        alarms: tuple[str, ...],
        lateness_p99_s: float | None = None,
    ) -> None:
        self.drain()
        if k % self.every:
            return
        y, st, ev = pc.y, pc.status, pc.ev
        initiated = ev[EV_INITIATED] != 0.0
        mode, demand, _ = pc.command
        label = self.override.label or (
            "EB" if mode == MODE_EMERGENCY else f"service {demand:.2f} m/s²" if mode == MODE_SERVICE else "release"
        )
        self.slot.put(
            LiveSnapshot(
                t_s=float(y[tr.Y_TIME]),
                speed_m_s=float(y[tr.Y_SPEED]),
                distance_m=float(y[tr.Y_DISTANCE]) - float(ev[EV_X_INIT]) if initiated else 0.0,
                t_init_s=float(ev[EV_T_INIT]) if initiated else None,
                command=label,
                bc_pressure_kpa=tuple(float(v) for v in (np.asarray(pc.bc_prev) - P_ATM_PA) / 1e3),
                bc_target_kpa=tuple(float(v) for v in st[:, _S_TARGET]),
                ebrake_force_kn=tuple(float(y[tr.Y_EBRAKE_ACHIEVED0 + c]) / 1e3 for c in range(tr.N_CARS)),
                ebrake_demand_kn=tuple(float(v) / 1e3 for v in pc.ebrake_cmd),
                wsp_active=tuple(bool(1 <= w <= 3) for w in st[:, _S_WSP]),
                alarms=alarms,
                lateness_s=lateness_s,
                lateness_p99_s=lateness_p99_s,
                overruns=overruns,
                frames_per_s=frames_per_s,
                bus_errors=bus_errors,
            )
        )
