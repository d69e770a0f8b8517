"""Target BC pressure: §3.6 inversion round-trips through the §1.6 forward force; emergency clamp."""

from __future__ import annotations

import numpy as np
import pytest

from hilbench.control import BogieRigging, BrakeChain, CarLoad, bcu_control, bcu_demand, bcu_init, pack_control
from hilbench.control.layout import (
    FAULT_TARGET_CLAMPED,
    MODE_EMERGENCY,
    MODE_SERVICE,
    N_Y,
    U_AIR_FORCE_N,
    U_AIR_SPRING_PA,
    U_BLENDED,
    U_DEMAND_M_S2,
    U_MODE,
    Y_FAULTS,
    Y_TARGET_PA,
)
from hilbench.control.valves import target_pressure_pa
from hilbench.units import P_ATM_PA

DT = 0.01
M_AW0, M_AW3 = 31000.0, 50400.0
P_AW0, P_AW3 = P_ATM_PA + 340e3, P_ATM_PA + 630e3


def forward_bogie_force_n(p_bc_pa, *, area, spring, ratio, eff, mu, rbr, rw, units, wheelsets=2):
    """§1.6: per wheelset T_p = n_u·μ·F_s·Rbr, F_s = η·i·[(p − p_a)·A − F_rs]₊; rail force T_p/Rw."""
    f_s = eff * ratio * max((p_bc_pa - P_ATM_PA) * area - spring, 0.0)
    return wheelsets * units * mu * f_s * rbr / rw


RIGS = [
    dict(area=0.0324, spring=1000.0, ratio=1.5, eff=0.9, mu=0.30, rbr=0.42, rw=0.42, units=2),  # tread
    dict(area=0.0201, spring=1500.0, ratio=2.8, eff=0.95, mu=0.35, rbr=0.25, rw=0.41, units=2),  # disc
    dict(area=0.0507, spring=0.0, ratio=1.0, eff=1.0, mu=0.25, rbr=0.43, rw=0.43, units=1),
]


def chain_with(rig):
    bogie = BogieRigging(
        piston_area_m2=rig["area"],
        return_spring_n=rig["spring"],
        lever_ratio=rig["ratio"],
        lever_efficiency=rig["eff"],
        shoe_mu=rig["mu"],
        brake_radius_m=rig["rbr"],
        wheel_radius_m=rig["rw"],
        units_per_wheelset=rig["units"],
    )
    car = CarLoad(
        is_motor=False, mass_aw0_kg=M_AW0, mass_aw3_kg=M_AW3, air_spring_aw0_pa=P_AW0, air_spring_aw3_pa=P_AW3
    )
    return BrakeChain(cars=(car,), bogies=(bogie, bogie))


@pytest.mark.parametrize("rig", RIGS)
@pytest.mark.parametrize("force_n", [500.0, 5e3, 12.4e3, 30e3])
def test_inversion_round_trips_through_the_forward_formula(control_params, rig, force_n):
    p = pack_control(control_params, chain_with(rig))
    p_bc = target_pressure_pa(p, 1, force_n)
    assert forward_bogie_force_n(p_bc, **rig) == pytest.approx(force_n, rel=1e-12)


def controller_target(p, u, mode, air_force_n, air_spring_pa, n=3, blended=0.0):
    s, y = bcu_init(p, 0), np.zeros(N_Y)
    u[U_MODE], u[U_DEMAND_M_S2], u[U_AIR_SPRING_PA], u[U_BLENDED] = mode, 0.5, air_spring_pa, blended
    u[U_AIR_FORCE_N] = air_force_n
    for _ in range(n):
        bcu_demand(s, p, u, y, DT)
        bcu_control(s, p, u, y, DT)
    return y


@pytest.mark.parametrize("air_spring_pa, mass", [(P_AW0, M_AW0), (P_AW3, M_AW3)])
def test_target_clamped_to_the_emergency_maximum_for_the_load(control_params, inputs, air_spring_pa, mass):
    rig = RIGS[0]
    params = control_params
    p = pack_control(params, chain_with(rig))
    rho = params.load.rotating_mass_factor_trailer
    f_emergency = (1 + rho) * mass * params.demand.emergency_decel_m_s2 / 2
    # the pressure that gives the emergency force, found from the forward formula by bisection
    lo, hi = P_ATM_PA, P_ATM_PA + 2e6
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if forward_bogie_force_n(mid, **rig) < f_emergency else (lo, mid)
    p_cap = min(lo, P_ATM_PA + params.pressure.bc_max_kpa_g * 1e3)
    y = controller_target(p, inputs(), MODE_EMERGENCY, 0.0, air_spring_pa, n=200)
    assert y[Y_TARGET_PA] == pytest.approx(p_cap, rel=1e-9)
    # an absurd allocation to a blended bogie is clamped too, and flagged
    y = controller_target(p, inputs(), MODE_SERVICE, 5 * f_emergency, air_spring_pa, blended=1.0)
    assert y[Y_TARGET_PA] == pytest.approx(p_cap, rel=1e-9) and int(y[Y_FAULTS]) & FAULT_TARGET_CLAMPED


def test_absolute_ceiling_applies_when_below_the_emergency_pressure(control_params, change, inputs):
    params = change(control_params, pressure__bc_max_kpa_g=150.0)
    p = pack_control(params, chain_with(RIGS[0]))
    y = controller_target(p, inputs(), MODE_EMERGENCY, 0.0, P_AW3, n=5)
    assert y[Y_TARGET_PA] == pytest.approx(P_ATM_PA + 150e3, rel=1e-12)
