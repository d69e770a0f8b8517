"""blend() in steady states: electric priority, trailer first, fade-out, pure air / emergency never electric.

``blend`` keeps a state (the TCU model and the shaped demand), so a split is judged once it
has settled: the same inputs for several seconds with an ideal electric actuator
(achieved = the request of the previous cycle).  The dynamics are in test_blend_dynamics.py.
"""

from __future__ import annotations

import numpy as np
import pytest

from hilbench.control import blend, blend_init
from hilbench.units import G_M_S2, kmh_to_m_s

MOTOR = np.array([1.0, 0.0, 1.0])
MASS = np.array([33000.0, 31000.0, 33000.0])  # AW0 Mc, T, Mc
RHO = np.array([0.12, 0.07, 0.12])
MU = 0.16  # the design adhesion in the shipped params
F0, P_E = 70e3, 1.5e6  # electric brake per motor car: max force, max power (train side)
V_F1, V_F0 = kmh_to_m_s(10.0), kmh_to_m_s(3.0)  # the electric actuator's own fade
SETTLE_CYCLES = 600  # 6 s: ≥ 20 time constants of the TCU model and of the demand shaping (0.3 s each)


def demands(a):
    per_car = (1 + RHO) * MASS * a
    return np.repeat(per_car / 2, 2), np.repeat(MU * MASS * G_M_S2 / 2, 2)


def available(v):
    fade = np.clip((v - V_F0) / (V_F1 - V_F0), 0.0, 1.0)
    cap = min(F0, P_E / max(v, 1e-6)) * fade
    return MOTOR * cap


def settled_blend(p, dem, cap, ok, v):
    """The split once everything has settled, with an ideal electric actuator one cycle late."""
    bs = blend_init(p)
    air, e, achieved = np.zeros(6), np.zeros(3), np.zeros(3)
    for _ in range(SETTLE_CYCLES):
        blend(dem, cap, ok, MOTOR, available(v), achieved, v, p, bs, air, e)
        achieved = np.minimum(e, available(v))
    return air, e


SPEEDS = np.linspace(kmh_to_m_s(60.0), 0.0, 31)


@pytest.mark.parametrize("a", [0.3, 0.64, 1.0])
def test_total_demand_met_at_every_speed_through_fade_out(packed, a):
    p = packed()
    dem, cap = demands(a)
    ok = np.ones(6)
    for v in SPEEDS:
        air, e = settled_blend(p, dem, cap, ok, v)
        total = air.sum() + e.sum()
        assert total == pytest.approx(dem.sum(), rel=1e-6), v
        assert np.all(air >= 0) and np.all(e >= 0) and e[1] == 0.0
        assert e.sum() <= available(v).sum() * (1 + 1e-12) + 1e-9
        assert e[0] <= cap[0] + cap[1] + 1e-9  # adhesion of the motor car


def test_trailer_gets_air_first_and_rises_when_the_electric_brake_fades(packed):
    p = packed(blending__trailer_cover_fraction=0.5)
    dem, cap = demands(0.64)
    ok = np.ones(6)
    trailer_air, motor_air = [], []
    for v in SPEEDS:
        air, e = settled_blend(p, dem, cap, ok, v)
        trailer_air.append(air[2] + air[3])
        motor_air.append(air[[0, 1, 4, 5]].sum())
        if trailer_air[-1] < dem[2] + dem[3] - 1e-3:
            assert motor_air[-1] == pytest.approx(0.0, abs=1e-3), v  # motors only after the trailer is full
    trailer_air, motor_air = np.array(trailer_air), np.array(motor_air)
    # at speed the electric brake carries the motor cars and half the trailer's demand
    assert trailer_air[0] == pytest.approx(0.5 * (dem[2] + dem[3]), rel=1e-6)
    assert motor_air[0] == pytest.approx(0.0, abs=1e-3)
    # trailer air never falls as the train slows, and reaches its full demand once the fade is over
    assert np.all(np.diff(trailer_air) >= -1e-3)
    assert trailer_air[-1] == pytest.approx(dem[2] + dem[3], rel=1e-6)
    assert motor_air[-1] == pytest.approx(dem[[0, 1, 4, 5]].sum(), rel=1e-6)


