"""One configuration file → the train, the six EP brakes and the six BCUs, packed for the kernels.

This is the only place where the subsystems meet: the BCU is configured with the train's
brake rigging and load-weighing points (:class:`~hilbench.control.brake_chain.BrakeChain`),
exactly as a real BCU's parameter sheet is filled from the vehicle data.  ``hilbench sim``,
the CAN emulators and the PC side of ``hilbench run`` all build their kernels from here.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from hilbench.config.loader import build, load_yaml
from hilbench.config.resolved import check_sections
from hilbench.control.brake_chain import BogieRigging, BrakeChain, CarLoad
from hilbench.control.pack import pack_control
from hilbench.control.params import ControlParams
from hilbench.physics.pneumatic_params import EpBrakeParams
from hilbench.physics.pneumatics import pack_ep
from hilbench.physics.train_params import Track, TrainParams
from hilbench.physics.train_pack import pack_train
from hilbench.units import G_M_S2, P_ATM_PA

__all__ = ["SystemParams", "load_system", "brake_chain", "PackedSystem", "pack_system", "NOMINAL_SHOE_SPEED_KMH"]

Array = npt.NDArray[np.float64]

NOMINAL_SHOE_SPEED_KMH = 40.0
"""Speed at which the BCU's nominal shoe μ is read off the train's μ_s(v) table.  The BCU
corrects its target pressure with the table's slope between 0 and this speed (a linear
μ_s(v), as BCUs with a speed-dependent pressure correction do); the train model uses the
full μ_s(v) table."""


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
    sections = {}
    for key, cls in (("train", TrainParams), ("ep_brake", EpBrakeParams), ("control", ControlParams)):
        if key not in data:
            raise origins.error(key, f"missing section (expected a mapping for {cls.__name__})")
        sections[key] = build(cls, data[key], key, origins)
    return SystemParams(source=str(path), **sections)


def _interp_mu(speeds_kmh: tuple[float, ...], mus: tuple[float, ...], v_kmh: float) -> float:
    return float(np.interp(v_kmh, np.asarray(speeds_kmh), np.asarray(mus)))


def brake_chain(train: TrainParams) -> BrakeChain:
    """The BCUs' view of the train: rigging per bogie, load-weighing points per car."""
    cars, bogies = [], []
    for k in range(len(train.formation)):
        car = train.car(k)
        sec = car.secondary
        area = 2.0 * sec.air_springs_per_bogie * sec.air_spring_effective_area_m2
        frames_wheelsets = 2.0 * car.bogie.frame_mass_kg + 4.0 * car.bogie.wheelset_mass_kg
        m0 = car.body.for_load_case("AW0").mass_kg
        m3 = car.body.for_load_case("AW3").mass_kg
        cars.append(CarLoad(
            is_motor=car.motored,
            mass_aw0_kg=m0 + frames_wheelsets,
            mass_aw3_kg=m3 + frames_wheelsets,
            air_spring_aw0_pa=P_ATM_PA + m0 * G_M_S2 / area,
            air_spring_aw3_pa=P_ATM_PA + m3 * G_M_S2 / area,
        ))
        br = car.brake
        rw = car.bogie.wheel_radius_m
        rig = BogieRigging(
            piston_area_m2=br.bc_piston_area_m2,
            return_spring_n=br.return_spring_force_n,
            lever_ratio=br.lever_ratio,
            lever_efficiency=br.lever_efficiency,
            shoe_mu=_interp_mu(br.friction_speed_kmh, br.friction_coefficient, NOMINAL_SHOE_SPEED_KMH),
            shoe_mu_speed_kmh=NOMINAL_SHOE_SPEED_KMH,
            shoe_mu_slope_per_kmh=(_interp_mu(br.friction_speed_kmh, br.friction_coefficient, NOMINAL_SHOE_SPEED_KMH)
                                   - _interp_mu(br.friction_speed_kmh, br.friction_coefficient, 0.0))
            / NOMINAL_SHOE_SPEED_KMH,
            brake_radius_m=br.friction_radius_m if br.friction_radius_m is not None else rw,
            wheel_radius_m=rw,
            units_per_wheelset=br.units_per_wheelset,
        )
        bogies += [rig, rig]
    return BrakeChain(cars=tuple(cars), bogies=tuple(bogies))


@dataclass(frozen=True, slots=True)
class PackedSystem:
    """Flat parameter vectors of the three kernel families."""

    p_train: Array
    p_ep: Array
    p_control: Array
    n_units: int


def pack_system(system: SystemParams, load_case: str, track: Track, step_s: float,
                n_units: int = 6, units_per_reservoir: int | None = None) -> PackedSystem:
    """Pack train (load case, track, step), ``n_units`` EP brakes and the BCUs."""
    upr = system.ep_brake.supply.units_sharing if units_per_reservoir is None else units_per_reservoir
    return PackedSystem(
        p_train=pack_train(system.train, load_case, track, step_s=step_s),
        p_ep=pack_ep(system.ep_brake, n_units, upr),
        p_control=pack_control(system.control, brake_chain(system.train)),
        n_units=n_units,
    )
