"""Typed, frozen parameters of the three-car train model (config section ``train``).

Symbols follow physics.md §0/§1 (Hc, Hb, Hbc, Hcp, Lc, lb, Rw, Rbr, Rebr).  Every field
carries its unit in the name and a source tag ([S#]/[M]/[G]) in its metadata; the
values live in ``configs/train_mc_t_mc.yaml`` (sourced) and ``configs/placeholders.yaml``
(every [G] value).  Unphysical values (negative mass, zero wheelbase, ...) are refused
by the bounds or by ``__post_init__`` at load time.

Suspension and brake-rigging values are *per element* as in the sources (per axle box,
per air spring, per damper, per brake unit); :func:`hilbench.physics.train_pack.pack_train`
turns them into per-wheelset / per-bogie totals.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from hilbench.config.loader import param

__all__ = [
    "LOAD_CASES",
    "N_CARS",
    "AdhesionParams",
    "BodyLoadParams",
    "BodyParams",
    "BogieParams",
    "BrakeRiggingParams",
    "CarGeometryParams",
    "CarTypeParams",
    "CouplerParams",
    "DriveParams",
    "ElectricBrakeParams",
    "LoadCase",
    "PrimaryParams",
    "ResistanceParams",
    "SecondaryParams",
    "Track",
    "TrainParams",
]

LoadCase = Literal["AW0", "AW1", "AW2", "AW3"]
LOAD_CASES: tuple[str, ...] = ("AW0", "AW1", "AW2", "AW3")
N_CARS = 3
"""Cars per unit; fixed by the subsystem contract (6 bogies, 12 axles)."""
MAX_MU_POINTS = 8
"""Maximum number of points of a shoe/pad μ(v) table (fixed-size slot in ``p``)."""


@dataclass(frozen=True, slots=True, kw_only=True)
class BodyLoadParams:
    """Car-body mass properties for one load case (payload rides on the body)."""

    mass_kg: float = param(unit="kg", gt=0, doc="car-body mass m_c incl. payload")
    pitch_inertia_kg_m2: float = param(unit="kg·m²", gt=0, doc="J_c about the body CG")
    cg_height_m: float = param(unit="m", gt=0, lt=5, doc="Hc above rail top")


@dataclass(frozen=True, slots=True, kw_only=True)
class BodyParams:
    """Car body per load case AW0 (empty) .. AW3 (crush load)."""

    aw0: BodyLoadParams
    aw1: BodyLoadParams
    aw2: BodyLoadParams
    aw3: BodyLoadParams

    def __post_init__(self) -> None:
        cases = (self.aw0, self.aw1, self.aw2, self.aw3)
        for i in range(1, 4):
            if cases[i].mass_kg < cases[i - 1].mass_kg:
                raise ValueError(
                    f"aw{i}.mass_kg: expected >= aw{i - 1}.mass_kg ({cases[i - 1].mass_kg:g} kg), "
                    f"got {cases[i].mass_kg:g}"
                )

    def for_load_case(self, load_case: str) -> BodyLoadParams:
        if load_case not in LOAD_CASES:
            raise ValueError(f"load_case: expected one of {', '.join(LOAD_CASES)}, got {load_case!r}")
        return (self.aw0, self.aw1, self.aw2, self.aw3)[LOAD_CASES.index(load_case)]


@dataclass(frozen=True, slots=True, kw_only=True)
class BogieParams:
    """Bogie frame and wheelsets (both bogies of a car type are equal)."""

    frame_mass_kg: float = param(unit="kg", gt=0)
    frame_pitch_inertia_kg_m2: float = param(unit="kg·m²", gt=0)
    frame_cg_height_m: float = param(unit="m", gt=0, lt=2, doc="Hb")
    half_wheelbase_m: float = param(unit="m", gt=0, lt=3, doc="lb")
    wheelset_mass_kg: float = param(unit="kg", gt=0)
    wheelset_spin_inertia_kg_m2: float = param(unit="kg·m²", gt=0, doc="J_w")
    wheel_radius_m: float = param(unit="m", gt=0.2, lt=0.7, doc="Rw = rolling radius = axle height")


@dataclass(frozen=True, slots=True, kw_only=True)
class CarGeometryParams:
    bogie_half_distance_m: float = param(unit="m", gt=0, lt=15, doc="Lc")
    traction_link_height_front_m: float = param(unit="m", ge=0, lt=2, doc="Hbc_1 (front bogie)")
    traction_link_height_rear_m: float = param(unit="m", ge=0, lt=2, doc="Hbc_2 (rear bogie)")
    coupler_height_m: float = param(unit="m", gt=0, lt=2, doc="Hcp")


@dataclass(frozen=True, slots=True, kw_only=True)
class PrimaryParams:
    """Primary suspension, per axle box (two boxes per wheelset)."""

    long_stiffness_n_m: float = param(unit="N/m", gt=0)
    long_damping_n_s_m: float = param(unit="N·s/m", ge=0)
    vert_stiffness_n_m: float = param(unit="N/m", gt=0)
    vert_damping_n_s_m: float = param(unit="N·s/m", ge=0)
    boxes_per_wheelset: int = param(2, unit="1", ge=1, le=4)


@dataclass(frozen=True, slots=True, kw_only=True)
class SecondaryParams:
    """Secondary suspension per bogie: air springs, vertical dampers, traction rod."""

    air_springs_per_bogie: int = param(2, unit="1", ge=1, le=4)
    air_spring_vert_stiffness_n_m: float = param(unit="N/m", gt=0, doc="per air spring")
    air_spring_shear_stiffness_n_m: float = param(unit="N/m", ge=0, doc="per air spring (longitudinal)")
    air_spring_effective_area_m2: float = param(unit="m²", gt=0, lt=1, doc="per air spring (load signal)")
    vert_dampers_per_bogie: int = param(2, unit="1", ge=0, le=4)
    vert_damping_n_s_m: float = param(unit="N·s/m", ge=0, doc="per vertical damper")
    traction_rod_stiffness_n_m: float = param(unit="N/m", gt=0)
    traction_rod_damping_n_s_m: float = param(unit="N·s/m", ge=0)


@dataclass(frozen=True, slots=True, kw_only=True)
class BrakeRiggingParams:
    """Friction brake chain of one bogie (physics.md §1.6): p_bc → shoe force → torque."""

    bc_piston_area_m2: float = param(unit="m²", gt=0, lt=0.2, doc="A_p of one brake cylinder")
    return_spring_force_n: float = param(
        unit="N",
        ge=0,
        doc="F_rs: piston force at the working stroke (shoe contact); "
        "hilbench.system takes it from the EP cylinder's piston",
    )
    lever_ratio: float = param(unit="1", gt=0, le=20, doc="i_r")
    lever_efficiency: float = param(unit="1", gt=0, le=1, doc="η_r")
    units_per_wheelset: int = param(unit="1", ge=1, le=8, doc="n_u (one cylinder each)")
    friction_speed_kmh: tuple[float, ...] = param(unit="km/h", ge=0, le=300, doc="μ_s(v) table speeds")
    friction_coefficient: tuple[float, ...] = param(unit="1", gt=0, lt=1, doc="μ_s(v) table values")
    friction_radius_m: float | None = param(None, unit="m", gt=0, lt=0.7, doc="Rbr; null = Rw (tread)")
    friction_level: float = param(
        1.0, unit="1", gt=0.3, lt=2.0, doc="actual μ_s of this train's blocks relative to the μ_s(v) table"
    )

    def __post_init__(self) -> None:
        n = len(self.friction_speed_kmh)
        if not 1 <= n <= MAX_MU_POINTS:
            raise ValueError(f"friction_speed_kmh: expected 1..{MAX_MU_POINTS} points, got {n}")
        if len(self.friction_coefficient) != n:
            raise ValueError(
                f"friction_coefficient: expected {n} values (one per friction_speed_kmh), "
                f"got {len(self.friction_coefficient)}"
            )
        if any(b <= a for a, b in zip(self.friction_speed_kmh, self.friction_speed_kmh[1:])):
            raise ValueError("friction_speed_kmh: expected strictly increasing speeds")


@dataclass(frozen=True, slots=True, kw_only=True)
class DriveParams:
    """Traction motors (one per axle) as rotating inertia on the wheelset."""

    rotor_inertia_kg_m2: float = param(unit="kg·m²", ge=0)
    gear_ratio: float = param(unit="1", gt=0, le=20, doc="i_g")


@dataclass(frozen=True, slots=True, kw_only=True)
class ElectricBrakeParams:
    """Electric brake actuator of one motor car (physics.md §1.6)."""

    dead_time_s: float = param(unit="s", ge=0, le=2)
    lag_s: float = param(unit="s", gt=0, le=5, doc="first-order time constant T_e")
    max_force_n: float = param(unit="N", gt=0, doc="F_e0 per motor car at the rail")
    max_power_w: float = param(unit="W", gt=0, doc="P_e per motor car")
    fade_start_speed_kmh: float = param(unit="km/h", ge=0, le=60, doc="v_f1: full force above")
    fade_end_speed_kmh: float = param(unit="km/h", ge=0, le=60, doc="v_f0: zero force below")
    torque_radius_m: float | None = param(None, unit="m", gt=0, lt=1, doc="Rebr; null = Rw (force at rail)")
    achieved_per_reported: float = param(
        1.0,
        unit="1",
        gt=0.5,
        lt=2.0,
        doc="rail force per unit of the force the TCU reports (gear and "
        "estimation losses); the TCU controls its reported force",
    )

    def __post_init__(self) -> None:
        if self.fade_end_speed_kmh > self.fade_start_speed_kmh:
            raise ValueError(
                f"fade_end_speed_kmh: expected <= fade_start_speed_kmh ({self.fade_start_speed_kmh:g}), "
                f"got {self.fade_end_speed_kmh:g}"
            )


@dataclass(frozen=True, slots=True, kw_only=True)
class CarTypeParams:
    """One car type (e.g. Mc, T): body, bogies, suspension, brakes."""

    motored: bool
    body: BodyParams
    bogie: BogieParams
    geometry: CarGeometryParams
    primary: PrimaryParams
    secondary: SecondaryParams
    brake: BrakeRiggingParams
    drive: DriveParams | None = None
    electric_brake: ElectricBrakeParams | None = None

    def __post_init__(self) -> None:
        if self.motored and (self.drive is None or self.electric_brake is None):
            raise ValueError("motored: a motored car type needs 'drive' and 'electric_brake'")
        if self.geometry.bogie_half_distance_m <= self.bogie.half_wheelbase_m:
            raise ValueError(
                f"geometry.bogie_half_distance_m: expected > bogie.half_wheelbase_m "
                f"({self.bogie.half_wheelbase_m:g} m), got {self.geometry.bogie_half_distance_m:g}"
            )


@dataclass(frozen=True, slots=True, kw_only=True)
class CouplerParams:
    stiffness_n_m: float = param(unit="N/m", gt=0)
    damping_n_s_m: float = param(unit="N·s/m", ge=0)


@dataclass(frozen=True, slots=True, kw_only=True)
class ResistanceParams:
    """Davis running resistance of the whole unit, R = A + B·v + C·v² (v in m/s).

    A + B·v (rolling, bearings) acts as a torque on the wheelsets by static axle load, with
    its reaction on the bogie frame; C·v² (aerodynamic) acts on the car bodies, equal shares."""

    davis_a_n: float = param(unit="N", ge=0)
    davis_b_n_s_m: float = param(unit="N·s/m", ge=0)
    davis_c_n_s2_m2: float = param(unit="N·s²/m²", ge=0)


@dataclass(frozen=True, slots=True, kw_only=True)
class AdhesionParams:
    """Wheel–rail adhesion: Curtius–Kniffler limit (scaled per condition), Polach slide decay."""

    dry_scale: float = param(unit="1", gt=0, le=2, doc="factor on μ_CK for 'dry'")
    wet_scale: float = param(unit="1", gt=0, le=2, doc="factor on μ_CK for 'wet'")
    polach_a: float = param(unit="1", gt=0, le=1, doc="μ_k(∞)/μ0")
    polach_b_s_m: float = param(unit="s/m", ge=0, le=10, doc="slip-velocity decay rate")


@dataclass(frozen=True, slots=True, kw_only=True)
class TrainParams:
    """The whole unit: formation front→rear, car types, couplers, resistance, adhesion."""

    formation: tuple[str, ...]
    car_types: dict[str, CarTypeParams]
    coupler: CouplerParams
    resistance: ResistanceParams
    adhesion: AdhesionParams

    def __post_init__(self) -> None:
        if len(self.formation) != N_CARS:
            raise ValueError(f"formation: expected {N_CARS} car types (front to rear), got {len(self.formation)}")
        for i, name in enumerate(self.formation):
            if name not in self.car_types:
                raise ValueError(
                    f"formation[{i}]: unknown car type {name!r} (expected one of: {', '.join(self.car_types)})"
                )

    def car(self, k: int) -> CarTypeParams:
        """Parameters of car k (0-based, front to rear)."""
        return self.car_types[self.formation[k]]


@dataclass(frozen=True, slots=True, kw_only=True)
class Track:
    """Track conditions of a run: gradient (> 0 = uphill in the direction of travel) and adhesion."""

    gradient_permille: float = param(0.0, unit="‰", ge=-80, le=80)
    adhesion: Literal["dry", "wet"] | float = "dry"

    def __post_init__(self) -> None:
        if not isinstance(self.adhesion, str) and not 0.0 < float(self.adhesion) <= 1.0:
            raise ValueError(
                f"adhesion: expected 'dry', 'wet' or a friction coefficient in (0, 1], got {self.adhesion!r}"
            )
