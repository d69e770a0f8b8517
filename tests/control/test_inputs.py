"""The one BCU-input wiring (``hilbench.control.inputs``), checked against the numbering of
CONTRACTS.md written out by hand: bogie b carries axles 2b and 2b+1 of car b // 2."""

from __future__ import annotations

import numpy as np

from hilbench.control import layout as cl
from hilbench.control.inputs import (
    N_TS,
    TS_AIR_SPRING_PA,
    TS_AXLE0_M_S,
    TS_AXLE1_M_S,
    TS_REF_M_S,
    train_signals,
    write_inputs,
)
from hilbench.physics import train_layout as tl


def test_train_signals_follow_the_bogie_axle_car_numbering() -> None:
    y = np.zeros(tl.N_Y)
    speeds = [10.0, 10.1, 9.9, 10.0, 3.2, 10.4, 10.3, 10.2, 10.0, 9.8, 10.05, 10.15]  # axle 5 fastest
    springs = [4.1e5, 4.6e5, 5.2e5]
    y[tl.Y_AXLE_SPEED0 : tl.Y_AXLE_SPEED0 + 12] = speeds
    y[tl.Y_AIR_SPRING_P0 : tl.Y_AIR_SPRING_P0 + 3] = springs
    out = np.full((6, N_TS), np.nan)
    vref = train_signals(y, out)
    assert vref == 10.4
    expected = {
        0: (10.0, 10.1, springs[0]),
        1: (9.9, 10.0, springs[0]),
        2: (3.2, 10.4, springs[1]),
        3: (10.3, 10.2, springs[1]),
        4: (10.0, 9.8, springs[2]),
        5: (10.05, 10.15, springs[2]),
    }
    for b, (a0, a1, p) in expected.items():
        assert tuple(out[b, [TS_AXLE0_M_S, TS_AXLE1_M_S, TS_AIR_SPRING_PA]]) == (a0, a1, p), b
        assert out[b, TS_REF_M_S] == 10.4


def test_write_inputs_fills_each_named_slot_and_no_other() -> None:
    u = np.full(cl.N_U, -7.0)
    write_inputs(u, cl.MODE_SERVICE, 0.8, 1.0, 1.0, 11.0, 12.0, 13.0, 4.5e5, 2.0e5)
    named = {
        cl.U_MODE: cl.MODE_SERVICE,
        cl.U_DEMAND_M_S2: 0.8,
        cl.U_BLENDED: 1.0,
        cl.U_INPUTS_VALID: 1.0,
        cl.U_AXLE_SPEED0_M_S: 11.0,
        cl.U_AXLE_SPEED1_M_S: 12.0,
        cl.U_REF_SPEED_M_S: 13.0,
        cl.U_AIR_SPRING_PA: 4.5e5,
        cl.U_V1_PRESSURE_PA: 2.0e5,
    }
    assert len(set(named)) == len(named)
    for i in range(cl.N_U):
        assert u[i] == named.get(i, -7.0), i  # the valve-test slots are the caller's
