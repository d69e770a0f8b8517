"""Parameters of one EP brake unit (config section ``ep_brake``), physics.md §2.

Topology per unit: supply reservoir --inlet solenoid--> output chamber V1 (pressure
sensor) --tube orifice--> brake cylinder(s) V2; V1 --exhaust solenoid--> atmosphere.
Pressures are absolute Pa, temperatures K.  Every orifice is an ISO 6358 restriction
(sonic conductance C and critical pressure ratio b); it may be given as an effective
diameter with a discharge coefficient instead of C.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from hilbench.config.loader import param
from hilbench.errors import ConfigError
from hilbench.physics.ep_failsafe import FailSafeParams
from hilbench.units import P_ATM_PA

__all__ = [
    "R_AIR_J_KG_K",
    "GAMMA_AIR",
    "ISO_RHO0_KG_M3",
    "ISO_T0_K",
    "OrificeParams",
    "ValveParams",
    "SupplyParams",
    "ChamberParams",
    "PistonParams",
    "BrakeCylinderParams",
    "EpBrakeParams",
]

R_AIR_J_KG_K = 287.05
"""Specific gas constant of dry air [J/(kg·K)] [M]."""
GAMMA_AIR = 1.4
"""Ratio of specific heats of air [-] [M]."""
ISO_RHO0_KG_M3 = 1.185
"""ISO 6358 reference density [kg/m³] [S3]."""
ISO_T0_K = 293.15
"""ISO 6358 reference temperature [K] [S3]."""


def _st_venant_choked_constant() -> float:
    """C1 = √(γ/R·(2/(γ+1))^((γ+1)/(γ−1))) [√K·s/m], physics.md §2.1 (0.0404)."""
    g = GAMMA_AIR
    return math.sqrt(g / R_AIR_J_KG_K * (2.0 / (g + 1.0)) ** ((g + 1.0) / (g - 1.0)))


@dataclass(frozen=True, slots=True, kw_only=True)
class OrificeParams:
    """An ISO 6358 restriction: either ``sonic_conductance_m3_s_pa`` or
    ``diameter_m`` + ``discharge_coefficient`` (converted by equal choked flow
    with the St-Venant form: C = C_d·A·C1/(ρ0·√T0) ≈ 1.99e-3·C_d·A)."""

    diameter_m: float | None = param(None, unit="m", gt=0.0, doc="effective diameter")
    discharge_coefficient: float | None = param(None, unit="-", gt=0.0, le=1.0)
    sonic_conductance_m3_s_pa: float | None = param(None, unit="m3/(s*Pa)", gt=0.0, doc="ISO 6358 C")
    critical_pressure_ratio: float = param(unit="-", ge=0.0, lt=1.0, doc="ISO 6358 b")

    def __post_init__(self) -> None:
        by_diameter = self.diameter_m is not None or self.discharge_coefficient is not None
        if by_diameter and self.sonic_conductance_m3_s_pa is not None:
            raise ValueError("give either sonic_conductance_m3_s_pa or diameter_m + discharge_coefficient, not both")
        if self.sonic_conductance_m3_s_pa is None:
            if self.diameter_m is None:
                raise ValueError("diameter_m: missing (or give sonic_conductance_m3_s_pa)")
            if self.discharge_coefficient is None:
                raise ValueError("discharge_coefficient: missing (needed with diameter_m)")

    def sonic_conductance(self) -> float:
        """ISO 6358 sonic conductance C [m³/(s·Pa)] of the fully open restriction."""
        if self.sonic_conductance_m3_s_pa is not None:
            return self.sonic_conductance_m3_s_pa
        if self.diameter_m is None or self.discharge_coefficient is None:  # __post_init__ rules this out
            raise ConfigError("orifice: needs sonic_conductance_m3_s_pa or diameter_m + discharge_coefficient")
        area_m2 = math.pi * self.diameter_m**2 / 4.0
        return (
            self.discharge_coefficient * area_m2 * _st_venant_choked_constant() / (ISO_RHO0_KG_M3 * math.sqrt(ISO_T0_K))
        )


@dataclass(frozen=True, slots=True, kw_only=True)
class ValveParams:
    """On/off solenoid valve: dead time, then a first-order opening/closing area ramp."""

    orifice: OrificeParams
    dead_time_s: float = param(unit="s", ge=0.0, le=0.5)
    ramp_time_constant_s: float = param(unit="s", ge=0.0, le=0.5, doc="τ_v of the area ramp")


@dataclass(frozen=True, slots=True, kw_only=True)
class SupplyParams:
    """Supply reservoir shared by ``units_sharing`` EP units (physics.md §2.5)."""

    mode: Literal["fixed", "recharged"]
    volume_m3: float = param(unit="m3", gt=0.0)
    units_sharing: int = param(unit="-", ge=1, le=24, doc="EP units fed by one reservoir")
    initial_pressure_pa: float = param(unit="Pa", gt=P_ATM_PA, doc="absolute")
    main_pipe_pressure_pa: float | None = param(None, unit="Pa", gt=P_ATM_PA, doc="absolute, recharged mode")
    charging_choke: OrificeParams | None = None
    wall_area_m2: float = param(unit="m2", gt=0.0)
    heat_transfer_w_m2k: float = param(unit="W/(m2*K)", ge=0.0)

    def __post_init__(self) -> None:
        if self.mode == "recharged":
            if self.main_pipe_pressure_pa is None:
                raise ValueError("main_pipe_pressure_pa: missing (needed in recharged mode)")
            if self.charging_choke is None:
                raise ValueError("charging_choke: missing (needed in recharged mode)")


@dataclass(frozen=True, slots=True, kw_only=True)
class ChamberParams:
    """A rigid chamber with wall heat exchange Q̇ = h·A_w·(T_w − T)."""

    volume_m3: float = param(unit="m3", gt=0.0)
    wall_area_m2: float = param(unit="m2", gt=0.0)
    heat_transfer_w_m2k: float = param(unit="W/(m2*K)", ge=0.0)


@dataclass(frozen=True, slots=True, kw_only=True)
class PistonParams:
    """Vehicle brake cylinder, quasi-static piston (physics.md §2.4), per cylinder."""

    dead_volume_m3: float = param(unit="m3", gt=0.0)
    piston_area_m2: float = param(unit="m2", gt=0.0)
    return_spring_preload_n: float = param(unit="N", ge=0.0)
    return_spring_stiffness_n_m: float = param(unit="N/m", gt=0.0)
    slack_stroke_m: float = param(unit="m", ge=0.0, doc="piston travel until shoe/pad contact")


@dataclass(frozen=True, slots=True, kw_only=True)
class BrakeCylinderParams:
    """``count`` identical cylinders in parallel behind the tube.  Bench mode: rigid
    ``volume_m3`` each; vehicle mode: ``piston`` (dead volume + stroke)."""

    mode: Literal["bench", "vehicle"]
    count: int = param(unit="-", ge=1, le=16)
    volume_m3: float = param(unit="m3", gt=0.0, doc="rigid volume per cylinder (bench mode)")
    wall_area_m2: float = param(unit="m2", gt=0.0, doc="per cylinder")
    heat_transfer_w_m2k: float = param(unit="W/(m2*K)", ge=0.0)
    piston: PistonParams | None = None

    def __post_init__(self) -> None:
        if self.mode == "vehicle" and self.piston is None:
            raise ValueError("piston: missing (needed in vehicle mode)")


@dataclass(frozen=True, slots=True, kw_only=True)
class EpBrakeParams:
    """One EP brake unit (all units of a train share these parameters)."""

    supply: SupplyParams
    inlet_valve: ValveParams
    exhaust_valve: ValveParams
    output_chamber: ChamberParams
    tube: OrificeParams
    brake_cylinder: BrakeCylinderParams
    dump_valve: ValveParams | None = None
    """WSP dump valve at the cylinder(s): vents V2 straight to atmosphere while the BCU's WSP
    dumps (exhaust command 2); None = WSP vents through the EP exhaust and the tube."""
    ambient_temperature_k: float = param(unit="K", ge=200.0, le=350.0, doc="also the wall temperature")
    laminar_pressure_ratio: float = param(unit="-", gt=0.9, lt=1.0, doc="ISO 6358 β_lam regularisation")
    substeps: int = param(
        unit="-",
        ge=1,
        le=200,
        doc="minimum pneumatic sub-steps per ep_step call (raised automatically "
        "for chambers that fill in less than 10 sub-steps)",
    )
    fail_safe: FailSafeParams | None = None
    """The unit with its BCU silent (hilbench.physics.ep_failsafe); None: the PC holds the last pressure."""

    def __post_init__(self) -> None:
        orifices = [
            ("inlet_valve.orifice", self.inlet_valve.orifice),
            ("exhaust_valve.orifice", self.exhaust_valve.orifice),
            ("tube", self.tube),
        ]
        if self.supply.charging_choke is not None:
            orifices.append(("supply.charging_choke", self.supply.charging_choke))
        if self.dump_valve is not None:
            orifices.append(("dump_valve.orifice", self.dump_valve.orifice))
        for name, o in orifices:
            if o.critical_pressure_ratio >= self.laminar_pressure_ratio:
                raise ValueError(
                    f"{name}.critical_pressure_ratio: expected a value below laminar_pressure_ratio "
                    f"{self.laminar_pressure_ratio:g}, got {o.critical_pressure_ratio:g}"
                )
