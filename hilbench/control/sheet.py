"""The BCU parameter sheet (config section ``control.bcu_sheet``): what the BCUs believe.

A real BCU is set up from a sheet of design values, not from the train it brakes: nominal
shoe μ and its speed correction, lever ratio × efficiency, piston area, return spring at the
working stroke, car masses and load-weighing points, and how the TCU's reported electric force
relates to the rail force (physics.md §5.1).  The train model keeps its own actual values
(``train``, ``ep_brake``); their ratio is printed by ``hilbench check``.  Values (design, with
unit and source tag) live in ``configs/placeholders.yaml`` under ``control.bcu_sheet``.

:meth:`BcuSheetParams.chain` turns the sheet into the :class:`BrakeChain` the kernels pack.
"""

from __future__ import annotations

from dataclasses import dataclass

from hilbench.config.loader import param
from hilbench.control.brake_chain import BogieRigging, BrakeChain, CarLoad
from hilbench.units import P_ATM_PA

__all__ = ["BcuSheetParams", "SheetCarParams", "SheetRiggingParams"]


@dataclass(frozen=True, slots=True, kw_only=True)
class SheetRiggingParams:
    """Brake rigging of one bogie as the sheet states it (physics.md §1.6)."""

    piston_area_m2: float = param(unit="m²", source="[G]", gt=0, lt=0.2, doc="A_p of one cylinder")
    return_spring_n: float = param(
        unit="N", source="[G]", ge=0, doc="F_rs at the working stroke (piston force at shoe contact)"
    )
    lever_ratio_efficiency: float = param(unit="1", source="[G]", gt=0, le=20, doc="i_r·η_r")
    shoe_mu: float = param(unit="1", source="[G]", gt=0, lt=1, doc="nominal μ_s at shoe_mu_speed_kmh")
    shoe_mu_speed_kmh: float = param(unit="km/h", source="[G]", ge=0, doc="speed of the nominal μ_s")
    shoe_mu_slope_per_kmh: float = param(
        unit="1/(km/h)",
        source="[G]",
        ge=-0.01,
        le=0.01,
        doc="dμ_s/dv of the target-pressure speed correction (0 = none)",
    )
    brake_radius_m: float = param(unit="m", source="[G]", gt=0, lt=0.7, doc="Rbr (tread: = Rw)")
    wheel_radius_m: float = param(unit="m", source="[G]", gt=0.2, lt=0.7, doc="Rw")
    units_per_wheelset: int = param(unit="1", source="[G]", ge=1, le=8, doc="n_u, one cylinder each")


@dataclass(frozen=True, slots=True, kw_only=True)
class SheetCarParams:
    """One car type on the sheet: masses, load-weighing points, rigging of each bogie."""

    motored: bool = param(source="[G]", doc="car has an electric brake the blending may use")
    mass_aw0_kg: float = param(unit="kg", source="[G]", gt=0, doc="car mass empty")
    mass_aw3_kg: float = param(unit="kg", source="[G]", gt=0, doc="car mass crush load")
    air_spring_aw0_kpa_g: float = param(
        unit="kPa(g)", source="[G]", gt=0, doc="load-weighing point: air-spring pressure at AW0"
    )
    air_spring_aw3_kpa_g: float = param(
        unit="kPa(g)", source="[G]", gt=0, doc="load-weighing point: air-spring pressure at AW3"
    )
    rigging: SheetRiggingParams

    def __post_init__(self) -> None:
        if self.mass_aw3_kg <= self.mass_aw0_kg:
            raise ValueError(f"mass_aw3_kg: expected > mass_aw0_kg ({self.mass_aw0_kg:g}), got {self.mass_aw3_kg:g}")
        if self.air_spring_aw3_kpa_g <= self.air_spring_aw0_kpa_g:
            raise ValueError(
                f"air_spring_aw3_kpa_g: expected > air_spring_aw0_kpa_g "
                f"({self.air_spring_aw0_kpa_g:g}), got {self.air_spring_aw3_kpa_g:g}"
            )


@dataclass(frozen=True, slots=True, kw_only=True)
class BcuSheetParams:
    """Everything the BCUs believe about the vehicle, by car type (names as in ``train.formation``)."""

    car_types: dict[str, SheetCarParams]
    ebrake_rail_per_reported: float = param(
        unit="1",
        source="[G]",
        gt=0.5,
        lt=2.0,
        doc="rail force per unit of the electric force the TCU "
        "reports (and is asked for); 1 = the TCU reports rail force",
    )
    air_credit_fraction: float = param(
        0.7,
        unit="1",
        source="[G]",
        gt=0.0,
        le=1.0,
        doc="low end of the blocks' μ band ÷ the sheet's nominal μ: the emergency hand-over credits only "
        "this share of the air force the sheet predicts, so the electric brake is never released against "
        "air that the real blocks may not deliver",
    )

    def chain(self, formation: tuple[str, ...]) -> BrakeChain:
        """The brake chain of ``formation`` (front to rear) as the BCUs see it.

        :raises ValueError: a car type of the formation is not on the sheet.
        """
        cars, bogies = [], []
        for i, name in enumerate(formation):
            if name not in self.car_types:
                raise ValueError(
                    f"car_types: expected an entry for {name!r} (formation[{i}]), "
                    f"got {', '.join(self.car_types) or 'none'}"
                )
            c = self.car_types[name]
            cars.append(
                CarLoad(
                    is_motor=c.motored,
                    mass_aw0_kg=c.mass_aw0_kg,
                    mass_aw3_kg=c.mass_aw3_kg,
                    air_spring_aw0_pa=P_ATM_PA + 1e3 * c.air_spring_aw0_kpa_g,
                    air_spring_aw3_pa=P_ATM_PA + 1e3 * c.air_spring_aw3_kpa_g,
                )
            )
            r = c.rigging
            rig = BogieRigging(
                piston_area_m2=r.piston_area_m2,
                return_spring_n=r.return_spring_n,
                lever_ratio=r.lever_ratio_efficiency,
                lever_efficiency=1.0,
                shoe_mu=r.shoe_mu,
                shoe_mu_speed_kmh=r.shoe_mu_speed_kmh,
                shoe_mu_slope_per_kmh=r.shoe_mu_slope_per_kmh,
                brake_radius_m=r.brake_radius_m,
                wheel_radius_m=r.wheel_radius_m,
                units_per_wheelset=r.units_per_wheelset,
            )
            bogies += [rig, rig]
        return BrakeChain(cars=tuple(cars), bogies=tuple(bogies), air_credit_fraction=self.air_credit_fraction)
