"""The closed-loop kernel's two packed arguments: the system (parameters) and the run state.

``_run_rows`` of :mod:`hilbench.sim.closed_loop` takes one :class:`ClSystem` (train, EP
brake and BCU parameter vectors, the driver's profile and the time base) and one
:class:`ClState` (every array the loop updates) instead of some thirty positional
arguments.  Both are named tuples of float64 arrays, which numba passes and builds in
compiled code, so the batched study kernel (:mod:`hilbench.study.kernel`) slices its 2-D
stacks per variant into the same two tuples and calls the same ``_run_rows``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

__all__ = ["N_SC", "SC_BLENDED", "SC_CYCLE", "SC_DT", "SC_N_SUB", "SC_T_INIT", "ClState", "ClSystem"]

Arr = npt.NDArray[np.float64]

# sched vector of ClSystem
SC_T_INIT = 0  # brake initiation time, s
SC_BLENDED = 1  # 1.0: ep_compound blending, 0.0: pure air
SC_DT = 2  # mechanics step, s
SC_CYCLE = 3  # controller cycle, s
SC_N_SUB = 4  # mechanics steps per controller cycle (integral)
N_SC = 5


class ClSystem(NamedTuple):
    """Parameters of one closed-loop run (read-only in the kernel)."""

    p_train: Arr
    p_ep: Arr
    p_control: Arr
    prof_t: Arr
    """Driver profile: step times from brake initiation, s (padding: +inf)."""
    prof_mode: Arr
    prof_dem: Arr
    sched: Arr


class ClState(NamedTuple):
    """Everything ``_run_rows`` updates for one run."""

    x: Arr  # train state
    y: Arr  # train outputs
    xe: Arr  # EP brake state (six units)
    s: Arr  # BCU states (6, N_S)
    bs: Arr  # blending state
    u: Arr  # BCU inputs (6, N_U)
    yc: Arr  # BCU outputs (6, N_Y)
    inlet: Arr
    exhaust: Arr
    bc: Arr
    v1: Arr
    air_force: Arr
    edem: Arr
    ev: Arr  # events (hilbench.sim.recording EV_*)
    avail: Arr  # scratch: electric brake force available per car, N (3)
    ach: Arr  # scratch: electric brake force achieved per car, N (3)
    cc: Arr  # scratch of control_cycle_into (N_SCRATCH, 6)
