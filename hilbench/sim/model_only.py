"""Model-only runs (``constant_deceleration``, ``pressure_profile``): the train model alone.

The whole run is an njit loop (no Python per step): per 1 ms step the brake inputs are
computed from the scenario, then ``train_step``; every ``output_period_s`` the output vector
``y`` and the inputs ``u`` are copied into preallocated arrays.  Python only loops over
chunks of ~5 s simulated time, so a stop request (Ctrl-C) ends the run at a chunk boundary
with everything recorded so far.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from hilbench.config.loader import load_section
from hilbench.jit import njit
from hilbench.physics import train as tr
from hilbench.physics.train import train_step
from hilbench.physics.train_forces import bc_pressure_for_torque, brake_torque_capacity
from hilbench.physics.train_params import TrainParams
from hilbench.sim.columns import N_U, U_BC0, U_DEMAND, U_EB0, model_columns
from hilbench.sim.recording import (
    EV_INITIATED,
    EV_STOPPED,
    EV_T_INIT,
    EV_T_STOP,
    EV_V0,
    EV_X_INIT,
    EV_X_STOP,
    N_EV,
    SimRecording,
)
from hilbench.sim.run_loop import run_chunks
from hilbench.sim.scenario import ConstantDeceleration, PressureProfile, Scenario
from hilbench.units import P_ATM_PA, kmh_to_m_s

Arr = npt.NDArray[np.float64]

__all__ = ["ModelOnlyRun"]

log = logging.getLogger(__name__)

KIND_CONST_DECEL = 0
KIND_PROFILE = 1
# schedule vector
S_T_INIT = 0
S_DECEL = 1
S_RISE = 2
S_UNIFORM = 3
N_S = 4

PROBE_STEP_S = 1e-6
"""Row 0 (t = 0) is the output of a 1 µs probe step on a copy of the initial state."""


@njit(cache=True)
def _interp_rows(t_pts: Arr, rows: Arr, t: float, out: Arr, off: int) -> None:
    n = t_pts.shape[0]
    if t <= t_pts[0]:
        i, w = 0, 0.0
    elif t >= t_pts[n - 1]:
        i, w = n - 2, 1.0
    else:
        i = int(np.searchsorted(t_pts, t, side="right")) - 1
        w = (t - t_pts[i]) / (t_pts[i + 1] - t_pts[i])
    if n == 1:
        i, w = 0, 0.0
    for j in range(rows.shape[1]):
        v0 = rows[i, j]
        out[off + j] = v0 if w == 0.0 else v0 + w * (rows[i + 1, j] - v0)


@njit(cache=True)
def _inputs(x: Arr, p: Arr, kind: int, sched: Arr, prof_t: Arr, prof_bc: Arr, prof_eb: Arr, dt: float, u: Arr) -> bool:
    """Brake inputs for the step starting at x[X_TIME]; returns True once braking is initiated."""
    t_rel = x[tr.X_TIME] - sched[S_T_INIT]
    for i in range(N_U):
        u[i] = 0.0
    for b in range(tr.N_BOGIES):
        u[U_BC0 + b] = p[tr.P_P_ATM]
    if t_rel + 0.5 * dt < 0.0:
        return False
    if kind == KIND_PROFILE:
        _interp_rows(prof_t, prof_bc, t_rel, u, U_BC0)
        _interp_rows(prof_t, prof_eb, t_rel, u, U_EB0)
        demand = 0.0
        for b in range(tr.N_BOGIES):
            c = tr.P_CAR0 + (b // 2) * tr.P_CAR_STRIDE
            rw = p[c + tr.C_RW]
            v_ax = 0.5 * (x[tr.X_WOM0 + 2 * b] + x[tr.X_WOM0 + 2 * b + 1]) * rw
            demand += 2.0 * brake_torque_capacity(p, c, u[U_BC0 + b], v_ax) / rw
        for k in range(tr.N_CARS):
            demand += u[U_EB0 + k]
        u[U_DEMAND] = demand / p[tr.P_M_EFF_TOTAL]
        return True
    ramp = 1.0 if sched[S_RISE] <= 0.0 else min(1.0, max(t_rel, 0.0) / sched[S_RISE])
    a = sched[S_DECEL] * ramp
    u[U_DEMAND] = a
    v = x[tr.X_QD0 + tr.D_XC]
    res = p[tr.P_DAVIS_A] + (p[tr.P_DAVIS_B] + p[tr.P_DAVIS_C] * v) * v if v > 0.0 else 0.0
    b_total = p[tr.P_M_EFF_TOTAL] * a - res - p[tr.P_M_TOTAL] * p[tr.P_G_SIN]
    for b in range(tr.N_BOGIES):
        c = tr.P_CAR0 + (b // 2) * tr.P_CAR_STRIDE
        rw = p[c + tr.C_RW]
        if sched[S_UNIFORM] > 0.0:
            t_axle = rw * b_total / tr.N_AXLES
        else:
            b_car = p[c + tr.C_MEFF] * a - 4.0 * p[c + tr.C_RES_SHARE] * res - p[c + tr.C_MCAR] * p[tr.P_G_SIN]
            t_axle = rw * b_car / 4.0
        v_ax = 0.5 * (x[tr.X_WOM0 + 2 * b] + x[tr.X_WOM0 + 2 * b + 1]) * rw
        u[U_BC0 + b] = bc_pressure_for_torque(p, c, t_axle, v_ax)
    return True


@njit(cache=True)
def _probe(x: Arr, p: Arr, u: Arr, y: Arr) -> None:
    xc = x.copy()
    train_step(xc, p, u[U_BC0 : U_BC0 + tr.N_BOGIES], u[U_EB0 : U_EB0 + tr.N_CARS], PROBE_STEP_S, y)
    y[tr.Y_TIME] = x[tr.X_TIME]


@njit(cache=True)
def _run_rows(
    x: Arr,
    p: Arr,
    y: Arr,
    u: Arr,
    kind: int,
    sched: Arr,
    prof_t: Arr,
    prof_bc: Arr,
    prof_eb: Arr,
    dt: float,
    n_sub: int,
    row: int,
    row_end: int,
    out_y: Arr,
    out_u: Arr,
    ev: Arr,
) -> int:
    """Simulate rows [row, row_end) of ``n_sub`` steps each; returns the next free row.

    Ends early at standstill after brake initiation (that step gets its own last row)."""
    bc = u[U_BC0 : U_BC0 + tr.N_BOGIES]
    eb = u[U_EB0 : U_EB0 + tr.N_CARS]
    while row < row_end:
        for _ in range(n_sub):
            on = _inputs(x, p, kind, sched, prof_t, prof_bc, prof_eb, dt, u)
            if on and ev[EV_INITIATED] == 0.0:
                ev[EV_INITIATED] = 1.0
                ev[EV_T_INIT] = x[tr.X_TIME]
                ev[EV_V0] = x[tr.X_QD0 + tr.D_XC]
                ev[EV_X_INIT] = x[tr.X_Q0 + tr.D_XC]
            train_step(x, p, bc, eb, dt, y)
            if on and y[tr.Y_STOPPED] == 1.0:
                ev[EV_STOPPED] = 1.0
                ev[EV_T_STOP] = y[tr.Y_TIME]
                ev[EV_X_STOP] = y[tr.Y_DISTANCE]
                out_y[row, :] = y
                out_u[row, :] = u
                return row + 1
        out_y[row, :] = y
        out_u[row, :] = u
        row += 1
    return row


class ModelOnlyRun:
    """Runner of the model-only brake kinds (``RUNNER`` of ConstantDeceleration/PressureProfile)."""

    mode = "model_only"

    def __init__(self, scenario: Scenario, train: TrainParams | None = None) -> None:
        """:raises ConfigError: the scenario's config has a bad ``train`` section."""
        self.scenario = scenario
        self.train = train if train is not None else load_section(TrainParams, scenario.config_path, "train")
        sc = scenario
        self.p = tr.pack_train(self.train, sc.load_case, sc.track, step_s=sc.step_s)
        self.x = tr.train_initial_state(self.p, kmh_to_m_s(sc.initial_speed_kmh))
        self.y = np.zeros(tr.N_Y)
        self.u = np.zeros(N_U)
        self.events = np.zeros(N_EV)
        self.n_sub = int(round(sc.output_period_s / sc.step_s))
        n_max = int(math.ceil(sc.time_limit_s / sc.output_period_s - 1e-9)) + 1  # row r ends at r·period
        self.out_y = np.zeros((n_max, tr.N_Y))
        self.out_u = np.zeros((n_max, N_U))
        self.sched = np.zeros(N_S)
        self.sched[S_T_INIT] = sc.brake_initiation_time_s
        brake = sc.brake
        if isinstance(brake, ConstantDeceleration):
            self.kind = KIND_CONST_DECEL
            self.sched[S_DECEL] = brake.deceleration_m_s2
            self.sched[S_RISE] = brake.rise_time_s
            self.sched[S_UNIFORM] = 1.0 if brake.distribution == "uniform" else 0.0
            self.prof_t, self.prof_bc, self.prof_eb = np.zeros(1), np.zeros((1, 6)), np.zeros((1, 3))
        elif isinstance(brake, PressureProfile):
            self.kind = KIND_PROFILE
            self.prof_t = np.array(brake.time_s, dtype=np.float64)
            self.prof_bc = np.array(brake.bc_pressure_kpa, dtype=np.float64) * 1000.0 + P_ATM_PA
            eb = brake.ebrake_demand_kn or tuple((0.0, 0.0, 0.0) for _ in brake.time_s)
            self.prof_eb = np.array(eb, dtype=np.float64) * 1000.0
        else:
            raise TypeError(f"ModelOnlyRun cannot run brake kind {type(brake).__name__}")
        self.rows = 0

    def run(self, stop: Callable[[], bool] = lambda: False) -> None:
        """Run until standstill, the time limit, or ``stop()`` returns True (checked per chunk)."""
        sc = self.scenario
        if self.rows == 0:
            _inputs(self.x, self.p, self.kind, self.sched, self.prof_t, self.prof_bc, self.prof_eb, sc.step_s, self.u)
            _probe(self.x, self.p, self.u, self.y)
            self.out_y[0] = self.y
            self.out_u[0] = self.u
            self.rows = 1
        self.rows = run_chunks(
            sc.name,
            self.rows,
            self.out_y.shape[0],
            sc.output_period_s,
            self.events,
            lambda row, end: _run_rows(
                self.x,
                self.p,
                self.y,
                self.u,
                self.kind,
                self.sched,
                self.prof_t,
                self.prof_bc,
                self.prof_eb,
                sc.step_s,
                self.n_sub,
                row,
                end,
                self.out_y,
                self.out_u,
                self.events,
            ),
            stop,
            lambda: float(self.x[tr.X_TIME]),
        )

    def recording(self) -> SimRecording:
        """Everything recorded so far, as named columns (see :mod:`hilbench.sim.columns`)."""
        names, data = model_columns(self.out_y[: self.rows], self.out_u[: self.rows])
        rec = SimRecording(names=names, data=data, n_rows=self.rows, events=self.events.copy())
        rec.meta.update(mode=self.mode, load_case=self.scenario.load_case)
        return rec

    @property
    def state(self) -> npt.NDArray[np.float64]:
        return self.x
