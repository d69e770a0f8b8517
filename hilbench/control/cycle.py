"""All bogie controllers of a train plus blending, in one njit call (for ``hilbench sim``)."""

from __future__ import annotations

import numpy as np

from hilbench.control.bcu import bcu_control, bcu_demand
from hilbench.control.blending import blend
from hilbench.control.layout import (
    U_AIR_FORCE_N,
    U_BLEND_VALID,
    Y_ADHESION_CAP_N,
    Y_ELECTRIC_OK,
    Y_FORCE_DEMAND_N,
)
from hilbench.control.pack import PC_IS_MOTOR, car_base
from hilbench.jit import njit

__all__ = ["control_cycle", "control_cycle_into", "N_SCRATCH"]

N_SCRATCH = 4
"""Rows of the scratch array of :func:`control_cycle_into` (shape (N_SCRATCH, n_bogies))."""


@njit(cache=True)
def control_cycle(
    s: np.ndarray,
    p: np.ndarray,
    u: np.ndarray,
    y: np.ndarray,
    bs: np.ndarray,
    ebrake_available_n: np.ndarray,
    ebrake_achieved_n: np.ndarray,
    speed_m_s: float,
    out_air_force_n: np.ndarray,
    out_ebrake_demand_n: np.ndarray,
    dt_s: float,
) -> None:
    """One controller cycle of every bogie: s, u, y are (n_bogies, N_S/N_U/N_Y) arrays, ``bs``
    the blending state (``blend_init``).

    The caller fills every u row except U_AIR_FORCE_N/U_BLEND_VALID (set here from the
    blending result); ``out_ebrake_demand_n`` (per car) goes to the electric actuators.
    """
    control_cycle_into(
        s,
        p,
        u,
        y,
        bs,
        ebrake_available_n,
        ebrake_achieved_n,
        speed_m_s,
        out_air_force_n,
        out_ebrake_demand_n,
        dt_s,
        np.empty((N_SCRATCH, s.shape[0])),
    )


@njit(cache=True, _nrt=False)  # allocates nothing: its row views are not reference-counted
def control_cycle_into(
    s: np.ndarray,
    p: np.ndarray,
    u: np.ndarray,
    y: np.ndarray,
    bs: np.ndarray,
    ebrake_available_n: np.ndarray,
    ebrake_achieved_n: np.ndarray,
    speed_m_s: float,
    out_air_force_n: np.ndarray,
    out_ebrake_demand_n: np.ndarray,
    dt_s: float,
    scratch: np.ndarray,
) -> None:
    """:func:`control_cycle` without allocating: ``scratch`` is a (N_SCRATCH, n_bogies) work
    array (the closed-loop kernel keeps one per run)."""
    n_bogies = s.shape[0]
    n_cars = n_bogies // 2
    demand = scratch[0]
    cap = scratch[1]
    ok = scratch[2]
    motor = scratch[3, :n_cars]
    for b in range(n_bogies):
        bcu_demand(s[b], p, u[b], y[b], dt_s)
        demand[b] = y[b, Y_FORCE_DEMAND_N]
        cap[b] = y[b, Y_ADHESION_CAP_N]
        ok[b] = y[b, Y_ELECTRIC_OK]
    for k in range(n_cars):
        motor[k] = p[car_base(p, k) + PC_IS_MOTOR]
    blend(
        demand,
        cap,
        ok,
        motor,
        ebrake_available_n,
        ebrake_achieved_n,
        speed_m_s,
        p,
        bs,
        out_air_force_n,
        out_ebrake_demand_n,
    )
    for b in range(n_bogies):
        u[b, U_AIR_FORCE_N] = out_air_force_n[b]
        u[b, U_BLEND_VALID] = 1.0
        bcu_control(s[b], p, u[b], y[b], dt_s)
