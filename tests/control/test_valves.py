"""Valve logic on an analytic two-chamber plant written here: V1 (sensor) behind the valves,
a tube orifice to the brake cylinder V2, valve dead time.  V1 overshoots V2 while charging."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hilbench.control import bcu_init
from hilbench.control.layout import S_RATE_FILL
from hilbench.control.pack import P_ERROR_BAND_PA, P_FILL_RATE_PA_S
from hilbench.control.valves import valve_step
from hilbench.units import P_ATM_PA

RT = 287.05 * 293.15  # isothermal air
P_SUPPLY = 900e3
CYCLE = 0.01
H = 1e-4  # plant step


def psi(r: float) -> float:
    """Normalised orifice flow vs downstream/upstream ratio: choked below b = 0.5, elliptic above,
    linear in the last 0.5 % so the explicit plant stays smooth at equal pressures."""
    b, r_lin = 0.5, 0.995
    if r <= b:
        return 1.0
    if r < r_lin:
        return math.sqrt(1.0 - ((r - b) / (1.0 - b)) ** 2)
    return math.sqrt(1.0 - ((r_lin - b) / (1.0 - b)) ** 2) * (1.0 - r) / (1.0 - r_lin)


def flow(c: float, p_a: float, p_b: float) -> float:
    """Mass flow a → b [kg/s] through an orifice of conductance c [kg/(s·Pa)]."""
    if p_a >= p_b:
        return c * p_a * psi(p_b / p_a)
    return -c * p_b * psi(p_a / p_b)


class Plant:
    def __init__(self, v1=1e-4, v2=4e-3, c_in=1.5e-8, c_tube=1.5e-8, c_ex=2.0e-8, dead_s=0.01, leak_c=0.0, p0=P_ATM_PA):
        self.v1, self.v2, self.c_in, self.c_tube, self.c_ex, self.leak = v1, v2, c_in, c_tube, c_ex, leak_c
        self.p1 = self.p2 = p0
        self.delay = [(0.0, 0.0)] * round(dead_s / H)
        self.v1_max_minus_v2 = 0.0

    def run(self, inlet: float, exhaust: float, duration_s: float) -> None:
        for _ in range(round(duration_s / H)):
            self.delay.append((inlet, exhaust))
            i, e = self.delay.pop(0)
            m_in = i * flow(self.c_in, P_SUPPLY, self.p1)
            m_ex = e * flow(self.c_ex, self.p1, P_ATM_PA)
            m_t = flow(self.c_tube, self.p1, self.p2)
            m_leak = flow(self.leak, self.p2, P_ATM_PA)
            self.p1 += H * RT / self.v1 * (m_in - m_ex - m_t)
            self.p2 += H * RT / self.v2 * (m_t - m_leak)
            self.v1_max_minus_v2 = max(self.v1_max_minus_v2, self.p1 - self.p2)


def closed_loop(p, plant, target_pa, duration_s, release=False):
    """Run the valve controller every CYCLE on the plant's V1; returns arrays per cycle."""
    s = bcu_init(p, 0)
    rows = []
    n = round(duration_s / CYCLE)
    for k in range(n):
        tgt = target_pa(k * CYCLE) if callable(target_pa) else target_pa
        inlet, exhaust = valve_step(s, p, tgt, plant.p1, release)
        rows.append((k * CYCLE, tgt, plant.p1, plant.p2, inlet, exhaust))
        plant.run(float(inlet), float(exhaust), CYCLE)
    return np.array(rows, dtype=float)


def switches(valves: np.ndarray) -> int:
    return int(np.count_nonzero(np.diff(valves, axis=0).any(axis=1)))


@pytest.mark.parametrize("target_kpa_g", [60.0, 150.0, 300.0, 420.0])
def test_fill_converges_within_epsilon_without_overshoot(packed, control_params, target_kpa_g):
    eps = control_params.valves.error_band_kpa * 1e3
    plant = Plant()
    target = P_ATM_PA + target_kpa_g * 1e3
    r = closed_loop(packed(), plant, target, 5.0)
    t, p1, p2, inlet, exhaust = r[:, 0], r[:, 2], r[:, 3], r[:, 4], r[:, 5]
    assert not np.any((inlet > 0) & (exhaust > 0))
    assert plant.v1_max_minus_v2 > 100e3  # the sensor really overshoots the cylinder
    assert abs(p2[-1] - target) <= eps and abs(p1[-1] - target) <= eps
    assert p2.max() <= target + eps  # approached from one side, no wasted air
    settled = t >= 3.0
    assert np.all(np.abs(p2[settled] - target) <= eps)
    assert switches(r[settled][:, 4:6]) == 0  # lapped once there (no leak in this plant)
    assert switches(r[:, 4:6]) <= 16


