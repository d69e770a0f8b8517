"""signals.csv columns of a model-only run, built from recorded train outputs ``y`` and inputs ``u``.

Names follow CONTRACTS.md §5 (``<quantity>_<unit>[_<index>]``, index 1-based front to rear).
The closed-loop runner can call :func:`train_columns` for the train part and add its own.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from hilbench.layout import Block, Field, FloatArray
from hilbench.physics.train_layout import N_BOGIES, N_CARS, train_output_view
from hilbench.units import P_ATM_PA

__all__ = ["train_columns", "model_columns", "U_BC0", "U_EB0", "U_DEMAND", "N_U", "MODEL_U", "model_input_view"]

Array = npt.NDArray[np.float64]

#: the brake-input vector u of a model-only run (recorded with every sample)
MODEL_U = Block(
    "MODEL_U",
    (
        Field("bc_pressure_pa", "U_BC0", N_BOGIES, "Pa", "BC pressure per bogie, absolute"),
        Field("ebrake_demand_n", "U_EB0", N_CARS, "N", "electric brake demand per car"),
        Field("demand_m_s2", "U_DEMAND", unit="m/s²", doc="commanded deceleration (or the inputs' equivalent)"),
    ),
    size_const="N_U",
    view="ModelInputView",
)

# >>> constants MODEL_U
U_BC0 = 0  # bc_pressure_pa [6] Pa
U_EB0 = 6  # ebrake_demand_n [3] N
U_DEMAND = 9  # demand_m_s2 m/s²
N_U = 10
# <<< constants MODEL_U


# >>> view MODEL_U
class ModelInputView(NamedTuple):
    """Named views of ``MODEL_U`` (:func:`model_input_view`)."""

    bc_pressure_pa: FloatArray  # Pa BC pressure per bogie, absolute
    ebrake_demand_n: FloatArray  # N electric brake demand per car
    demand_m_s2: FloatArray  # m/s² commanded deceleration (or the inputs' equivalent)


def model_input_view(a: FloatArray) -> ModelInputView:
    """Views of the MODEL_U fields of ``a[..., i]``: a vector or rows of them."""
    return ModelInputView(
        a[..., U_BC0 : U_BC0 + 6],
        a[..., U_EB0 : U_EB0 + 3],
        a[..., U_DEMAND],
    )


# <<< view MODEL_U


def _block(base: str, values: Array) -> list[tuple[str, Array]]:
    return [(f"{base}_{i + 1}", values[:, i]) for i in range(values.shape[1])]


def train_columns(y: Array) -> list[tuple[str, Array]]:
    """Train-model columns (in signals.csv order) from recorded ``y`` rows (n × N_Y)."""
    kn = 1e-3
    t = train_output_view(y)
    cols: list[tuple[str, Array]] = [
        ("time_s", t.time_s),
        ("speed_m_s", t.speed_m_s),
        ("distance_m", t.distance_m),
        ("accel_m_s2", t.accel_m_s2),
    ]
    cols += _block("ebrake_force_kn", t.ebrake_achieved_n * kn)
    cols += _block("axle_load_kn", t.axle_load_n * kn)
    cols += _block("wheel_slip", t.slip)
    cols += _block("axle_speed_m_s", t.axle_speed_m_s)
    cols += _block("rail_force_kn", t.axle_rail_force_n * kn)
    cols += _block("wheel_sliding", t.sliding)
    cols += [
        ("brake_force_kn", t.brake_force_n * kn),
        ("train_accel_m_s2", t.accel_com_m_s2),
    ]
    cols += _block("ebrake_available_kn", t.ebrake_available_n * kn)
    cols += _block("air_spring_pressure_kpa", (t.air_spring_pa - P_ATM_PA) * kn)
    cols += _block("coupler_force_kn", t.coupler_force_n * kn)
    return cols


def model_columns(y: Array, u: Array) -> tuple[tuple[str, ...], Array]:
    """All columns of a model-only run: train outputs plus the brake inputs."""
    cols = train_columns(y)
    inputs = model_input_view(u)
    cols[4:4] = _block("bc_pressure_kpa", (inputs.bc_pressure_pa - P_ATM_PA) * 1e-3)
    cols += _block("ebrake_demand_kn", inputs.ebrake_demand_n * 1e-3)
    cols.append(("brake_demand_m_s2", inputs.demand_m_s2))
    names = tuple(n for n, _ in cols)
    data = np.column_stack([c for _, c in cols]) if y.shape[0] else np.zeros((0, len(cols)))
    return names, data
