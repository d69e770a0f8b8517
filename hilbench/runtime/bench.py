"""Load and check everything a CAN session needs, before any bus is opened.

:func:`load_bench` reads the config sections (``bus``, ``train``, ``ep_brake``,
``control``), loads the DBC once and runs every bench check: config nodes and
messages against the DBC, required messages/signals/units/E2E/senders, signal value
ranges against the physical ranges of the model, and the controller cycle against
the bus cycle.  Every problem is one line naming the file (and key).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hilbench.config.resolved import ResolvedConfig, resolve_config
from hilbench.control import BrakeChain, ControlParams, pack_control
from hilbench.errors import ConfigError
from hilbench.physics.pneumatic_params import EpBrakeParams
from hilbench.physics.train_params import TrainParams
from hilbench.protocol import layout as lay
from hilbench.protocol.busload import BusLoad
from hilbench.protocol.dbc import BenchDbc, load_bench_dbc
from hilbench.system import brake_chain, load_system
from hilbench.transport.config import BCU_NAMES, BusConfig, BusSetup, load_bus_setup
from hilbench.units import G_M_S2, P_ATM_PA

__all__ = ["Bench", "load_bench", "physical_ranges"]


@dataclass(frozen=True, slots=True)
class Bench:
    resolved: ResolvedConfig
    setup: BusSetup
    dbc: BenchDbc
    train: TrainParams
    ep: EpBrakeParams
    control: ControlParams
    chain: BrakeChain
    control_p: np.ndarray
    layout: lay.BenchLayout

    @property
    def bus(self) -> BusConfig:
        return self.setup.config

    @property
    def motor_cars(self) -> tuple[int, ...]:
        return self.layout.motor_cars

    def bus_load(self) -> BusLoad:
        return lay.active_bus_load(self.dbc, self.layout, self.bus.bitrate)


def physical_ranges(
    train: TrainParams,
    chain: BrakeChain,
    ep: EpBrakeParams,
    control: ControlParams,
    motor: tuple[int, ...],
    max_speed_m_s: float | None,
) -> list[lay.PhysicalRange]:
    """What the model can put into each signal (in the DBC units: kPa gauge, N, m/s, m/s²)."""
    supply_kpa = (max(ep.supply.initial_pressure_pa, ep.supply.main_pipe_pressure_pa or 0.0) - P_ATM_PA) / 1e3
    out = []
    for b in range(1, 7):
        for sig in ("V1Pressure", "BcPressure"):
            out.append(lay.PhysicalRange(lay.status(b), sig, 0.0, supply_kpa, "the supply pressure"))
        out.append(
            lay.PhysicalRange(
                lay.status(b), "BcTarget", 0.0, control.pressure.bc_max_kpa_g, "control.pressure.bc_max_kpa_g"
            )
        )
    a_max = max(control.demand.emergency_decel_m_s2, control.demand.service_decel_max_m_s2)
    rho = max(control.load.rotating_mass_factor_motor, control.load.rotating_mass_factor_trailer)
    for k in range(1, 4):
        car = chain.cars[k - 1]
        m3 = car.mass_aw3_kg
        force = (1.0 + rho) * m3 * a_max / 2.0
        cap = control.blending.design_adhesion * m3 * G_M_S2 / 2.0
        spring = (car.air_spring_aw3_pa - P_ATM_PA) / 1e3
        out.append(lay.PhysicalRange(lay.load(k), "AirSpringPressure", 0.0, spring, f"car {k} AW3 air-spring pressure"))
        for b in (2 * k - 1, 2 * k):
            out.append(lay.PhysicalRange(lay.demand(b), "ForceDemand", 0.0, force, f"bogie {b} AW3 maximum demand"))
            out.append(lay.PhysicalRange(lay.demand(b), "AdhesionCap", 0.0, cap, f"bogie {b} AW3 adhesion cap"))
            out.append(
                lay.PhysicalRange(
                    lay.air_force_message(b), f"AirForce_B{b}", 0.0, force, f"bogie {b} AW3 maximum demand"
                )
            )
    for k in motor:
        eb = train.car(k - 1).electric_brake
        if eb is None:
            raise ConfigError(
                f"train.formation[{k - 1}]: car {k} is a motor car but its car type has no electric_brake"
            )
        for sig in ("Achieved", "Available"):
            out.append(lay.PhysicalRange(lay.ebrake(k), sig, 0.0, eb.max_force_n, f"car {k} electric brake F_e0"))
        out.append(
            lay.PhysicalRange(lay.ebrake_demand(k), "EBrakeDemand", 0.0, eb.max_force_n, f"car {k} electric brake F_e0")
        )
    out.append(lay.PhysicalRange(lay.TRAIN_CMD, "BrakeDemand", 0.0, a_max, "the emergency/service deceleration"))
    if max_speed_m_s is not None:
        for b in range(1, 7):
            for sig in ("Axle1Speed", "Axle2Speed", "RefSpeed"):
                out.append(lay.PhysicalRange(lay.axle_speed(b), sig, 0.0, max_speed_m_s, "the initial speed"))
    return out


def _check_command_source(setup: BusSetup, dbc: BenchDbc) -> None:
    cfg = setup.config
    if cfg.command_source != "bus":
        return
    name = cfg.command_message
    if name not in dbc.messages:
        raise setup.error("command_message", f"unknown message {name!r} (not in {dbc.path.name})")
    info = dbc.messages[name]
    for key in ("command_mode_signal", "command_demand_signal"):
        sig = getattr(cfg, key)
        if sig not in info.signals:
            raise setup.error(key, f"message {name} has no signal {sig!r} (it has: {', '.join(info.signals)})")
    if "PC" not in info.receivers:
        raise setup.error("command_message", f"message {name} is not received by node PC in {dbc.path.name}")


def load_bench(config_path: str | Path, *, valve_test: bool = False, max_speed_m_s: float | None = None) -> Bench:
    """Everything for a session, checked.

    :raises ConfigError: bad config (one line ``FILE: key: ...``).
    :raises DbcError: DBC unreadable or not matching the bench.
    """
    path = Path(config_path)
    resolved = resolve_config(path)
    setup = load_bus_setup(path)
    system = load_system(path)
    train, ep, control = system.train, system.ep_brake, system.control
    cfg = setup.config
    if abs(control.cycle_s - cfg.cycle_s) > 1e-12:
        raise setup.error(
            "cycle_s", f"expected the controller cycle control.cycle_s = {control.cycle_s} s, got {cfg.cycle_s}"
        )
    dbc = load_bench_dbc(setup.dbc_path)
    for node in (*cfg.nodes, cfg.blending_master, *cfg.controller_only):
        if node not in dbc.nodes:
            raise setup.error("nodes", f"node {node!r} is not in {dbc.path.name} (nodes: {' '.join(dbc.nodes)})")
    _check_command_source(setup, dbc)
    for name in cfg.freshness_cycles:
        if name not in dbc.messages or dbc.messages[name].cycle_s <= 0:
            raise setup.error("freshness_cycles", f"{name!r}: expected a cyclic message of {dbc.path.name}")
    chain = brake_chain(system)
    motor = tuple(k + 1 for k, car in enumerate(chain.cars) if car.is_motor)
    layout = lay.BenchLayout(
        motor_cars=motor,
        blending_master=cfg.blending_master,
        controller_only=tuple(BCU_NAMES.index(b) + 1 for b in cfg.controller_only),
        valve_test=valve_test,
        cycle_s=cfg.cycle_s,
        command_message=cfg.command_message if cfg.command_source == "bus" else None,
    )
    lay.check_bench(dbc, layout)
    lay.check_ranges(dbc, physical_ranges(train, chain, ep, control, motor, max_speed_m_s))
    try:
        control_p = pack_control(control, chain)
    except ValueError as e:
        raise ConfigError(f"{path}: control: {e}") from None
    return Bench(
        resolved=resolved,
        setup=setup,
        dbc=dbc,
        train=train,
        ep=ep,
        control=control,
        chain=chain,
        control_p=control_p,
        layout=layout,
    )
