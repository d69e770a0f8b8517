"""blend() in time: build-up, fade-out and TCU faults on synthetic plants written here.

Plants (independent of the controller code): the electric brake of physics.md §1.6 per motor
car — a dead time and a first-order lag integrated exactly at 1 ms, capped by its availability
— and an air brake per bogie whose force follows its allocation after a pure delay.  The train
speed is prescribed (constant deceleration), the bogie demands are (1+ρ)·m·a_cmd/2 with a_cmd
jerk-limited here.  Figures are checked against closed forms or bounds derived in the test.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
import pytest

from hilbench.control import blend, blend_init
from hilbench.units import G_M_S2, kmh_to_m_s

CYCLE = 0.01
H = 1e-3
MOTOR = np.array([1.0, 0.0, 1.0])
MASS = np.array([33000.0, 31000.0, 33000.0])  # AW0 Mc, T, Mc
RHO = np.array([0.12, 0.07, 0.12])
MU = 0.16
F0, P_E = 70e3, 1.5e6
V_F1, V_F0 = kmh_to_m_s(10.0), kmh_to_m_s(3.0)
JERK = 0.75


def available(v: float) -> np.ndarray:
    fade = min(max((v - V_F0) / (V_F1 - V_F0), 0.0), 1.0)
    return MOTOR * min(F0, P_E / max(v, 1e-6)) * fade


class Tcu:
    """F' = (min(F_cmd(t − τ), F_avail) − F)/T, F ≤ F_avail, exact for inputs held over 1 ms."""

    def __init__(self, dead_s: float, lag_s: float, scale: float = 1.0) -> None:
        self.queue = deque([np.zeros(3)] * round(dead_s / H))
        self.f = np.zeros(3)
        self.decay = math.exp(-H / lag_s)
        self.scale = scale  # < 1: a TCU that delivers only part of what it is asked

    def run(self, cmd: np.ndarray, avail: np.ndarray) -> np.ndarray:
        for _ in range(round(CYCLE / H)):
            self.queue.append(cmd.copy())
            u = np.minimum(self.queue.popleft() * self.scale, avail)
            self.f = np.minimum(u + (self.f - u) * self.decay, avail)
        return self.f


class AirDelay:
    """Each bogie's air force = its allocation ``dead_s`` earlier."""

    def __init__(self, dead_s: float) -> None:
        self.queue = deque([np.zeros(6)] * round(dead_s / CYCLE))

    def run(self, alloc: np.ndarray) -> np.ndarray:
        self.queue.append(alloc.copy())
        return self.queue.popleft()


@dataclass
class Run:
    t: np.ndarray
    v: np.ndarray
    demand: np.ndarray  # Σ bogie demand, N
    electric: np.ndarray  # Σ achieved electric force, N
    air: np.ndarray  # Σ air force, N
    alloc: np.ndarray  # air allocation per bogie, N (rows: cycles)
    wanted: np.ndarray  # want·φ(v) (the electric force the fade asks for), N

    @property
    def total(self) -> np.ndarray:
        return self.electric + self.air


def simulate(p, a_goal, v0_kmh, decel, duration_s, tcu, air_dead_s, a_start=0.0) -> Run:
    """Blended service brake: a_cmd ramps from a_start to a_goal at JERK, v(t) = v0 − decel·t."""
    bs = blend_init(p)
    air_plant = AirDelay(air_dead_s)
    cap = np.repeat(MU * MASS * G_M_S2 / 2, 2)
    ok = np.ones(6)
    air, e, achieved = np.zeros(6), np.zeros(3), np.zeros(3)
    a_cmd = a_start
    rows = []
    cover = 0.55
    for k in range(round(duration_s / CYCLE)):
        t = k * CYCLE
        v = max(kmh_to_m_s(v0_kmh) - decel * t, 0.0)
        a_cmd = min(a_goal, a_cmd + JERK * CYCLE)
        dem = np.repeat((1 + RHO) * MASS * a_cmd / 2, 2)
        avail = available(v)
        blend(dem, cap, ok, MOTOR, avail, achieved, v, p, bs, air, e)
        achieved = tcu.run(e, avail).copy()
        air_now = air_plant.run(air)
        phi = min(max((v - V_F0) / (V_F1 - V_F0), 0.0), 1.0)
        wanted = (dem[[0, 1, 4, 5]].sum() + cover * dem[[2, 3]].sum()) * phi
        rows.append((t, v, dem.sum(), achieved.sum(), air_now.sum(), *air, wanted))
    r = np.array(rows)
    return Run(t=r[:, 0], v=r[:, 1], demand=r[:, 2], electric=r[:, 3], air=r[:, 4], alloc=r[:, 5:11], wanted=r[:, 11])


