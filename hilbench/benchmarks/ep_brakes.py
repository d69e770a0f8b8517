"""EP brake benchmark for :data:`hilbench.benchmarks.BENCHMARKS` (``ep_brakes``): µs of compute
per 1 ms step of ``ep_step`` for 6 units (2 per reservoir), in one njit loop; also ``ep_advance``
with the sub-step constants computed once (``ep_step_consts``), as the closed-loop kernel runs it.

Two load cases:

* PWM: the six units charge/hold/vent with staggered 1.6 s patterns, so the inlet or exhaust
  valve of some unit is moving or open most of the time (the closed loop near its target);
* hold: all valves closed, from a charged state (only the tube and the walls are computed).

And the batched kernel (:func:`hilbench.physics.ep_lanes.ep_advance_lanes`, as studies run it):
the PWM load case in ``LANES`` variants side by side, each its own staggered pattern, µs per
variant-step.
"""

from __future__ import annotations

import time

import numpy as np

from hilbench.benchmarks import BenchResult, Figure, time_best
from hilbench.config.loader import load_section
from hilbench.jit import njit
from hilbench.paths import DEFAULT_CONFIG
from hilbench.physics import ep_lanes as el
from hilbench.physics import pneumatics as pn
from hilbench.physics.pneumatic_params import EpBrakeParams

__all__ = ["bench_ep_brakes", "NAME"]

NAME = "ep_brakes"
N_UNITS = 6
UNITS_PER_RESERVOIR = 2
STEP_S = 0.001
REPEATS = 3


@njit(cache=True)
def _loop(x: np.ndarray, p: np.ndarray, n_steps: int, dt_s: float, pwm: bool, hoisted: bool) -> float:
    """``n_steps`` steps of ``ep_step``, or (``hoisted``) of ``ep_advance`` with the sub-step
    constants computed once, as the closed-loop kernel runs it."""
    ic = np.zeros(N_UNITS)
    ec = np.zeros(N_UNITS)
    k_once = pn.ep_step_consts(p, dt_s)
    for k in range(n_steps):
        if pwm:
            t = k * dt_s
            for i in range(N_UNITS):
                phase = (t + 0.27 * i) % 1.6
                ic[i] = 1.0 if phase < 0.4 else 0.0
                ec[i] = 1.0 if 1.2 < phase < 1.3 else 0.0
        if hoisted:
            pn.ep_advance(x, p, N_UNITS, ic, ec, dt_s, k_once)
        else:
            pn.ep_step(x, p, N_UNITS, ic, ec, dt_s)
    return float(x[pn.X_UNIT0 + pn.U_P2])


@njit(cache=True)
def _loop_lanes(
    lanes_x: tuple[np.ndarray, ...],
    p: np.ndarray,
    k: np.ndarray,
    inl: np.ndarray,
    exh: np.ndarray,
    n_steps: int,
    dt_s: float,
) -> float:
    """``n_steps`` steps of ``ep_advance_lanes``; lane l runs the PWM pattern shifted by 0.1 s·l."""
    xa, xu, xr, scratch = lanes_x
    w = el.LANES
    for k_step in range(n_steps):
        t = k_step * dt_s
        for i in range(N_UNITS):
            for lane in range(w):
                phase = (t + 0.27 * i + 0.1 * lane) % 1.6
                inl[i * w + lane] = 1.0 if phase < 0.4 else 0.0
                exh[i * w + lane] = 1.0 if 1.2 < phase < 1.3 else 0.0
        el.ep_advance_lanes(xa, xu, xr, p, k, scratch, N_UNITS, inl, exh, dt_s)
    return float(xu[pn.U_P2 * w])


@njit(cache=True)
def _fill_lanes(
    x: np.ndarray, p: np.ndarray, k: np.ndarray, lanes_x: tuple[np.ndarray, ...], pl: np.ndarray, kl: np.ndarray
) -> None:
    xa, xu, xr, _ = lanes_x
    for lane in range(el.LANES):
        el.put_lane(x, p, k, lane, xa, xu, xr, pl, kl)


def _time_lanes(p: np.ndarray, n: int) -> float:
    """Best of ``REPEATS`` wall seconds of ``n`` steps of the lanes from the vented state."""
    k = np.array(pn.ep_step_consts(p, STEP_S), dtype=np.float64)
    lanes = el.EpLanes(N_UNITS, int(p[pn.P_N_RES]))
    arrays = (lanes.xa, lanes.xu, lanes.xr, lanes.scratch)

    def once() -> None:
        _fill_lanes(pn.ep_initial_state(p, N_UNITS), p, k, arrays, lanes.p, lanes.k)
        _loop_lanes(arrays, lanes.p, lanes.k, lanes.inlet, lanes.exhaust, n, STEP_S)

    once()
    return time_best(once, REPEATS)


def bench_ep_brakes(sim_seconds: float, params: EpBrakeParams | None = None) -> BenchResult:
    """Time ``sim_seconds`` of 1 ms steps, best of 3, per load case."""
    prm = params or load_section(EpBrakeParams, DEFAULT_CONFIG, "ep_brake")
    p = pn.pack_ep(prm, N_UNITS, UNITS_PER_RESERVOIR)
    t0 = time.perf_counter()
    _loop(pn.ep_initial_state(p, N_UNITS), p, 10, STEP_S, True, False)
    _loop(pn.ep_initial_state(p, N_UNITS), p, 10, STEP_S, True, True)
    warm = time.perf_counter() - t0
    n = max(1, int(round(sim_seconds / STEP_S)))
    charged = pn.ep_initial_state(p, N_UNITS)
    _loop(charged, p, 3000, STEP_S, True, False)
    pwm = time_best(lambda: _loop(pn.ep_initial_state(p, N_UNITS), p, n, STEP_S, True, False), REPEATS)
    hold = time_best(lambda: _loop(charged.copy(), p, n, STEP_S, False, False), REPEATS)
    pwm_h = time_best(lambda: _loop(pn.ep_initial_state(p, N_UNITS), p, n, STEP_S, True, True), REPEATS)
    lanes = _time_lanes(p, n)
    return BenchResult(
        NAME,
        warm,
        f"6 units, {n * STEP_S:g} s simulated, {prm.substeps} sub-steps (best of {REPEATS})",
        [
            Figure("µs per 1 ms step: PWM", pwm / n * 1e6, "", ".2f"),
            Figure("all valves closed", hold / n * 1e6, "", ".2f"),
            Figure("PWM, constants once per run (as in the closed loop)", pwm_h / n * 1e6, "", ".2f"),
            Figure(
                f"PWM over {el.LANES} lanes (the studies' batched kernel), per variant-step",
                lanes / n / el.LANES * 1e6,
                "",
                ".2f",
            ),
        ],
    )