# no bogie blended (pure air or emergency everywhere), and one bogie of every car not blended
# (a car brakes electrically only with both bogies blended)
@pytest.mark.parametrize("ok", [np.zeros(6), np.array([1.0, 0.0, 0.0, 1.0, 1.0, 0.0])], ids=["none", "one_per_car"])
def test_pure_air_and_emergency_never_request_electric_force(packed, ok):
    p = packed()
    dem, cap = demands(1.2)
    bs = blend_init(p)
    pure_air = ok < 0.5
    for v in SPEEDS:
        air, e = np.zeros(6), np.ones(3)
        blend(dem, cap, ok, MOTOR, available(v), available(v), v, p, bs, air, e)  # even if the TCU reports force
        assert np.all(e == 0.0)
        # at once: no shaping, no waiting for a model
        assert np.array_equal(air[pure_air], dem[pure_air])


def test_a_bogie_out_of_the_blend_brakes_its_own_demand_in_air(packed):
    p = packed()
    dem, cap = demands(0.8)
    ok = np.array([1.0, 1.0, 1.0, 1.0, 0.0, 1.0])  # rear motor car: one bogie in emergency/fallback
    air, e = settled_blend(p, dem, cap, ok, kmh_to_m_s(40.0))
    assert e[2] == 0.0 and air[4] == pytest.approx(dem[4])
    assert air.sum() + e.sum() == pytest.approx(dem.sum(), rel=1e-6)


@pytest.mark.parametrize("out", [4, 2], ids=["motor_car", "trailer_car"])
def test_the_partner_of_a_bogie_out_of_the_blend_brakes_its_own_demand_at_once(packed, out):
    """Its car brakes no electric force, so there is nothing to blend with: from the first cycle
    of a build-up both bogies of the car brake their own demand in air, like a pure-air bogie.
    Before the fix the partner stayed in the blended set and its air followed the shaped,
    TCU-delayed reference: bogie 6 (rear motor car) got 0 N for the first 0.45 s of a 0.8 m/s²
    build-up while its partner braked 14.8 kN."""
    p = packed()
    dem, cap = demands(0.8)
    ok = np.ones(6)
    ok[out] = 0.0
    partner = out ^ 1
    bs = blend_init(p)
    air, e, achieved = np.zeros(6), np.zeros(3), np.zeros(3)
    v = kmh_to_m_s(40.0)
    for _ in range(100):  # 1 s of build-up from rest, ideal electric actuator one cycle late
        blend(dem, cap, ok, MOTOR, available(v), achieved, v, p, bs, air, e)
        achieved = np.minimum(e, available(v))
        assert air[partner] == dem[partner] and air[out] == dem[out]
        assert e[out // 2] == 0.0


def test_electric_request_is_capped_by_design_adhesion(packed):
    p = packed(blending__trailer_cover_fraction=1.0)
    dem, cap = demands(1.0)
    bs = blend_init(p)
    air, e = np.zeros(6), np.zeros(3)
    big = np.array([1e6, 0.0, 1e6])
    for _ in range(SETTLE_CYCLES):  # the request may lead the demand, never the cap
        blend(dem, cap, np.ones(6), MOTOR, big, e.copy(), kmh_to_m_s(30.0), p, bs, air, e)
        assert e[0] <= MU * MASS[0] * G_M_S2 * (1 + 1e-12)
    assert e[0] == pytest.approx(MU * MASS[0] * G_M_S2, rel=1e-12)  # both bogies' μ·m·g/2
    assert e.sum() < dem.sum()
    assert air.sum() + e.sum() == pytest.approx(dem.sum(), rel=1e-6)
