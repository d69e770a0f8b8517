"""Energy balance over a full stop: KE0 = brake + resistance + dissipation + gravity + KE_end + springs.

KE0 (translation of every body plus wheelset spin incl. motor rotors) is computed here from
the parameters; the model's accumulators give the work of the shoes (at the shoe–wheel
slip, incl. the frame reaction), the electric brake, the running resistance, the dampers,
the rail slide, and the potential energy gained on the gradient.
"""

from __future__ import annotations

import numpy as np
import pytest
from train_support import car_masses, default_params, j_eff, pack, step_until

from hilbench.physics import train as tr
from hilbench.units import kmh_to_m_s, kpa_gauge_to_pa_abs

ENERGY_TERMS = (
    tr.Y_E_KINETIC,
    tr.Y_E_SPRING,
    tr.Y_W_SHOE,
    tr.Y_W_EBRAKE,
    tr.Y_W_SLIDE,
    tr.Y_W_DAMPER,
    tr.Y_W_RESIST,
    tr.Y_E_GRAVITY,
)


def initial_kinetic_energy(params, load_case, v0):
    e = 0.0
    for k in range(3):
        car = params.car(k)
        mc, mb, mw = car_masses(car, load_case)
        rw = car.bogie.wheel_radius_m
        e += 0.5 * (mc + 2 * mb + 4 * mw) * v0**2 + 4 * 0.5 * j_eff(car) * (v0 / rw) ** 2
    return e


CASES = {
    # name: load case, gradient ‰, adhesion, BC kPa(g), e-brake demand per car N, v0 km/h
    "blended_uphill": ("AW2", 10.0, "dry", 150.0, 40e3, 80.0),
    "air_downhill": ("AW0", -15.0, "dry", 320.0, 0.0, 60.0),
    "sliding_locked": ("AW0", 0.0, 0.05, 350.0, 0.0, 60.0),
}


@pytest.mark.parametrize("case", list(CASES))
def test_energy_balance_over_a_full_stop(case):
    load_case, grad, adhesion, bc_kpa, eb_n, v_kmh = CASES[case]
    params = default_params()
    p = pack(params, load_case, grad, adhesion)
    v0 = kmh_to_m_s(v_kmh)
    x = tr.train_initial_state(p, v0)
    ke0 = initial_kinetic_energy(params, load_case, v0)
    first: list[np.ndarray] = []
    y = step_until(
        p,
        x,
        np.full(6, kpa_gauge_to_pa_abs(bc_kpa)),
        np.full(3, eb_n),
        120.0,
        every=lambda yy: first.append(yy.copy()) if not first else None,
    )
    assert y[tr.Y_STOPPED] == 1.0, "the train must stop"
    assert first[0][tr.Y_E_KINETIC] == pytest.approx(ke0, rel=1e-12)
    e_end = sum(y[i] for i in ENERGY_TERMS)
    assert e_end == pytest.approx(ke0, rel=0.005)
    # the scheme closes to ~1e-9; 1e-6 also catches non-conservative (kinematically inconsistent) springs
    assert abs(e_end / ke0 - 1.0) < 1e-6
    assert y[tr.Y_E_KINETIC] < 1e-4 * ke0  # stopped
    for i in (tr.Y_W_SHOE, tr.Y_W_EBRAKE, tr.Y_W_DAMPER, tr.Y_W_RESIST):
        assert y[i] >= 0.0
    assert y[tr.Y_W_SLIDE] >= -1e-9 * ke0
    if eb_n > 0:
        assert y[tr.Y_W_EBRAKE] > 0.05 * ke0
    if isinstance(adhesion, float):
        assert y[tr.Y_W_SLIDE] > 0.2 * ke0  # locked wheels dissipate on the rail
    else:
        assert abs(y[tr.Y_W_SLIDE]) < 1e-6 * ke0  # rolling wheels do not
    if grad > 0:
        assert y[tr.Y_E_GRAVITY] > 0.0
    elif grad < 0:
        assert y[tr.Y_E_GRAVITY] < 0.0
