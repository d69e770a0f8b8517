"""Solenoid valve dead time and first-order area ramp (physics.md §2.3)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from hilbench.config.loader import load_section
from hilbench.paths import DEFAULT_CONFIG
from hilbench.physics import pneumatics as pn
from hilbench.physics.pneumatic_params import EpBrakeParams

DT = 1e-3


def setup(dead_s: float, tau_s: float) -> tuple[np.ndarray, np.ndarray]:
    prm = load_section(EpBrakeParams, DEFAULT_CONFIG, "ep_brake")
    prm = replace(prm, inlet_valve=replace(prm.inlet_valve, dead_time_s=dead_s, ramp_time_constant_s=tau_s))
    p = pn.pack_ep(prm, 1, 1)
    return pn.ep_initial_state(p, 1), p


@pytest.mark.parametrize("dead_s, tau_s", [(0.010, 0.005), (0.0, 0.003), (0.020, 0.010)])
def test_opening_follows_dead_time_then_exponential_ramp(dead_s: float, tau_s: float) -> None:
    x, p = setup(dead_s, tau_s)
    u = pn.X_UNIT0
    t = np.arange(1, 101) * DT
    s = np.zeros_like(t)
    flow = np.zeros_like(t)
    for k in range(t.size):
        pn.ep_step(x, p, 1, np.ones(1), np.zeros(1), DT)
        s[k] = x[u + pn.U_IN_OPEN]
        flow[k] = x[u + pn.U_MDOT_IN]
    expected = np.where(t <= dead_s, 0.0, 1.0 - np.exp(-(t - dead_s) / tau_s))
    assert s == pytest.approx(expected, abs=1e-6)
    assert np.all(flow[t <= dead_s] == 0.0) and np.all(flow[t > dead_s] > 0.0)


def test_closing_has_the_same_dead_time_and_ramp() -> None:
    x, p = setup(0.010, 0.005)
    u = pn.X_UNIT0
    for _ in range(200):
        pn.ep_step(x, p, 1, np.ones(1), np.zeros(1), DT)
    assert x[u + pn.U_IN_OPEN] == 1.0
    s = []
    for _ in range(40):
        pn.ep_step(x, p, 1, np.zeros(1), np.zeros(1), DT)
        s.append(x[u + pn.U_IN_OPEN])
    t = np.arange(1, 41) * DT
    assert np.array(s) == pytest.approx(np.where(t <= 0.010, 1.0, np.exp(-(t - 0.010) / 0.005)), abs=1e-6)


def test_pulse_shorter_than_the_dead_time_does_not_open_the_valve() -> None:
    x, p = setup(0.010, 0.005)
    u = pn.X_UNIT0
    for k in range(50):
        pn.ep_step(x, p, 1, np.full(1, 1.0 if k < 6 else 0.0), np.zeros(1), DT)
        assert x[u + pn.U_IN_OPEN] == 0.0
    assert x[u + pn.U_M2] == pytest.approx(101325.0 * 0.004 / (287.05 * 293.15), rel=1e-12)


def test_exhaust_vents_the_cylinder_to_atmosphere() -> None:
    x, p = setup(0.010, 0.005)
    for _ in range(3000):
        pn.ep_step(x, p, 1, np.ones(1), np.zeros(1), DT)
    assert pn.ep_pressures_kpa_g(x, 0)[1] > 500.0
    for _ in range(10000):
        pn.ep_step(x, p, 1, np.zeros(1), np.ones(1), DT)
    v1_kpa, v2_kpa = pn.ep_pressures_kpa_g(x, 0)
    assert abs(v1_kpa) < 0.5 and abs(v2_kpa) < 0.5