def test_fill_time_is_close_to_a_continuous_fill(packed):
    """The settle laps cost little: 90 % of a 300 kPa step within 1.3× the valve-open time."""
    target = P_ATM_PA + 300e3
    open_plant = Plant()
    t_open = 0.0
    while open_plant.p2 < P_ATM_PA + 0.9 * 300e3:
        open_plant.run(1.0, 0.0, CYCLE)
        t_open += CYCLE
    r = closed_loop(packed(), Plant(), target, 4.0)
    t90 = r[np.argmax(r[:, 3] >= P_ATM_PA + 0.9 * 300e3), 0]
    assert t90 <= 1.3 * t_open


@pytest.mark.parametrize("start_kpa_g, target_kpa_g", [(400.0, 150.0), (300.0, 250.0), (200.0, 60.0)])
def test_vent_converges_within_epsilon(packed, control_params, start_kpa_g, target_kpa_g):
    eps = control_params.valves.error_band_kpa * 1e3
    plant = Plant(p0=P_ATM_PA + start_kpa_g * 1e3)
    target = P_ATM_PA + target_kpa_g * 1e3
    r = closed_loop(packed(), plant, target, 6.0)
    assert not np.any((r[:, 4] > 0) & (r[:, 5] > 0))
    assert abs(plant.p2 - target) <= eps and abs(plant.p1 - target) <= eps
    assert r[:, 3].min() >= target - eps
    assert np.all(r[:, 4] == 0)  # never fills on the way down
    assert switches(r[r[:, 0] >= 4.0][:, 4:6]) == 0


def test_leaking_cylinder_is_held_with_bounded_switching(packed, control_params):
    """A leak of ~6 kPa/s is topped up by short pulses: the cylinder stays within [p* − 2ε, p* + ε]."""
    eps = control_params.valves.error_band_kpa * 1e3
    plant = Plant(leak_c=8e-10)
    target = P_ATM_PA + 250e3
    r = closed_loop(packed(), plant, target, 12.0)
    late = r[r[:, 0] >= 4.0]
    leak_kpa_s = 8e-10 * target * psi(P_ATM_PA / target) * RT / 4e-3 / 1e3
    assert 3.0 < leak_kpa_s < 10.0
    assert late[:, 3].min() >= target - 2 * eps and late[:, 3].max() <= target + eps
    pulses = np.count_nonzero(np.diff(late[:, 4]) > 0)
    assert 1 <= pulses <= 8 * 2  # at most 2 top-ups per second over 8 s
    assert not np.any((r[:, 4] > 0) & (r[:, 5] > 0))


def test_ramped_target_is_followed_and_reached(packed, control_params):
    eps = control_params.valves.error_band_kpa * 1e3
    goal = 320e3
    target = lambda t: P_ATM_PA + min(goal, 150e3 * t)  # noqa: E731  (a jerk-limited rise, ~2 s)
    plant = Plant()
    r = closed_loop(packed(), plant, target, 5.0)
    assert abs(plant.p2 - P_ATM_PA - goal) <= eps
    lag = r[:, 1] - r[:, 3]
    assert lag[(r[:, 0] > 0.5) & (r[:, 0] < 2.0)].max() < 60e3  # keeps up while the target moves


def test_full_release_vents_to_atmosphere_then_laps(packed, control_params):
    band = control_params.valves.release_band_kpa * 1e3
    plant = Plant(p0=P_ATM_PA + 300e3)
    r = closed_loop(packed(), plant, P_ATM_PA, 8.0, release=True)
    assert np.all(r[:, 4] == 0)
    assert plant.p1 - P_ATM_PA <= band + 1e3 and plant.p2 - P_ATM_PA <= band + 2e3
    assert r[-1, 5] == 0  # exhaust closed once vented
    assert r[0, 5] == 1 and switches(r[:, 4:6]) == 1  # vents from the first cycle, closes once


