"""One configuration file → the train, the six EP brakes and the six BCUs, packed for the kernels.

This is the only place where the subsystems meet.  The BCUs are configured from their own
parameter sheet (``control.bcu_sheet``, :mod:`hilbench.control.sheet`), never from the train
model: the plant keeps its actual values (shoe μ(v) and its level, efficiency, return spring,
the electric drive's achieved-vs-reported force) and the BCUs know only their design values,
as on a real train (physics.md §5.1).  :func:`plant_chain` is the chain of a BCU that knows its
train exactly (for comparison: :func:`gain_ratios`, tests).  ``hilbench sim``, the CAN
emulators and the PC side of ``hilbench run`` all build their kernels from here.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from hilbench.config.loader import Origins, build, load_yaml
from hilbench.config.resolved import check_sections
from hilbench.control.brake_chain import BogieRigging, BrakeChain, CarLoad
from hilbench.control.pack import pack_control
from hilbench.control.params import ControlParams
from hilbench.physics.pneumatic_params import EpBrakeParams
from hilbench.physics.pneumatics import pack_ep
from hilbench.physics.train_pack import pack_train
from hilbench.physics.train_params import Track, TrainParams
from hilbench.units import G_M_S2, P_ATM_PA

__all__ = [
    "NOMINAL_SHOE_SPEED_KMH",
    "PackedSystem",
    "SystemParams",
    "brake_chain",
    "gain_ratios",
    "load_system",
    "pack_system",
    "plant_chain",
    "working_stroke_force_n",
]

Array = npt.NDArray[np.float64]

NOMINAL_SHOE_SPEED_KMH = 40.0
"""Speed at which :func:`plant_chain` reads the nominal shoe μ off the train's actual μ_s(v)
table (with the table's slope between 0 and this speed as its speed correction), and at which
:func:`gain_ratios` compares plant and sheet."""


@dataclass(frozen=True, slots=True, kw_only=True)
class SystemParams:
    """The sections of one configuration file that the physics and the BCUs use."""

    train: TrainParams
    ep_brake: EpBrakeParams
    control: ControlParams
    source: str = ""


def load_system(path: str | Path) -> SystemParams:
    """Load the ``train``, ``ep_brake`` and ``control`` sections of config ``path``.

    :raises ConfigError: one line naming the file and key path.
    """
    data, origins = load_yaml(path)
    check_sections(data, origins)
    sections: dict[str, Any] = {}
    for key, cls in (("train", TrainParams), ("ep_brake", EpBrakeParams), ("control", ControlParams)):
        if key not in data:
            raise origins.error(key, f"missing section (expected a mapping for {cls.__name__})")
        sections[key] = build(cls, data[key], key, origins)
    system = SystemParams(source=str(path), **sections)
    _check_cylinder(system, origins)
    try:
        brake_chain(system)
    except ValueError as e:
        raise origins.error("control.bcu_sheet", str(e)) from None
    return system


def working_stroke_force_n(ep: EpBrakeParams) -> float | None:
    """Return-spring force of the EP cylinder's piston at the working stroke (shoe contact):
    preload + stiffness × slack stroke (N); None without a piston."""
    pi = ep.brake_cylinder.piston
    if pi is None:
        return None
    return pi.return_spring_preload_n + pi.return_spring_stiffness_n_m * pi.slack_stroke_m


def _check_cylinder(system: SystemParams, origins: Origins) -> None:
    """The train's brake chain subtracts the piston's force at the working stroke (physics.md
    §1.6, §2.4): below it the piston is still in its slack stroke and no shoe force exists."""
    f_ws = working_stroke_force_n(system.ep_brake)
    pi = system.ep_brake.brake_cylinder.piston
    if f_ws is None or pi is None:
        return
    for name, car in system.train.car_types.items():
        key = f"train.car_types.{name}.brake"
        if abs(car.brake.return_spring_force_n - f_ws) > 1e-6 * max(f_ws, 1.0):
            raise origins.error(
                f"{key}.return_spring_force_n",
                f"expected the EP cylinder's piston force at the working stroke "
                f"(preload + stiffness × slack = {f_ws:g} N), got {car.brake.return_spring_force_n:g}",
            )
        if abs(car.brake.bc_piston_area_m2 - pi.piston_area_m2) > 1e-9:
            raise origins.error(
                f"{key}.bc_piston_area_m2",
                f"expected the EP cylinder's piston area ep_brake.brake_cylinder.piston."
                f"piston_area_m2 = {pi.piston_area_m2:g} m², got {car.brake.bc_piston_area_m2:g}",
            )


def _interp_mu(speeds_kmh: tuple[float, ...], mus: tuple[float, ...], v_kmh: float) -> float:
    return float(np.interp(v_kmh, np.asarray(speeds_kmh), np.asarray(mus)))


def brake_chain(system: SystemParams) -> BrakeChain:
    """The BCUs' view of the train: their parameter sheet, mapped onto the formation."""
    return system.control.bcu_sheet.chain(system.train.formation)


def plant_chain(train: TrainParams) -> BrakeChain:
    """The chain of a BCU that knows its train exactly: rigging, masses and load-weighing
    points from the plant's actual values (μ_s(v) × friction level read at
    NOMINAL_SHOE_SPEED_KMH, efficiency, return spring, achieved-per-reported electric force)."""
    cars, bogies = [], []
    ratio = 1.0
    for k in range(len(train.formation)):
        car = train.car(k)
        sec = car.secondary
        area = 2.0 * sec.air_springs_per_bogie * sec.air_spring_effective_area_m2
        frames_wheelsets = 2.0 * car.bogie.frame_mass_kg + 4.0 * car.bogie.wheelset_mass_kg
        m0 = car.body.for_load_case("AW0").mass_kg
        m3 = car.body.for_load_case("AW3").mass_kg
        cars.append(
            CarLoad(
                is_motor=car.motored,
                mass_aw0_kg=m0 + frames_wheelsets,
                mass_aw3_kg=m3 + frames_wheelsets,
                air_spring_aw0_pa=P_ATM_PA + m0 * G_M_S2 / area,
                air_spring_aw3_pa=P_ATM_PA + m3 * G_M_S2 / area,
            )
        )
        if car.motored and car.electric_brake is not None:
            ratio = car.electric_brake.achieved_per_reported
        br = car.brake
        rw = car.bogie.wheel_radius_m
        mu_nom = br.friction_level * _interp_mu(br.friction_speed_kmh, br.friction_coefficient, NOMINAL_SHOE_SPEED_KMH)
        mu_0 = br.friction_level * _interp_mu(br.friction_speed_kmh, br.friction_coefficient, 0.0)
        rig = BogieRigging(
            piston_area_m2=br.bc_piston_area_m2,
            return_spring_n=br.return_spring_force_n,
            lever_ratio=br.lever_ratio,
            lever_efficiency=br.lever_efficiency,
            shoe_mu=mu_nom,
            shoe_mu_speed_kmh=NOMINAL_SHOE_SPEED_KMH,
            shoe_mu_slope_per_kmh=(mu_nom - mu_0) / NOMINAL_SHOE_SPEED_KMH,
            brake_radius_m=br.friction_radius_m if br.friction_radius_m is not None else rw,
            wheel_radius_m=rw,
            units_per_wheelset=br.units_per_wheelset,
        )
        bogies += [rig, rig]
    return BrakeChain(cars=tuple(cars), bogies=tuple(bogies), ebrake_rail_per_reported=ratio)


def gain_ratios(system: SystemParams) -> list[tuple[float, float, float]]:
    """Per bogie: (plant force gain ÷ sheet force gain at NOMINAL_SHOE_SPEED_KMH, plant return
    spring N, sheet return spring N).  Force gain G: rail force per net cylinder force,
    F = G·[(p − p_a)·A_p − F_rs]₊; a ratio of 1.00 is a BCU that knows its train exactly."""
    sheet, plant = brake_chain(system), plant_chain(system.train)
    v = NOMINAL_SHOE_SPEED_KMH
    out = []
    for s, p in zip(sheet.bogies, plant.bogies):
        g_s = s.force_gain * (1.0 + s.shoe_mu_slope_per_kmh / s.shoe_mu * (v - s.shoe_mu_speed_kmh))
        out.append((p.force_gain / g_s, p.return_spring_n, s.return_spring_n))
    return out


@dataclass(frozen=True, slots=True)
class PackedSystem:
    """Flat parameter vectors of the three kernel families."""

    p_train: Array
    p_ep: Array
    p_control: Array
    n_units: int


def pack_system(
    system: SystemParams,
    load_case: str,
    track: Track,
    step_s: float,
    n_units: int = 6,
    units_per_reservoir: int | None = None,
) -> PackedSystem:
    """Pack train (load case, track, step), ``n_units`` EP brakes and the BCUs."""
    upr = system.ep_brake.supply.units_sharing if units_per_reservoir is None else units_per_reservoir
    return PackedSystem(
        p_train=pack_train(system.train, load_case, track, step_s=step_s),
        p_ep=pack_ep(system.ep_brake, n_units, upr),
        p_control=pack_control(system.control, brake_chain(system)),
        n_units=n_units,
    )
