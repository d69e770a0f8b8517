"""The shoe friction μ_s(v) of the train model against numpy's piecewise-linear interpolation.

``shoe_mu`` evaluates the packed table as μ_0 + Σ slope·clamp(...) (no search, no division); it
must be np.interp of the configured table × friction level — flat beyond both ends, the table
values at its points — for any table length the parameters allow, and ``bc_pressure_for_torque``
must stay the inverse of ``brake_torque_capacity``.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from train_support import default_params

from hilbench.physics import train as tr
from hilbench.physics.train_forces import bc_pressure_for_torque, brake_torque_capacity, shoe_mu
from hilbench.physics.train_params import MAX_MU_POINTS, Track
from hilbench.units import P_ATM_PA, kmh_to_m_s

TABLES = {
    "one point": ((30.0,), (0.3,)),
    "two points": ((0.0, 100.0), (0.4, 0.2)),
    "shipped-like": ((0.0, 40.0, 80.0, 120.0), (0.33, 0.31, 0.29, 0.28)),
    "eight, rising and falling": (
        tuple(float(v) for v in np.linspace(5.0, 145.0, MAX_MU_POINTS)),
        (0.25, 0.35, 0.31, 0.33, 0.2, 0.22, 0.4, 0.1),
    ),
}


@pytest.mark.parametrize("name", list(TABLES))
def test_shoe_mu_is_the_interpolated_table(name: str) -> None:
    speeds_kmh, mus = TABLES[name]
    params = default_params()
    car = params.car(0)
    brake = dataclasses.replace(car.brake, friction_speed_kmh=speeds_kmh, friction_coefficient=mus)
    car = dataclasses.replace(car, brake=brake)
    params = dataclasses.replace(params, car_types={**params.car_types, params.formation[0]: car})
    p = tr.pack_train(params, "AW0", Track())
    c = tr.P_CAR0
    probe_kmh = np.concatenate([np.linspace(0.0, 160.0, 641), np.array(speeds_kmh), [1e-9, 200.0]])
    for v_kmh in probe_kmh:
        v = kmh_to_m_s(float(v_kmh))
        expect = brake.friction_level * float(np.interp(v_kmh, speeds_kmh, mus))
        assert shoe_mu(p, c, v) == pytest.approx(expect, rel=1e-12, abs=1e-15), v_kmh
        assert shoe_mu(p, c, -v) == shoe_mu(p, c, v)  # of the speed's magnitude
        t = brake_torque_capacity(p, c, P_ATM_PA + 300e3, v)
        assert bc_pressure_for_torque(p, c, t, v) == pytest.approx(P_ATM_PA + 300e3, rel=1e-12)
