"""What each bench message carries: DBC names, required signals with units, checks.

The PC side and the emulators address messages only through these names; the bench
checks (:func:`check_bench`) verify once, before any loop starts, that the DBC
provides every message and signal the configured bench needs, with the expected
unit, E2E protection, sender and a value range covering the model's physical range.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from hilbench.errors import DbcError
from hilbench.protocol.busload import BusLoad, bus_load
from hilbench.protocol.dbc import BenchDbc

__all__ = [
    "TRAIN_CMD",
    "AIR_FORCE",
    "axle_speed",
    "ebrake",
    "load",
    "valve_test",
    "sim_pressure",
    "demand",
    "ebrake_demand",
    "status",
    "air_force_message",
    "REQUIRED_SIGNALS",
    "BenchLayout",
    "PhysicalRange",
    "check_bench",
    "check_ranges",
    "active_messages",
    "active_bus_load",
]

TRAIN_CMD = "PC_TrainCmd"
AIR_FORCE = ("BCU_AirForce_A", "BCU_AirForce_B")


def axle_speed(bogie: int) -> str:
    return f"PC_AxleSpeed_B{bogie}"


def ebrake(car: int) -> str:
    return f"PC_EBrake_C{car}"


def load(car: int) -> str:
    return f"PC_Load_C{car}"


def valve_test(bogie: int) -> str:
    return f"PC_ValveTest_B{bogie}"


def sim_pressure(bogie: int) -> str:
    return f"PC_SimPressure_B{bogie}"


def demand(bogie: int) -> str:
    return f"BCU{bogie}_Demand"


def ebrake_demand(car: int) -> str:
    return f"BCU_EBrakeDemand_C{car}"


def status(bogie: int) -> str:
    return f"BCU{bogie}_Status"


def air_force_message(bogie: int) -> str:
    return AIR_FORCE[(bogie - 1) // 3]


_AXLE = {"Axle1Speed": "m/s", "Axle2Speed": "m/s", "RefSpeed": "m/s"}
_STATUS = {
    "V1Pressure": "kPa",
    "BcPressure": "kPa",
    "BcTarget": "kPa",
    "InletValve": "",
    "ExhaustValve": "",
    "Wsp": "",
    "Faults": "",
    "Cycle": "",
}

REQUIRED_SIGNALS: dict[str, dict[str, str]] = {
    TRAIN_CMD: {"Mode": "", "LoadCase": "", "BrakeDemand": "m/s2", "Cycle": "", "Blended": ""},
    **{axle_speed(b): _AXLE for b in range(1, 7)},
    **{ebrake(k): {"Achieved": "N", "Available": "N"} for k in range(1, 4)},
    **{load(k): {"AirSpringPressure": "kPa"} for k in range(1, 4)},
    **{valve_test(b): {"Period": "s", "OnTime": "s", "Valve": ""} for b in range(1, 7)},
    **{sim_pressure(b): {"V1Pressure": "kPa", "BcPressure": "kPa"} for b in range(1, 7)},
    **{demand(b): {"ForceDemand": "N", "AdhesionCap": "N", "ElectricOk": ""} for b in range(1, 7)},
    AIR_FORCE[0]: {f"AirForce_B{b}": "N" for b in (1, 2, 3)},
    AIR_FORCE[1]: {f"AirForce_B{b}": "N" for b in (4, 5, 6)},
    **{ebrake_demand(k): {"EBrakeDemand": "N"} for k in range(1, 4)},
    **{status(b): _STATUS for b in range(1, 7)},
}


@dataclass(frozen=True, slots=True, kw_only=True)
class BenchLayout:
    """Which messages a configured bench uses (everything 1-based like the DBC)."""

    motor_cars: tuple[int, ...]
    """Cars with an electric brake (default Mc–T–Mc: 1 and 3)."""
    blending_master: str = "BCU1"
    controller_only: tuple[int, ...] = ()
    valve_test: bool = False
    command_message: str | None = None
    """Driver brake-controller message when the command comes from the bus."""
    command_signals: tuple[str, ...] = ()
    cycle_s: float = 0.010

    def required(self) -> list[str]:
        names = [
            TRAIN_CMD,
            *(axle_speed(b) for b in range(1, 7)),
            *(load(k) for k in range(1, 4)),
            *(ebrake(k) for k in self.motor_cars),
            *(demand(b) for b in range(1, 7)),
            *AIR_FORCE,
            *(ebrake_demand(k) for k in self.motor_cars),
            *(status(b) for b in range(1, 7)),
        ]
        names += [valve_test(b) for b in range(1, 7)]
        names += [sim_pressure(b) for b in self.controller_only]
        return names

    def active(self) -> list[str]:
        """Messages on the bus in a session of this bench (valve-test frames only when testing)."""
        names = [n for n in self.required() if self.valve_test or not n.startswith("PC_ValveTest")]
        if self.command_message:
            names.append(self.command_message)
        return names


def _sender_ok(dbc: BenchDbc, name: str, layout: BenchLayout) -> str | None:
    info = dbc.message(name)
    if name.startswith("PC_"):
        want = "PC"
    elif name in AIR_FORCE or name.startswith("BCU_EBrakeDemand"):
        want = layout.blending_master
    else:
        want = name.split("_", 1)[0]
    if want not in info.senders:
        return f"message {name}: sender {want} not among its transmitters ({', '.join(info.senders)})"
    return None


def check_bench(dbc: BenchDbc, layout: BenchLayout) -> None:
    """Every message/signal the bench needs exists with its unit, E2E, sender and cycle time.

    :raises DbcError: one line naming the DBC, the message and the signal.
    """
    for name in layout.required():
        if name not in dbc.messages:
            raise DbcError(f"{dbc.path}: DBC lacks message {name} (required by the bench)")
        info = dbc.messages[name]
        for sig, unit in REQUIRED_SIGNALS[name].items():
            if sig not in info.signals:
                raise DbcError(f"{dbc.path}: DBC lacks signal {sig} in message {name}")
            got = info.units[info.index(sig)]
            if got != unit:
                raise DbcError(f"{dbc.path}: message {name}: signal {sig}: expected unit {unit!r}, got {got!r}")
        if not info.protected:
            raise DbcError(f"{dbc.path}: message {name}: safety-relevant but has no E2E data ID (HbDataId)")
        if info.cycle_s <= 0:
            raise DbcError(f"{dbc.path}: message {name}: expected a GenMsgCycleTime > 0")
        k = info.cycle_s / layout.cycle_s
        if abs(k - round(k)) > 1e-9 or round(k) < 1:
            raise DbcError(
                f"{dbc.path}: message {name}: cycle time {info.cycle_s * 1e3:g} ms is not a multiple "
                f"of the bench cycle {layout.cycle_s * 1e3:g} ms"
            )
        problem = _sender_ok(dbc, name, layout)
        if problem:
            raise DbcError(f"{dbc.path}: {problem}")


@dataclass(frozen=True, slots=True)
class PhysicalRange:
    """A model quantity a signal must be able to carry (in the signal's DBC unit)."""

    message: str
    signal: str
    low: float
    high: float
    what: str


def check_ranges(dbc: BenchDbc, ranges: Iterable[PhysicalRange]) -> None:
    """Each signal's DBC [min|max] covers the model's physical range.

    :raises DbcError: naming the message, signal, both ranges and the model quantity.
    """
    for r in ranges:
        info = dbc.message(r.message)
        i = info.index(r.signal)
        lo, hi = info.minimum[i], info.maximum[i]
        if r.low < lo - 1e-9 or r.high > hi + 1e-9:
            unit = info.units[i]
            raise DbcError(
                f"{dbc.path}: message {r.message}: signal {r.signal}: range [{lo:g}, {hi:g}] {unit} "
                f"does not cover {r.what} [{r.low:g}, {r.high:g}] {unit}"
            )


def active_messages(dbc: BenchDbc, names: Sequence[str]) -> list[tuple[int, float, bool]]:
    return [(dbc.messages[n].dlc, dbc.messages[n].cycle_s, False) for n in names]


def active_bus_load(dbc: BenchDbc, layout: BenchLayout, bitrate: int) -> BusLoad:
    """Worst-case load of the messages a session of ``layout`` puts on the bus."""
    return bus_load(active_messages(dbc, layout.active()), bitrate)
