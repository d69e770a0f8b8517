"""What each bogie's BCU receives: the one wiring of train signals and train command to ``u``.

Three callers feed the same BCU inputs from different sources:

* ``hilbench sim`` (``hilbench.sim.closed_loop``) reads the train model's outputs directly;
* the bench PC (``hilbench.runtime.pc``) puts the same train signals on the bus
  (``BCUn_AxleSpeeds``, ``CARk_Load``) and the emulated BCU (``hilbench.emulation.node``)
  writes what it decoded into its inputs.

:func:`train_signals` is the train side (which axles belong to a bogie, the shared reference
speed, the car's load-weighing pressure), :func:`write_inputs` the BCU side (which input
slot takes which quantity).  Both are njit kernels, callable from Python too.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hilbench.control.layout import (
    U_AIR_SPRING_PA,
    U_AXLE_SPEED0_M_S,
    U_AXLE_SPEED1_M_S,
    U_BLENDED,
    U_DEMAND_M_S2,
    U_INPUTS_VALID,
    U_MODE,
    U_REF_SPEED_M_S,
    U_V1_PRESSURE_PA,
)
from hilbench.jit import njit
from hilbench.layout import Block, Field, FloatArray
from hilbench.physics.train_layout import N_AXLES, N_BOGIES, train_output_view

__all__ = [
    "N_TS",
    "TS_AIR_SPRING_PA",
    "TS_AXLE0_M_S",
    "TS_AXLE1_M_S",
    "TS_REF_M_S",
    "TRAIN_SIGNALS",
    "TrainSignalView",
    "train_signal_view",
    "train_signals",
    "write_inputs",
]

#: columns of train_signals' output (one row per bogie)
TRAIN_SIGNALS = Block(
    "TRAIN_SIGNALS",
    (
        Field("axle0_m_s", "TS_AXLE0_M_S", unit="m/s", doc="surface speed Ω·Rw of the bogie's front axle"),
        Field("axle1_m_s", "TS_AXLE1_M_S", unit="m/s", doc="surface speed of the rear axle"),
        Field("ref_m_s", "TS_REF_M_S", unit="m/s", doc="train reference speed: the highest axle surface speed"),
        Field("air_spring_pa", "TS_AIR_SPRING_PA", unit="Pa", doc="air-spring pressure of the bogie's car, absolute"),
    ),
    size_const="N_TS",
    view="TrainSignalView",
    jit=True,
)

# >>> constants TRAIN_SIGNALS
TS_AXLE0_M_S = 0  # axle0_m_s m/s
TS_AXLE1_M_S = 1  # axle1_m_s m/s
TS_REF_M_S = 2  # ref_m_s m/s
TS_AIR_SPRING_PA = 3  # air_spring_pa Pa
N_TS = 4
# <<< constants TRAIN_SIGNALS


# >>> view TRAIN_SIGNALS
class TrainSignalView(NamedTuple):
    """Named views of ``TRAIN_SIGNALS`` (:func:`train_signal_view`)."""

    axle0_m_s: FloatArray  # m/s surface speed Ω·Rw of the bogie's front axle
    axle1_m_s: FloatArray  # m/s surface speed of the rear axle
    ref_m_s: FloatArray  # m/s train reference speed: the highest axle surface speed
    air_spring_pa: FloatArray  # Pa air-spring pressure of the bogie's car, absolute


def train_signal_view(a: FloatArray) -> TrainSignalView:
    """Views of the TRAIN_SIGNALS fields of ``a[..., i]``: a vector or rows of them."""
    return TrainSignalView(
        a[..., TS_AXLE0_M_S],
        a[..., TS_AXLE1_M_S],
        a[..., TS_REF_M_S],
        a[..., TS_AIR_SPRING_PA],
    )


train_signal_view_jit = njit(cache=True, inline="always")(train_signal_view)
# <<< view TRAIN_SIGNALS


#: the train outputs' named view inside the kernels
train_output_view_jit = njit(cache=True, inline="always")(train_output_view)


@njit(cache=True, inline="always")
def train_signals(y: np.ndarray, out: np.ndarray) -> float:
    """Fill ``out`` (N_BOGIES × N_TS) from the train outputs ``y``; returns the reference speed.

    Bogie b carries axles 2b, 2b+1 and belongs to car b // 2 (numbering front to rear)."""
    train = train_output_view_jit(y)
    bogie = train_signal_view_jit(out)  # its columns: one entry per bogie
    vref = 0.0
    for a in range(N_AXLES):
        vref = max(vref, train.axle_speed_m_s[a])
    for b in range(N_BOGIES):
        bogie.axle0_m_s[b] = train.axle_speed_m_s[2 * b]
        bogie.axle1_m_s[b] = train.axle_speed_m_s[2 * b + 1]
        bogie.ref_m_s[b] = vref
        bogie.air_spring_pa[b] = train.air_spring_pa[b // 2]
    return vref


@njit(cache=True, inline="always")
def write_inputs(
    u: np.ndarray,
    mode: float,
    demand_m_s2: float,
    blended: float,
    inputs_valid: float,
    axle0_m_s: float,
    axle1_m_s: float,
    ref_m_s: float,
    air_spring_pa: float,
    v1_pressure_pa: float,
) -> None:
    """One BCU's input vector ``u`` (``hilbench.control.layout`` U_*): train command, speeds, load, V1."""
    u[U_MODE] = mode
    u[U_DEMAND_M_S2] = demand_m_s2
    u[U_BLENDED] = blended
    u[U_INPUTS_VALID] = inputs_valid
    u[U_AXLE_SPEED0_M_S] = axle0_m_s
    u[U_AXLE_SPEED1_M_S] = axle1_m_s
    u[U_REF_SPEED_M_S] = ref_m_s
    u[U_AIR_SPRING_PA] = air_spring_pa
    u[U_V1_PRESSURE_PA] = v1_pressure_pa
