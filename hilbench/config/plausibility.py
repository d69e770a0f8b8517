"""Physical plausibility ceilings by unit, for every parameter without its own upper bound.

A parameter declares its bounds beside its dataclass field (``param(..., gt=0, le=...)``);
one that declares no upper bound is still held to the ceiling of its unit below, so no
number in a configuration is unbounded (a 1e300 m³ supply volume is refused, not run).
The ceilings are orders of magnitude above anything on a metro train or its brake bench
(largest values in use: a car ≈ 4e4 kg, a reservoir ≈ 0.1 m³, a coupler ≈ 1e8 N/m); a
parameter with a tighter physical limit declares it itself.  A numeric parameter whose
unit is not listed must declare an upper bound (checked by tests/config).
"""

from __future__ import annotations

__all__ = ["UNIT_CEILINGS", "ceiling"]

UNIT_CEILINGS: dict[str, float] = {
    "m3": 10.0,
    "m2": 100.0,
    "m²": 100.0,
    "m": 1000.0,
    "kg": 1e6,
    "kg·m²": 1e7,
    "N/m": 1e10,
    "N·s/m": 1e8,
    "N": 1e7,
    "kN": 1e4,
    "W": 1e8,
    "N·s²/m²": 1e4,
    "Pa": 2e6,
    "Pa abs": 2e6,
    "kPa": 2000.0,
    "kPa(g)": 2000.0,
    "kPa/s": 1e5,
    "m3/(s*Pa)": 1e-5,
    "W/(m2*K)": 1e4,
    "km/h": 400.0,
    "m/s": 120.0,
    "m/s²": 50.0,
    "m/s³": 1000.0,
    "s": 3600.0,
    "s/m": 100.0,
    "K": 1000.0,
    "1/(km/h)": 10.0,
}
"""|value| ceiling per unit (the unit strings of ``param(unit=...)``)."""


def ceiling(unit: str) -> float | None:
    """The plausibility ceiling of ``unit`` (None: the parameter must bound itself)."""
    return UNIT_CEILINGS.get(unit)
