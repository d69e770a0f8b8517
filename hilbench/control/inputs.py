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
from hilbench.physics.train_layout import N_AXLES, N_BOGIES, Y_AIR_SPRING_P0, Y_AXLE_SPEED0

__all__ = ["N_TS", "TS_AIR_SPRING_PA", "TS_AXLE0_M_S", "TS_AXLE1_M_S", "TS_REF_M_S", "train_signals", "write_inputs"]

# columns of train_signals' output (one row per bogie)
TS_AXLE0_M_S = 0  # surface speed Ω·Rw of the bogie's front axle, m/s
TS_AXLE1_M_S = 1  # rear axle, m/s
TS_REF_M_S = 2  # train reference speed: the highest axle surface speed of the train, m/s
TS_AIR_SPRING_PA = 3  # air-spring (load-weighing) pressure of the bogie's car, Pa absolute
N_TS = 4


@njit(cache=True)
def train_signals(y: np.ndarray, out: np.ndarray) -> float:
    """Fill ``out`` (N_BOGIES × N_TS) from the train outputs ``y``; returns the reference speed.

    Bogie b carries axles 2b, 2b+1 and belongs to car b // 2 (numbering front to rear)."""
    vref = 0.0
    for a in range(N_AXLES):
        vref = max(vref, y[Y_AXLE_SPEED0 + a])
    for b in range(N_BOGIES):
        out[b, TS_AXLE0_M_S] = y[Y_AXLE_SPEED0 + 2 * b]
        out[b, TS_AXLE1_M_S] = y[Y_AXLE_SPEED0 + 2 * b + 1]
        out[b, TS_REF_M_S] = vref
        out[b, TS_AIR_SPRING_PA] = y[Y_AIR_SPRING_P0 + b // 2]
    return vref


@njit(cache=True)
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
