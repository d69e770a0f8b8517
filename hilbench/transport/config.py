"""Config section ``bus`` (configs/bus.yaml): how the bench bus is opened and used.

The DBC is the source of truth for node names, IDs, cycle times and scaling; this
section only says how the bus is opened, which BCU is emulated or external, who is
the blending master, where the brake command comes from and what the safe state is.
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from hilbench.config.loader import Origins, build, load_yaml, param
from hilbench.errors import ConfigError
from hilbench.paths import DEFAULT_DBC
from hilbench.transport.guard import check_interface

__all__ = ["BCU_NAMES", "RealtimeConfig", "BusConfig", "BusSetup", "load_bus_setup"]

BCU_NAMES = tuple(f"BCU{i}" for i in range(1, 7))
NodeRole = Literal["emulated", "external"]


def _all_emulated() -> dict[str, NodeRole]:
    return {n: "emulated" for n in BCU_NAMES}


@dataclass(frozen=True, slots=True, kw_only=True)
class RealtimeConfig:
    """Optional real-time set-up of the PC loop (warning, not failure, when not permitted)."""

    cpu: int = param(-1, ge=-1, le=4095, doc="pin the loop to this CPU (-1: no affinity)")
    fifo_priority: int = param(0, ge=0, le=99, doc="SCHED_FIFO priority (0: keep the normal scheduler)")
    lock_memory: bool = param(False, doc="mlockall(MCL_CURRENT|MCL_FUTURE)")
    freeze_gc: bool = param(True, doc="gc.collect(); gc.freeze(); gc.disable() for the loop")


@dataclass(frozen=True, slots=True, kw_only=True)
class BusConfig:
    interface: str = param("virtual", doc="python-can interface name: virtual, socketcan, pcan, ...")
    channel: str = param("hilbench0", doc="channel: vcan0/can0 on SocketCAN, any name on the virtual bus")
    bitrate: int = param(500_000, unit="bit/s", ge=10_000, le=1_000_000)
    dbc: str = param("", doc="DBC path relative to the file that sets it; empty: the embedded dbc/hilbench.dbc")
    cycle_s: float = param(0.010, unit="s", gt=0.0, le=0.1, doc="controller/CAN cycle of the PC loop")
    mechanics_dt_s: float = param(0.001, unit="s", gt=0.0, le=0.01, doc="train-model step inside a cycle")
    stale_after_cycles: int = param(3, ge=1, le=100, doc="a message is stale after N of its cycle times")
    freshness_cycles: dict[str, int] = dataclasses.field(
        default_factory=dict,
        metadata={
            "doc": "per message: stale (and its node alarmed) after N of its cycle "
            "times; messages not listed use stale_after_cycles"
        },
    )
    e2e_max_delta_counter: int = param(
        3,
        ge=1,
        le=14,
        doc="E2E: accept a counter jump up to this (delta − 1 lost "
        "frames, AUTOSAR MaxDeltaCounter); beyond: out of sequence",
    )
    max_echo_lag_cycles: int = param(2, ge=0, le=100, doc="real time: BCU status may echo a cycle this old")
    lockstep_timeout_s: float = param(
        2.0, unit="s", gt=0.0, le=3600.0, doc="lock-step: wall time to wait for external BCUs"
    )
    nodes: dict[str, NodeRole] = dataclasses.field(
        default_factory=_all_emulated, metadata={"doc": "BCU1..BCU6: emulated (in this process) or external"}
    )
    controller_only: tuple[str, ...] = param((), doc="BCUs whose pneumatics the PC simulates (PC_SimPressure)")
    blending_master: str = param("BCU1", doc="the BCU that runs `blend` and sends the distribution")
    safe_state: Literal["emergency", "none"] = param("emergency", doc="reaction to a supervision alarm")
    safe_state_electric: Literal["hold_until_air", "drop"] = param(
        "hold_until_air",
        doc="emergency concept: the blending master keeps the electric brake (of the alarm and of the "
        "service stop it replaced) until the air, credited with bcu_sheet.air_credit_fraction, covers "
        "it (never below that service stop at the same speed; control.handover), or drops it at once",
    )
    command_source: Literal["scenario", "bus"] = param(
        "scenario", doc="brake command from the scenario or a bus message"
    )
    command_message: str = param("DRV_BrakeCtrl", doc="command_source bus: the driver brake controller's message")
    command_mode_signal: str = param("Mode")
    command_demand_signal: str = param("BrakeDemand")
    trace_format: Literal["log", "asc", "blf"] = param(
        "log", doc="CAN trace of a session: candump -L, Vector ASC or BLF"
    )
    flush_every_cycles: int = param(
        10,
        ge=1,
        le=1000,
        doc="trace and signals flushed to disk every N cycles (after SIGKILL at most the last N cycles are lost)",
    )
    max_bus_load: float = param(
        0.8,
        unit="1",
        gt=0.0,
        le=1.0,
        doc="bus load limit as a fraction of the bitrate: hilbench check fails (exit 2) when "
        "the worst-case load of the session's frame set (also with the valve test) "
        "exceeds it; a session alarms when the measured load over 100 ms exceeds it",
    )
    max_unknown_frames_per_s: float = param(
        50.0,
        unit="1/s",
        ge=0.0,
        le=1e6,
        doc="alarm when frames with IDs outside the DBC exceed this rate (a babbling node)",
    )
    allow_network_interface: bool = param(
        False, doc="opt-in for interfaces that bridge CAN over a network (udp_multicast, socketcand)"
    )
    guard_window_s: float = param(
        0.3,
        unit="s",
        ge=0.0,
        le=10.0,
        doc="live bus: listen this long before sending; refuse if another node "
        "already sends an ID of ours (--force skips)",
    )
    realtime: RealtimeConfig = dataclasses.field(default_factory=RealtimeConfig)

    def __post_init__(self) -> None:
        check_interface(self.interface, allow_network=self.allow_network_interface)
        for name in self.nodes:
            if name not in BCU_NAMES:
                raise ValueError(f"nodes: unknown node {name!r} (expected BCU1..BCU6)")
        for name in self.controller_only:
            if name not in BCU_NAMES:
                raise ValueError(f"controller_only: unknown node {name!r} (expected BCU1..BCU6)")
        if self.blending_master not in BCU_NAMES:
            raise ValueError(f"blending_master: unknown node {self.blending_master!r} (expected BCU1..BCU6)")
        for name, n in self.freshness_cycles.items():
            if type(n) is not int or not 1 <= n <= 100:  # bool is an int subclass: refused too
                raise ValueError(f"freshness_cycles: {name}: expected an integer 1..100, got {n!r}")
        ratio = self.cycle_s / self.mechanics_dt_s
        if abs(ratio - round(ratio)) > 1e-9:
            raise ValueError(
                f"cycle_s: expected a multiple of mechanics_dt_s {self.mechanics_dt_s}, got {self.cycle_s}"
            )
        if not re.fullmatch(r"[A-Za-z0-9_.:/\-]+", self.channel):
            raise ValueError(f"channel: expected an interface/channel name, got {self.channel!r}")

    def stale_cycles(self, message: str) -> int:
        """Freshness limit of ``message`` in its own cycle times."""
        return self.freshness_cycles.get(message, self.stale_after_cycles)

    @property
    def steps_per_cycle(self) -> int:
        return round(self.cycle_s / self.mechanics_dt_s)

    def role(self, bcu: str) -> str:
        return self.nodes.get(bcu, "emulated")

    @property
    def emulated(self) -> tuple[str, ...]:
        return tuple(b for b in BCU_NAMES if self.role(b) == "emulated")


@dataclass(frozen=True, slots=True)
class BusSetup:
    """The loaded ``bus`` section with its resolved DBC path and key origins."""

    config: BusConfig
    dbc_path: Path
    origins: Origins
    source: Path

    def error(self, key: str, msg: str) -> ConfigError:
        return self.origins.error(f"bus.{key}" if key else "bus", msg)


def load_bus_setup(path: str | Path) -> BusSetup:
    """Load section ``bus`` of config ``path``; a missing section means all defaults."""
    path = Path(path)
    data, origins = load_yaml(path)
    raw = data.get("bus", {})
    cfg = build(BusConfig, raw, "bus", origins)
    if cfg.dbc:
        dbc = Path(cfg.dbc)
        if not dbc.is_absolute():
            dbc = Path(origins.file_of("bus.dbc")).parent / dbc
    else:
        dbc = DEFAULT_DBC
    return BusSetup(config=cfg, dbc_path=dbc.resolve(), origins=origins, source=path)