def lagged_ramp(t: np.ndarray, level: float, ramp_s: float, lag_s: float) -> np.ndarray:
    """First-order lag (time constant lag_s) of a ramp 0 → level over ramp_s, then constant."""
    out = np.zeros_like(t)
    up = (t > 0) & (t <= ramp_s)
    out[up] = level / ramp_s * (t[up] - lag_s * (1 - np.exp(-t[up] / lag_s)))
    y1 = level / ramp_s * (ramp_s - lag_s * (1 - math.exp(-ramp_s / lag_s)))
    late = t > ramp_s
    out[late] = level + (y1 - level) * np.exp(-(t[late] - ramp_s) / lag_s)
    return out


@pytest.fixture
def shipped(packed, control_params):
    """Shipped parameters; the plant matches the modelled TCU and air response."""
    bl = control_params.blending
    return packed(), bl.ebrake_dead_time_s, bl.ebrake_lag_s, bl.air_response_time_s, bl.build_up_lag_s


def test_build_up_follows_the_shaped_demand_without_overshoot(shipped):
    """At speed the total follows the jerk-limited demand through the build-up lag after the TCU
    dead time (closed form), never above the demand, no faster than the demand's own ramp, and
    the motor bogies get no air for an electric brake that is still building up."""
    p, dead, lag, air_dead, build_lag = shipped
    a = 0.76
    run = simulate(p, a, 45.0, 0.0, 4.0, Tcu(dead, lag), air_dead)
    level = ((1 + RHO) * MASS).sum() * a
    ramp_s = a / JERK
    # the demand itself (sampled after the cycle's jerk step): a_cmd(t) = min(a, JERK·(t + cycle))
    expected = lagged_ramp(run.t + CYCLE - dead, level, ramp_s, build_lag)
    assert np.max(np.abs(run.total - expected)) <= 0.03 * level
    assert np.all(run.total <= run.demand * 1.005 + 1e-6)  # the baseline overshot by 16 %
    window = round(0.5 / CYCLE)
    rate = (run.total[window:] - run.total[:-window]) / 0.5
    assert rate.max() <= level / ramp_s * 1.02  # jerk of the total ≤ that of the demand
    assert np.all(run.alloc[:, [0, 1, 4, 5]] == 0.0)  # electric builds up on its own
    t95 = run.t[np.argmax(run.total >= 0.95 * level)]
    assert t95 <= ramp_s + dead + 3 * build_lag


@pytest.mark.parametrize("a", [0.5, 0.76, 1.0])
def test_fade_out_keeps_the_total_and_fades_the_electric_force_along_the_ramp(shipped, control_params, a):
    """From speed to standstill through the fade the physical total stays within 3 % of the
    demand, and the achieved electric force follows want·φ(v): it lags the ramp only by what the
    dead time (and the rate filter) cost at its start, r·(τ_d + τ_f), not by τ_d + T_e."""
    p, dead, lag, air_dead, _ = shipped
    v0_kmh = 25.0
    run = simulate(p, a, v0_kmh, a, kmh_to_m_s(v0_kmh) / a + 0.5, Tcu(dead, lag), air_dead, a_start=a)
    settled = run.t >= 3.0  # the fade starts at 10 km/h: ≥ 4.1 s
    level = run.demand[-1]
    assert np.max(np.abs(run.total[settled] - level)) <= 0.03 * level
    w0 = run.wanted[settled][0]
    fade_rate = w0 * a / (V_F1 - V_F0)
    lag_allowed = fade_rate * (dead + control_params.blending.rate_filter_s) + 0.01 * w0
    assert np.max(np.abs(run.electric[settled] - run.wanted[settled])) <= lag_allowed
    assert lag_allowed < fade_rate * (dead + lag)  # tighter than an uncompensated TCU
    assert run.electric[-1] == 0.0 and run.air[-1] == pytest.approx(level)


