"""Benchmark of the EP brake kernels: µs of compute per 1 ms step for 6 units.

Two load cases, both in one njit loop (no Python in the timed part):

* ``pwm``: the six units charge/hold/vent with staggered 1.6 s PWM patterns, so the
  inlet or exhaust valve of some unit is moving or open most of the time (the costly
  case; the closed loop near its target looks like this);
* ``hold``: all valves closed (only the tube orifice and the walls are computed).

JIT compilation is done and timed separately (``warmup_s``).  ``us_per_step_*`` is the
process CPU time (robust on a shared machine); ``wall_us_per_step_*`` the elapsed time.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from numba import njit

from hilbench.config.loader import load_section
from hilbench.paths import DEFAULT_CONFIG
from hilbench.physics import pneumatics as pn
from hilbench.physics.pneumatic_params import EpBrakeParams

__all__ = ["bench_pneumatics", "BENCH_NAME"]

BENCH_NAME = "ep_brakes: 6 units, µs per 1 ms step"
N_UNITS = 6
UNITS_PER_RESERVOIR = 2


@njit(cache=True)
def _loop(x: np.ndarray, p: np.ndarray, n_steps: int, dt_s: float, pwm: bool) -> float:
    ic = np.zeros(N_UNITS)
    ec = np.zeros(N_UNITS)
    for k in range(n_steps):
        if pwm:
            t = k * dt_s
            for i in range(N_UNITS):
                phase = (t + 0.27 * i) % 1.6
                ic[i] = 1.0 if phase < 0.4 else 0.0
                ec[i] = 1.0 if 1.2 < phase < 1.3 else 0.0
        pn.ep_step(x, p, N_UNITS, ic, ec, dt_s)
    return x[pn.X_UNIT0 + pn.U_P2]


def bench_pneumatics(n_steps: int = 200_000, params: EpBrakeParams | None = None,
                     verbose: bool = True) -> dict[str, Any]:
    """Time ``ep_step`` for 6 units (2 per reservoir) at 1 ms; returns the figures."""
    prm = params or load_section(EpBrakeParams, DEFAULT_CONFIG, "ep_brake")
    p = pn.pack_ep(prm, N_UNITS, UNITS_PER_RESERVOIR)
    dt = 1e-3
    t0 = time.perf_counter()
    _loop(pn.ep_initial_state(p, N_UNITS), p, 10, dt, True)
    warmup_s = time.perf_counter() - t0
    out: dict[str, Any] = {"name": BENCH_NAME, "substeps": prm.substeps, "steps": n_steps,
                           "warmup_s": warmup_s}
    for case, pwm in (("pwm", True), ("hold", False)):
        x = pn.ep_initial_state(p, N_UNITS)
        if not pwm:  # hold from a charged state
            _loop(x, p, 3000, dt, True)
        t0, c0 = time.perf_counter(), time.process_time()
        _loop(x, p, n_steps, dt, pwm)
        c1, t1 = time.process_time(), time.perf_counter()
        out[f"us_per_step_{case}"] = (c1 - c0) / n_steps * 1e6
        out[f"wall_us_per_step_{case}"] = (t1 - t0) / n_steps * 1e6
    out["us_per_step"] = out["us_per_step_pwm"]
    if verbose:
        print(f"{BENCH_NAME}: {out['us_per_step_pwm']:.2f} (PWM on all units), "
              f"{out['us_per_step_hold']:.2f} (all valves closed) CPU; wall "
              f"{out['wall_us_per_step_pwm']:.2f} / {out['wall_us_per_step_hold']:.2f}; "
              f"{prm.substeps} sub-steps, JIT warm-up {warmup_s:.2f} s")
    return out


if __name__ == "__main__":  # pragma: no cover
    bench_pneumatics()