class StrokePlant(Plant):
    """Plant with a tread-brake piston: between the return-spring threshold p_thr and the shoe
    contact p_thr + span (the sheet's zero-force pressure: its return spring is stated at the
    working stroke) the cylinder volume grows by ``stroke_m3`` (the slack stroke), so the
    pressure hardly rises while the piston travels (isothermal; V2 = dead volume + stroke)."""

    def __init__(self, p_thr, span=6e3, stroke_m3=1.3e-3, v2=2.5e-3, **kw):
        super().__init__(v2=v2, **kw)  # fills at ~270 kPa/s once the piston is out
        self.p_thr, self.span, self.stroke = p_thr, span, stroke_m3
        self.m2 = self.p2 * self.v2 / RT

    def volume(self, p):
        return self.v2 + self.stroke * min(max((p - self.p_thr) / self.span, 0.0), 1.0)

    def pressure(self, m):
        if m * RT / self.v2 <= self.p_thr:
            return m * RT / self.v2
        if m * RT / (self.v2 + self.stroke) >= self.p_thr + self.span:
            return m * RT / (self.v2 + self.stroke)
        a = self.stroke / self.span  # p·(V0 + a·(p − p_thr)) = m·RT
        b = self.v2 - a * self.p_thr
        return (-b + math.sqrt(b * b + 4 * a * m * RT)) / (2 * a)

    def run(self, inlet, exhaust, duration_s):
        for _ in range(round(duration_s / H)):
            self.delay.append((inlet, exhaust))
            i, e = self.delay.pop(0)
            m_t = flow(self.c_tube, self.p1, self.p2)
            self.p1 += (
                H
                * RT
                / self.v1
                * (i * flow(self.c_in, P_SUPPLY, self.p1) - e * flow(self.c_ex, self.p1, P_ATM_PA) - m_t)
            )
            self.m2 += H * m_t
            self.p2 = self.pressure(self.m2)


def test_pulses_into_the_slack_stroke_do_not_corrupt_the_rate_estimate(packed, chain):
    """A pre-fill to the zero-force pressure lands in the piston's stroke, where air moves the
    piston and the pressure barely rises; the fill-rate estimate must not learn from it, or a
    later ramping target is over-filled (the BC overshot a ramp by ~70 kPa that way)."""
    rig = chain.bogies[0]
    p_zero = P_ATM_PA + rig.return_spring_n / rig.piston_area_m2  # the sheet: spring at the working stroke
    p = packed()
    plant = StrokePlant(p_thr=p_zero - 6e3)  # the 6 kPa slack stroke ends at the zero-force pressure
    goal, ramp_kpa_s, t_ramp = P_ATM_PA + 330e3, 180.0, 2.0
    target = lambda t: p_zero if t < t_ramp else min(goal, p_zero + ramp_kpa_s * 1e3 * (t - t_ramp))  # noqa: E731
    s = bcu_init(p, 0)
    rows = []
    for k in range(round(5.0 / CYCLE)):
        t = k * CYCLE
        inlet, exhaust = valve_step(s, p, target(t), plant.p1, False)
        rows.append((t, target(t), plant.p2, s[S_RATE_FILL]))
        plant.run(float(inlet), float(exhaust), CYCLE)
    r = np.array(rows)
    # this plant fills faster than the nominal rate once the piston is out: any fall of the
    # estimate below it would have been learnt from the stroke
    assert r[:, 3].min() >= p[P_FILL_RATE_PA_S] * (1 - 1e-12)
    assert np.max(r[:, 2] - r[:, 1]) <= 15e3  # no overshoot of the ramping target
    assert abs(r[-1, 2] - goal) <= p[P_ERROR_BAND_PA]


def test_slack_fill_time_takes_up_the_stroke_in_the_first_pulse(packed, chain):
    """With the stroke's fill time configured, a small application from atmosphere reaches its
    target sooner than without, and still from below."""
    rig = chain.bogies[0]
    p_zero = P_ATM_PA + rig.return_spring_n / rig.piston_area_m2
    target = p_zero + 30e3

    def time_to_target(slack_s):
        p = packed(valves__slack_fill_s=slack_s)
        plant = StrokePlant(p_thr=p_zero - 6e3)  # the slack stroke ends at the zero-force pressure
        r = closed_loop(p, plant, target, 3.0)
        reached = np.flatnonzero(r[:, 3] >= target - p[P_ERROR_BAND_PA])
        return r[reached[0], 0], r[:, 3].max()

    # the stroke volume at the contact pressure, filled through the choked inlet orifice
    plant = StrokePlant(p_thr=p_zero - 6e3)
    stroke_fill_s = plant.stroke * p_zero / RT / (plant.c_in * P_SUPPLY)
    t_without, _ = time_to_target(0.0)
    t_with, peak = time_to_target(stroke_fill_s)
    assert t_with < t_without - 0.05
    assert peak <= target + 15e3