def test_slower_tcu_than_modelled_stays_within_its_timing_error(shipped):
    """A TCU 50 ms slower in dead time and 100 ms in lag than the blending assumes: through the
    fade the total errs by at most the fade rate × the timing error (+1 %)."""
    p, dead, lag, air_dead, _ = shipped
    a, v0_kmh = 0.76, 15.0
    run = simulate(p, a, v0_kmh, a, kmh_to_m_s(v0_kmh) / a + 0.5, Tcu(dead + 0.05, lag + 0.1), air_dead, a_start=a)
    level = run.demand[-1]
    fade_rate = run.wanted[run.t >= 2.0][0] * a / (V_F1 - V_F0)  # N/s while φ ramps
    bound = fade_rate * (0.05 + 0.1) + 0.01 * level
    settled = run.t >= 3.0
    assert np.max(np.abs(run.total[settled] - level)) <= bound
    assert bound < 0.08 * level  # the bound itself is meaningful


def test_tcu_that_delivers_half_is_covered_by_air(shipped):
    """The measured model error (achieved − model) is credited: a TCU delivering half of each
    request leaves the total at the demand once settled."""
    p, dead, lag, air_dead, _ = shipped
    run = simulate(p, 0.76, 45.0, 0.0, 8.0, Tcu(dead, lag, scale=0.5), air_dead)
    late = run.t >= 5.0
    assert np.allclose(run.total[late], run.demand[late], rtol=1e-3)
    assert run.alloc[late][:, [0, 1, 4, 5]].min() > 0.0  # the motor bogies make up the electric shortfall


def test_trailer_air_rises_no_faster_than_its_cylinder_fills(shipped, control_params, chain):
    """A TCU that stops delivering at speed: the total allocation covers the whole demand at once,
    the trailer's share grows at most at fill_rate·A_p·gain per second, the motors take the rest."""
    p, dead, lag, air_dead, _ = shipped
    bs = blend_init(p)
    dem = np.repeat((1 + RHO) * MASS * 0.76 / 2, 2)
    cap = np.repeat(MU * MASS * G_M_S2 / 2, 2)
    air, e = np.zeros(6), np.zeros(3)
    v = kmh_to_m_s(40.0)
    tcu = Tcu(dead, lag)
    achieved = np.zeros(3)
    for _ in range(600):  # settled blended braking
        blend(dem, cap, np.ones(6), MOTOR, available(v), achieved, v, p, bs, air, e)
        achieved = tcu.run(e, available(v)).copy()
    trailer_before = air[2]
    rig = chain.bogies[2]
    rate = control_params.valves.fill_rate_kpa_s * 1e3 * rig.piston_area_m2 * rig.force_gain
    shares = []
    for _ in range(100):  # the TCU reports nothing any more (and its availability vanishes)
        blend(dem, cap, np.ones(6), MOTOR, np.zeros(3), np.zeros(3), v, p, bs, air, e)
        shares.append(air.copy())
    shares = np.array(shares)
    assert np.allclose(shares.sum(axis=1), dem.sum(), rtol=1e-6)  # all of it in air, at once
    steps = np.diff(np.concatenate([[trailer_before], shares[:, 2]]))
    assert steps.max() <= rate * CYCLE * (1 + 1e-9)
    assert shares[-1, 2] == pytest.approx(dem[2], rel=1e-9)  # trailer full after ≈ 0.5 s
    assert shares[0, 0] > 0.0 and shares[-1, 0] == pytest.approx(dem[0], rel=1e-9)
