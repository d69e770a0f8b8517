"""Hold with the valves closed: wall heat exchange with τ = m·c_v/(h·A) (physics.md §2.2)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from hilbench.config.loader import load_section
from hilbench.paths import DEFAULT_CONFIG
from hilbench.physics import pneumatics as pn
from hilbench.physics.pneumatic_params import EpBrakeParams

R = 287.05
CV = R / (1.4 - 1.0)
DT = 1e-3


def test_hold_relaxes_to_wall_temperature_with_the_thermal_time_constants() -> None:
    prm = load_section(EpBrakeParams, DEFAULT_CONFIG, "ep_brake")
    # a 10 mL output chamber: the BC is then (almost) a closed rigid chamber in the hold
    prm = replace(prm, output_chamber=replace(prm.output_chamber, volume_m3=1e-5, wall_area_m2=2e-3))
    p = pn.pack_ep(prm, 1, 1)
    x = pn.ep_initial_state(p, 1)
    u = pn.X_UNIT0
    for _ in range(1000):  # charge 1 s
        pn.ep_step(x, p, 1, np.ones(1), np.zeros(1), DT)
    for _ in range(300):  # inlet closed: V1 blows down into V2 and the two equalise
        pn.ep_step(x, p, 1, np.zeros(1), np.zeros(1), DT)
    t_w = prm.ambient_temperature_k
    oc, bc = prm.output_chamber, prm.brake_cylinder
    m = np.array([x[u + pn.U_M1], x[u + pn.U_M2]])
    t0 = np.array([x[u + pn.U_T1], x[u + pn.U_T2]])
    ha = np.array([oc.heat_transfer_w_m2k * oc.wall_area_m2, bc.heat_transfer_w_m2k * bc.wall_area_m2 * bc.count])
    tau = m * CV / ha
    assert t0[1] > t_w + 30.0  # charging heated the BC air
    n = int(round(2.0 * tau[1] / DT))
    t = np.arange(1, n + 1) * DT
    temp2 = np.zeros(n)
    pres = np.zeros(n)
    for k in range(n):
        pn.ep_step(x, p, 1, np.zeros(1), np.zeros(1), DT)
        temp2[k] = x[u + pn.U_T2]
        pres[k] = x[u + pn.U_P2]
    slope, _ = np.polyfit(t, np.log(temp2 - t_w), 1)  # T − T_w ∝ exp(−t/τ)
    assert -1.0 / slope == pytest.approx(tau[1], rel=0.005)
    assert np.all(np.diff(pres) < 0.0)  # the BC pressure sags monotonically
    # closed form for the pressure: p·V = R·Σ m_i·(T_w + (T_i0 − T_w)·exp(−t/τ_i)) → m·R·T_w/V
    v = oc.volume_m3 + bc.volume_m3 * bc.count
    p_cf = R / v * np.sum(m[:, None] * (t_w + (t0 - t_w)[:, None] * np.exp(-t[None, :] / tau[:, None])), axis=0)
    p_inf = R * m.sum() * t_w / v
    assert np.max(np.abs(pres - p_cf)) < 0.005 * (pres[0] - p_inf)
    assert p_inf < pres[-1] < p_inf + 0.2 * (pres[0] - p_inf)
