"""The service command reaches the BCU logic after the configured dead time; emergency at once."""

from __future__ import annotations

import numpy as np

from hilbench.control.bcu import bcu_demand, bcu_init
from hilbench.control.layout import (
    MODE_EMERGENCY,
    MODE_SERVICE,
    N_U,
    N_Y,
    U_AIR_SPRING_PA,
    U_DEMAND_M_S2,
    U_INPUTS_VALID,
    U_MODE,
    U_V1_PRESSURE_PA,
    Y_DECEL_CMD_M_S2,
    Y_MODE,
)
from hilbench.units import P_ATM_PA


def base_inputs() -> np.ndarray:
    u = np.zeros(N_U)
    u[U_INPUTS_VALID] = 1.0
    u[U_AIR_SPRING_PA] = P_ATM_PA + 340e3  # AW0 of the conftest chain
    u[U_V1_PRESSURE_PA] = P_ATM_PA
    return u


def _first_cycle_braking(p, mode, n=60):
    s, y, u = bcu_init(p, 2), np.zeros(N_Y), base_inputs()
    u[U_MODE] = mode
    u[U_DEMAND_M_S2] = 0.7
    for k in range(n):
        bcu_demand(s, p, u, y, 0.01)
        if y[Y_DECEL_CMD_M_S2] > 0.0:
            return k, y[Y_MODE]
    return None, None


def test_service_command_is_delayed_by_the_dead_time(packed):
    # 0.25 s at a 10 ms cycle = 25 cycles: the first braking cycle is cycle 25 (0-based).
    k, mode = _first_cycle_braking(packed(demand__command_delay_s=0.25), MODE_SERVICE)
    assert (k, mode) == (25, MODE_SERVICE)
    k0, _ = _first_cycle_braking(packed(demand__command_delay_s=0.0), MODE_SERVICE)
    assert k0 == 0


def test_emergency_is_not_delayed(packed):
    k, mode = _first_cycle_braking(packed(demand__command_delay_s=0.25), MODE_EMERGENCY)
    assert (k, mode) == (0, MODE_EMERGENCY)
