"""Steps that fill only some outputs (``train_partial``) change nothing else.

The closed loop and the batched studies read the train outputs once per controller cycle (the
record and the BCUs' inputs) and take the mechanics steps in between with ``train_partial``.  What must
hold, against ``train_step`` (every output, every step) run side by side from the same state:

* the state after every step is bit for bit the same (the energy integrals included);
* a ``full`` step fills every output exactly as ``train_step`` would;
* a partial step fills what the standstill check reads (time, distance, standstill) and what the
  step itself reads back (coupler forces) or the controllers read (e-brake achieved/available);
* ``mechanics_step`` at a standstill reached by a partial step redoes that step with every
  output, so the stop row records the stopping step (the events too).
"""

from __future__ import annotations

import numpy as np
from train_support import default_params, pack

from hilbench.physics import train as tr
from hilbench.sim import closed_loop as cl
from hilbench.sim.recording import EV_INITIATED, EV_STOPPED, EV_T_STOP, EV_X_STOP, N_EV
from hilbench.units import kmh_to_m_s, kpa_gauge_to_pa_abs

PARTIAL = [tr.Y_TIME, tr.Y_DISTANCE, tr.Y_STOPPED, tr.Y_COUPLER_FORCE0, tr.Y_COUPLER_FORCE0 + 1]
PARTIAL += [tr.Y_EBRAKE_ACHIEVED0 + k for k in range(tr.N_CARS)] + [
    tr.Y_EBRAKE_AVAILABLE0 + k for k in range(tr.N_CARS)
]


def _inputs(bc_kpa: float) -> tuple[np.ndarray, np.ndarray]:
    bc = np.full(tr.N_BOGIES, kpa_gauge_to_pa_abs(bc_kpa))
    bc[1] = kpa_gauge_to_pa_abs(1.3 * bc_kpa)  # unequal bogies: the frames pitch, a wheelset may slide
    return bc, np.array([25e3, 0.0, 25e3])


def test_partial_steps_keep_the_state_and_fill_every_output_on_full_steps() -> None:
    p = pack(default_params(), "AW0", adhesion=0.08)  # low adhesion: wheelsets slide and re-stick
    bc, eb = _inputs(250.0)
    x_ref = tr.train_initial_state(p, kmh_to_m_s(20.0))
    x = x_ref.copy()
    y_ref, y = np.zeros(tr.N_Y), np.zeros(tr.N_Y)
    slid = False
    for i in range(20000):
        full = i % 10 == 9
        tr.train_step(x_ref, p, bc, eb, 1e-3, y_ref)
        (tr.train_step if full else tr.train_partial)(x, p, bc, eb, 1e-3, y)
        assert np.array_equal(x, x_ref), f"state differs after step {i}"
        if full:
            assert np.array_equal(y, y_ref), f"outputs differ after full step {i}"
        else:
            assert np.array_equal(y[PARTIAL], y_ref[PARTIAL]), f"partial outputs differ after step {i}"
        slid |= bool(np.any(x[tr.X_WMODE0 : tr.X_WMODE0 + 12] == tr.MODE_SLIDE))
        if y_ref[tr.Y_STOPPED] == 1.0:
            break
    assert slid, "the case must exercise sliding wheelsets"
    assert y_ref[tr.Y_STOPPED] == 1.0, "the case must reach standstill"


def _to_standstill(full_every: int) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """Step ``mechanics_step`` (full every ``full_every``-th step) to the standstill event."""
    p = pack(default_params(), "AW0")
    bc, eb = _inputs(300.0)
    x = tr.train_initial_state(p, kmh_to_m_s(8.0))
    y = np.zeros(tr.N_Y)
    ev = np.zeros(N_EV)
    ev[EV_INITIATED] = 1.0
    xs = np.empty(tr.X_RING0)
    for i in range(20000):
        if cl.mechanics_step(x, p, bc, eb, 1e-3, y, ev, i % full_every == full_every - 1, xs):
            return i, x, y, ev
    raise AssertionError("no standstill within 20 s")


def test_a_standstill_on_a_partial_step_records_that_step_in_full() -> None:
    i_ref, x_ref, y_ref, ev_ref = _to_standstill(1)  # every step full: train_step's outputs
    assert i_ref % 10 != 9, "the stop must fall on a partial step of the 10-step cycle"
    i, x, y, ev = _to_standstill(10)
    assert i == i_ref
    assert np.array_equal(x, x_ref)
    assert np.array_equal(y, y_ref)
    assert ev[EV_STOPPED] == 1.0
    assert np.array_equal(ev[[EV_T_STOP, EV_X_STOP]], ev_ref[[EV_T_STOP, EV_X_STOP]])
