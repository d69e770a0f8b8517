"""control_cycle (six bogies + blending in one njit call), the Bcu wrapper, pre-fill, faults."""

from __future__ import annotations

import numpy as np
import pytest

from hilbench.control import Bcu, blend_init, control_cycle
from hilbench.control.bcu import bcu_init
from hilbench.control.layout import (
    FAULT_BLEND_STALE,
    FAULT_SENSOR,
    MODE_SERVICE,
    N_S,
    N_U,
    N_Y,
    U_AXLE_SPEED0_M_S,
    U_AXLE_SPEED1_M_S,
    U_BLENDED,
    U_DEMAND_M_S2,
    U_MODE,
    U_REF_SPEED_M_S,
    Y_AIR_FORCE_N,
    Y_EXHAUST,
    Y_FAULTS,
    Y_FORCE_DEMAND_N,
    Y_INLET,
    Y_PREFILL,
    Y_TARGET_PA,
)
from hilbench.units import P_ATM_PA, kmh_to_m_s

DT = 0.01


def train(p, inputs, blended, v):
    s = np.stack([bcu_init(p, b) for b in range(6)])
    u = np.stack([inputs() for _ in range(6)])
    u[:, U_MODE], u[:, U_DEMAND_M_S2], u[:, U_BLENDED] = MODE_SERVICE, 0.7, blended
    u[:, U_REF_SPEED_M_S] = u[:, U_AXLE_SPEED0_M_S] = u[:, U_AXLE_SPEED1_M_S] = v
    return s, u, np.zeros((6, N_Y))


@pytest.mark.parametrize("blended", [0.0, 1.0])
def test_control_cycle_splits_demand_between_air_and_electric(packed, inputs, blended):
    p = packed()
    v = kmh_to_m_s(40.0)
    s, u, y = train(p, inputs, blended, v)
    assert s.shape == (6, N_S) and u.shape == (6, N_U)
    avail = np.array([70e3, 0.0, 70e3])
    achieved, air, e = np.zeros(3), np.zeros(6), np.zeros(3)
    bs = blend_init(p)
    for _ in range(600):
        control_cycle(s, p, u, y, bs, avail, achieved, v, air, e, DT)
        achieved = e.copy()  # ideal electric actuator, one cycle late (settled after 6 s)
    demand = y[:, Y_FORCE_DEMAND_N]
    assert np.all(demand > 0)
    assert np.array_equal(y[:, Y_AIR_FORCE_N], air)
    if blended:
        assert e[0] > 0 and e[2] > 0 and e[1] == 0.0
        assert air.sum() + e.sum() == pytest.approx(demand.sum(), rel=1e-6)
        assert air[0] == pytest.approx(0.0, abs=1e-9)  # motor bogies braked electrically
    else:
        assert np.all(e == 0.0) and np.allclose(air, demand, rtol=1e-12)
    assert not np.any((y[:, Y_INLET] > 0) & (y[:, Y_EXHAUST] > 0))


def test_wrapper_without_allocation_brakes_own_demand_and_flags_it(packed, inputs):
    bcu = Bcu(packed(), 0)
    bcu.u[:] = inputs()
    bcu.set_inputs(
        mode=MODE_SERVICE, demand_m_s2=0.5, blended=1.0, ref_speed_m_s=10.0, axle_speed0_m_s=10.0, axle_speed1_m_s=10.0
    )
    for _ in range(100):
        bcu.demand()
        bcu.control(None)
    assert bcu.y[Y_AIR_FORCE_N] == bcu.y[Y_FORCE_DEMAND_N] > 0
    assert int(bcu.y[Y_FAULTS]) & FAULT_BLEND_STALE
    bcu.step()  # step() = own demand as the allocation: no fault
    assert int(bcu.y[Y_FAULTS]) & FAULT_BLEND_STALE == 0
    assert bcu.outputs()["air_force_n"] == bcu.y[Y_AIR_FORCE_N]
    with pytest.raises(KeyError, match="unknown BCU input 'speed'"):
        bcu.set_inputs(speed=3.0)


def test_prefill_below_the_fade_start_plus_lead(packed, inputs, control_params, chain):
    bl = control_params.blending
    p = packed()
    rig = chain.bogies[0]
    p_prefill = P_ATM_PA + rig.return_spring_n / rig.piston_area_m2 + bl.prefill_margin_kpa * 1e3
    a = 0.7
    v_prefill = kmh_to_m_s(bl.fade_start_kmh) + a * bl.prefill_lead_time_s
    for v, expect in ((v_prefill + 0.3, False), (v_prefill - 0.3, True)):
        bcu = Bcu(p, 0)
        bcu.u[:] = inputs()
        bcu.set_inputs(
            mode=MODE_SERVICE, demand_m_s2=a, blended=1.0, ref_speed_m_s=v, axle_speed0_m_s=v, axle_speed1_m_s=v
        )
        for _ in range(150):  # a_cmd reaches a after a/j_max ≈ 0.93 s
            bcu.demand()
            bcu.control(0.0)  # the electric brake carries all of this motor bogie's demand
        assert bcu.y[Y_PREFILL] == float(expect)
        assert bcu.y[Y_TARGET_PA] == pytest.approx(p_prefill if expect else P_ATM_PA, rel=1e-12)


def test_implausible_sensor_pressure_shuts_both_valves(packed, inputs):
    bcu = Bcu(packed(), 1)
    bcu.u[:] = inputs()
    bcu.set_inputs(mode=2.0, v1_pressure_pa=float("nan"))
    bcu.step()
    assert bcu.y[Y_INLET] == 0.0 and bcu.y[Y_EXHAUST] == 0.0 and int(bcu.y[Y_FAULTS]) & FAULT_SENSOR
