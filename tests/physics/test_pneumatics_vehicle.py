"""Vehicle brake cylinder: quasi-static piston with return spring and slack (physics.md §2.4)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from hilbench.config.loader import load_section
from hilbench.paths import DEFAULT_CONFIG
from hilbench.physics import pneumatics as pn
from hilbench.physics.pneumatic_params import EpBrakeParams

P_A = 101325.0
DT = 1e-3


def test_piston_stroke_volume_and_work_follow_the_quasi_static_law() -> None:
    prm = load_section(EpBrakeParams, DEFAULT_CONFIG, "ep_brake")
    prm = replace(prm, brake_cylinder=replace(prm.brake_cylinder, mode="vehicle"))
    pi, n_cyl = prm.brake_cylinder.piston, prm.brake_cylinder.count
    assert pi is not None
    p = pn.pack_ep(prm, 1, 1)
    x = pn.ep_initial_state(p, 1)
    u = pn.X_UNIT0
    e0 = pn.ep_energy_inventory_j(x, p, 1)[0]
    n = 3000
    p2, xp, v2 = np.zeros(n), np.zeros(n), np.zeros(n)
    for k in range(n):  # slow PWM fill: 20 ms open every 200 ms
        pn.ep_step(x, p, 1, np.full(1, 1.0 if k % 200 < 20 else 0.0), np.zeros(1), DT)
        p2[k], xp[k], v2[k] = x[u + pn.U_P2], x[u + pn.U_XP], x[u + pn.U_V2]
    stroke = np.clip(
        ((p2 - P_A) * pi.piston_area_m2 - pi.return_spring_preload_n) / pi.return_spring_stiffness_n_m,
        0.0,
        pi.slack_stroke_m,
    )
    assert xp == pytest.approx(stroke, abs=1e-9)
    assert v2 == pytest.approx(n_cyl * (pi.dead_volume_m3 + pi.piston_area_m2 * stroke), rel=1e-12)
    assert xp.min() == 0.0 and xp.max() == pytest.approx(pi.slack_stroke_m, rel=1e-12)  # rest → shoe contact
    moving = (xp > 0.0) & (xp < pi.slack_stroke_m)
    assert moving.sum() > 50
    # work on the pistons ∫p dV, integrated here, and the first law with it
    w = np.sum(0.5 * (p2[1:] + p2[:-1]) * np.diff(v2))
    e, h_in, h_out, q, w_code = pn.ep_energy_inventory_j(x, p, 1)
    assert w_code == pytest.approx(w, rel=0.01)
    assert e - h_in + h_out - q + w_code == pytest.approx(e0, rel=1e-9)
