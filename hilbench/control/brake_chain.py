"""The train data a BCU is configured with: brake rigging per bogie, load-weighing points per car.

The integrator (and the emulator set-up) fills these from the BCU parameter sheet
(:mod:`hilbench.control.sheet`, config ``control.bcu_sheet``), never from the train model:
the controller never imports it.  Construction validates every value.
"""

from __future__ import annotations

import dataclasses
import math
import operator
from dataclasses import dataclass

from hilbench.config.loader import param

__all__ = ["BogieRigging", "CarLoad", "BrakeChain"]


def _check_fields(obj: object) -> None:
    """Apply the ``param`` bounds of ``obj`` at construction (not only at config load)."""
    for f in dataclasses.fields(obj):  # type: ignore[arg-type]  # called from dataclasses' __post_init__ only
        value = getattr(obj, f.name)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            continue
        if not math.isfinite(value):
            raise ValueError(f"{f.name}: expected a finite number, got {value!r}")
        for key, op, word in (
            ("gt", operator.gt, ">"),
            ("ge", operator.ge, ">="),
            ("lt", operator.lt, "<"),
            ("le", operator.le, "<="),
        ):
            lim = f.metadata.get(key)
            if lim is not None and not op(value, lim):
                raise ValueError(f"{f.name}: expected a value {word} {lim:g} {f.metadata['unit']}, got {value!r}")


@dataclass(frozen=True, slots=True, kw_only=True)
class BogieRigging:
    """Brake rigging of one bogie (physics.md §1.6)."""

    piston_area_m2: float = param(unit="m²", gt=0, lt=1)
    return_spring_n: float = param(unit="N", ge=0, doc="F_rs at the working stroke")
    lever_ratio: float = param(unit="1", gt=0, doc="i_r")
    lever_efficiency: float = param(unit="1", gt=0, le=1, doc="η_r")
    shoe_mu: float = param(unit="1", gt=0, lt=1, doc="nominal μ_s the BCU assumes at shoe_mu_speed_kmh")
    shoe_mu_speed_kmh: float = param(40.0, unit="km/h", ge=0, doc="speed of the nominal μ_s")
    shoe_mu_slope_per_kmh: float = param(
        0.0, unit="1/(km/h)", ge=-0.01, le=0.01, doc="dμ_s/dv the BCU corrects the target pressure for (0 = none)"
    )
    brake_radius_m: float = param(unit="m", gt=0, doc="Rbr")
    wheel_radius_m: float = param(unit="m", gt=0, doc="Rw")
    units_per_wheelset: int = param(unit="1", ge=1, doc="n_u")
    wheelsets: int = param(2, unit="1", ge=1)

    def __post_init__(self) -> None:
        _check_fields(self)

    @property
    def force_gain(self) -> float:
        """G in F_bogie = G·[(p − p_a)·A_p − F_rs]₊ (rail force per cylinder net force)."""
        n = self.units_per_wheelset * self.wheelsets
        return n * self.shoe_mu * self.lever_efficiency * self.lever_ratio * self.brake_radius_m / self.wheel_radius_m


@dataclass(frozen=True, slots=True, kw_only=True)
class CarLoad:
    """Load-weighing calibration of one car: air-spring pressure (Pa abs) at AW0 and AW3."""

    is_motor: bool
    mass_aw0_kg: float = param(unit="kg", gt=0)
    mass_aw3_kg: float = param(unit="kg", gt=0)
    air_spring_aw0_pa: float = param(unit="Pa abs", gt=0)
    air_spring_aw3_pa: float = param(unit="Pa abs", gt=0)

    def __post_init__(self) -> None:
        _check_fields(self)
        if self.mass_aw3_kg <= self.mass_aw0_kg:
            raise ValueError(f"mass_aw3_kg: expected > mass_aw0_kg ({self.mass_aw0_kg}), got {self.mass_aw3_kg}")
        if self.air_spring_aw3_pa <= self.air_spring_aw0_pa:
            raise ValueError(
                f"air_spring_aw3_pa: expected > air_spring_aw0_pa ({self.air_spring_aw0_pa}), "
                f"got {self.air_spring_aw3_pa}"
            )


@dataclass(frozen=True, slots=True, kw_only=True)
class BrakeChain:
    """Cars front to rear and their bogies front to rear (bogie b belongs to car b // 2)."""

    cars: tuple[CarLoad, ...]
    bogies: tuple[BogieRigging, ...]
    ebrake_rail_per_reported: float = param(
        1.0, unit="1", gt=0.5, lt=2.0, doc="rail force per unit of the TCU's reported (and requested) force"
    )
    air_credit_fraction: float = param(
        1.0,
        unit="1",
        gt=0.0,
        le=1.0,
        doc="share of its own air-force estimate the BCU counts on when it releases the electric brake "
        "in the emergency hand-over (1 = a BCU that knows its train exactly)",
    )

    def __post_init__(self) -> None:
        if not self.cars:
            raise ValueError("cars: expected at least one car")
        _check_fields(self)
        if len(self.bogies) != 2 * len(self.cars):
            raise ValueError(f"bogies: expected {2 * len(self.cars)} (two per car), got {len(self.bogies)}")
