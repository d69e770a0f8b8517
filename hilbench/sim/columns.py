"""signals.csv columns of a model-only run, built from recorded train outputs ``y`` and inputs ``u``.

Names follow CONTRACTS.md §5 (``<quantity>_<unit>[_<index>]``, index 1-based front to rear).
The closed-loop runner can call :func:`train_columns` for the train part and add its own.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from hilbench.physics import train as tr
from hilbench.units import P_ATM_PA

__all__ = ["train_columns", "model_columns", "U_BC0", "U_EB0", "U_DEMAND", "N_U"]

Array = npt.NDArray[np.float64]

# the brake-input vector u of a model-only run (recorded with every sample)
U_BC0 = 0  # BC pressure per bogie (Pa abs), 6
U_EB0 = 6  # electric demand per car (N), 3
U_DEMAND = 9  # commanded deceleration (m/s²): the target, or the inputs' quasi-static equivalent
N_U = 10


def _block(base: str, values: Array) -> list[tuple[str, Array]]:
    return [(f"{base}_{i + 1}", values[:, i]) for i in range(values.shape[1])]


def train_columns(y: Array) -> list[tuple[str, Array]]:
    """Train-model columns (in signals.csv order) from recorded ``y`` rows (n × N_Y)."""
    kn = 1e-3
    cols: list[tuple[str, Array]] = [
        ("time_s", y[:, tr.Y_TIME]),
        ("speed_m_s", y[:, tr.Y_SPEED]),
        ("distance_m", y[:, tr.Y_DISTANCE]),
        ("accel_m_s2", y[:, tr.Y_ACCEL]),
    ]
    cols += _block("ebrake_force_kn", y[:, tr.Y_EBRAKE_ACHIEVED0 : tr.Y_EBRAKE_ACHIEVED0 + tr.N_CARS] * kn)
    cols += _block("axle_load_kn", y[:, tr.Y_AXLE_LOAD0 : tr.Y_AXLE_LOAD0 + tr.N_AXLES] * kn)
    cols += _block("wheel_slip", y[:, tr.Y_SLIP0 : tr.Y_SLIP0 + tr.N_AXLES])
    cols += _block("axle_speed_m_s", y[:, tr.Y_AXLE_SPEED0 : tr.Y_AXLE_SPEED0 + tr.N_AXLES])
    cols += _block("rail_force_kn", y[:, tr.Y_RAIL_FORCE0 : tr.Y_RAIL_FORCE0 + tr.N_AXLES] * kn)
    cols += _block("wheel_sliding", y[:, tr.Y_SLIDING0 : tr.Y_SLIDING0 + tr.N_AXLES])
    cols += [
        ("brake_force_kn", y[:, tr.Y_BRAKE_FORCE] * kn),
        ("train_accel_m_s2", y[:, tr.Y_ACCEL_COM]),
    ]
    cols += _block("ebrake_available_kn", y[:, tr.Y_EBRAKE_AVAILABLE0 : tr.Y_EBRAKE_AVAILABLE0 + tr.N_CARS] * kn)
    cols += _block(
        "air_spring_pressure_kpa", (y[:, tr.Y_AIR_SPRING_P0 : tr.Y_AIR_SPRING_P0 + tr.N_CARS] - P_ATM_PA) * kn
    )
    cols += _block("coupler_force_kn", y[:, tr.Y_COUPLER_FORCE0 : tr.Y_COUPLER_FORCE0 + tr.N_CARS - 1] * kn)
    return cols


def model_columns(y: Array, u: Array) -> tuple[tuple[str, ...], Array]:
    """All columns of a model-only run: train outputs plus the brake inputs."""
    cols = train_columns(y)
    cols[4:4] = _block("bc_pressure_kpa", (u[:, U_BC0 : U_BC0 + tr.N_BOGIES] - P_ATM_PA) * 1e-3)
    cols += _block("ebrake_demand_kn", u[:, U_EB0 : U_EB0 + tr.N_CARS] * 1e-3)
    cols.append(("brake_demand_m_s2", u[:, U_DEMAND]))
    names = tuple(n for n, _ in cols)
    data = np.column_stack([c for _, c in cols]) if y.shape[0] else np.zeros((0, len(cols)))
    return names, data
