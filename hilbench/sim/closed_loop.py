"""Closed-loop virtual prototype: train + six EP brakes + six BCUs + train-level blending.

Everything runs inside one njit loop per chunk of simulated time (no Python per step):

* every controller cycle (10 ms): the BCUs read what a real BCU reads — the train command
  (driver profile), their car's air-spring pressure, the two axle speeds of their bogie, the
  train reference speed (the highest axle surface speed: the BCUs share their axle speeds
  over their intercommunication), the V1 sensor pressure, and the electric brake force the
  TCUs report (achieved, available); :func:`~hilbench.control.cycle.control_cycle` runs
  demand → blending → valve control and returns valve commands and the electric demand;
* every mechanics step (1 ms): ``ep_step`` (``ep_advance``; pneumatic sub-steps inside) with the latched
  valve commands → brake-cylinder pressures → ``train_step`` with those pressures and the
  electric demand (actuator lag, dead time and availability inside the train model).

The same controller kernels run in the CAN emulators (:mod:`hilbench.emulation`).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable

import numpy as np

from hilbench.control import layout as cl
from hilbench.control.bcu import bcu_init
from hilbench.control.blending import blend_init
from hilbench.control.cycle import N_SCRATCH, control_cycle_into
from hilbench.control.inputs import (
    N_TS,
    TS_AIR_SPRING_PA,
    TS_AXLE0_M_S,
    TS_AXLE1_M_S,
    TS_REF_M_S,
    train_signals,
    write_inputs,
)
from hilbench.errors import ConfigError
from hilbench.jit import njit
from hilbench.physics import train as tr
from hilbench.physics.pneumatics import (
    ep_advance,
    ep_bc_pressures_pa,
    ep_initial_state,
    ep_step_consts,
    ep_v1_pressures_pa,
)
from hilbench.physics.train import train_initial_state, train_partial, train_step
from hilbench.sim.cl_pack import N_SC, SC_BLENDED, SC_CYCLE, SC_DT, SC_N_SUB, SC_T_INIT, ClState, ClSystem
from hilbench.sim.columns import train_columns
from hilbench.sim.driver_demand import MODE_CODES, DriverDemand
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
from hilbench.sim.scenario import Scenario
from hilbench.system import SystemParams, load_system, pack_system
from hilbench.units import P_ATM_PA, kmh_to_m_s

__all__ = ["ClosedLoopRun", "closed_loop_columns"]

log = logging.getLogger(__name__)

NB = tr.N_BOGIES
NC = tr.N_CARS

# --- per-row record of the brake side (besides the train's y) -----------------------------
R_V1 = 0  # V1 sensor pressure per bogie, Pa abs (6)
R_BC = R_V1 + NB  # brake-cylinder pressure per bogie, Pa abs (6)
R_TARGET = R_BC + NB
R_INLET = R_TARGET + NB
R_EXHAUST = R_INLET + NB
R_WSP = R_EXHAUST + NB
R_FDEM = R_WSP + NB  # bogie force demand, N
R_FAIR = R_FDEM + NB  # air force allocated by blending, N
R_EDEM = R_FAIR + NB  # electric demand per car, N (3)
R_DRIVER = R_EDEM + NC  # driver's demand m/s² (service demand, emergency decel, 0 release)
R_MODE = R_DRIVER + 1
R_RES = R_MODE + 1  # supply reservoir pressure per car, Pa abs (3)
N_R = R_RES + NC


@njit(cache=True, inline="always")
def _driver(t_rel, prof_t, prof_mode, prof_dem):
    """(mode, demand m/s²) of the driver's profile at t_rel (release before initiation): the
    last step with prof_t ≤ t_rel (``searchsorted(side="right") - 1`` of the sorted times)."""
    if t_rel < 0.0:
        return 0.0, 0.0
    i = -1
    while i + 1 < prof_t.shape[0] and prof_t[i + 1] <= t_rel:
        i += 1
    if i < 0:
        return 0.0, 0.0
    return prof_mode[i], prof_dem[i]


@njit(cache=True, inline="always")
def _bcu_inputs(y, u, mode, demand, blended, v1, ts):
    """Every BCU's inputs from the train outputs ``y`` and the EP units' V1 pressures ``v1``
    (``hilbench.control.inputs``, the wiring the bench PC and the emulated BCUs use); returns
    the reference speed."""
    vref = train_signals(y, ts)
    for b in range(NB):
        write_inputs(
            u[b],
            mode,
            demand,
            blended,
            1.0,
            ts[b, TS_AXLE0_M_S],
            ts[b, TS_AXLE1_M_S],
            ts[b, TS_REF_M_S],
            ts[b, TS_AIR_SPRING_PA],
            v1[b],
        )
    return vref


@njit(cache=True, inline="always")
def cycle_start(sy, st):
    """The controller cycle at the start of a row (``st.v1`` filled from the EP state): driver
    profile, brake-initiation event, BCU inputs, the six BCUs + blending, the valve commands
    latched into ``st.inlet``/``st.exhaust`` for the row's mechanics steps.  Returns the
    driver's (mode, demand) for the record."""
    x, y, ev = st.x, st.y, st.ev
    dt = sy.sched[SC_DT]
    t_rel = x[tr.X_TIME] - sy.sched[SC_T_INIT]
    mode, dem = _driver(t_rel, sy.prof_t, sy.prof_mode, sy.prof_dem)
    if t_rel >= -0.5 * dt and ev[EV_INITIATED] == 0.0:
        ev[EV_INITIATED] = 1.0
        ev[EV_T_INIT] = x[tr.X_TIME]
        ev[EV_V0] = x[tr.X_QD0 + tr.D_XC]
        ev[EV_X_INIT] = x[tr.X_Q0 + tr.D_XC]
    vref = _bcu_inputs(y, st.u, mode, dem, sy.sched[SC_BLENDED], st.v1, st.ts)
    for k in range(NC):
        st.avail[k] = y[tr.Y_EBRAKE_AVAILABLE0 + k]
        st.ach[k] = y[tr.Y_EBRAKE_ACHIEVED0 + k]
    control_cycle_into(
        st.s, sy.p_control, st.u, st.yc, st.bs, st.avail, st.ach, vref, st.air_force, st.edem, sy.sched[SC_CYCLE],
        st.cc,
    )  # fmt: skip
    for b in range(NB):
        st.inlet[b] = st.yc[b, cl.Y_INLET]
        st.exhaust[b] = st.yc[b, cl.Y_EXHAUST]
    return mode, dem


@njit(cache=True, inline="always")
def standstill(ev, stopped, time_s, distance_m):
    """The standstill event after a mechanics step (``stopped`` = the train's ``Y_STOPPED``):
    True at the first standstill after brake initiation (the run ends there)."""
    if ev[EV_INITIATED] == 1.0 and stopped == 1.0:
        ev[EV_STOPPED] = 1.0
        ev[EV_T_STOP] = time_s
        ev[EV_X_STOP] = distance_m
        return True
    return False


@njit(cache=True, inline="always")
def mechanics_step(x, p, bc, edem, dt, y, ev, full, xs):
    """One mechanics step after the EP brakes advanced (``bc`` their cylinder pressures): the
    train, then the standstill event.  Returns True at standstill after brake initiation.

    ``full``: the step whose outputs are read (the row's last: the record and the next
    controller cycle read ``y``); the others fill only the outputs the standstill check needs
    (``train_partial``), the state is the same.  A step that is not ``full`` but ends the run
    at standstill is redone from its entry state (kept in ``xs``, the ``X_RING0`` slots before
    the e-brake rings, which a redo writes with the same values) with every output: the stop
    row records that step, as ``hilbench sim`` always did."""
    if full:
        train_step(x, p, bc, edem, dt, y)
    else:
        for i in range(tr.X_RING0):
            xs[i] = x[i]
        train_partial(x, p, bc, edem, dt, y)
        if y[tr.Y_STOPPED] == 1.0 and ev[EV_INITIATED] == 1.0:
            for i in range(tr.X_RING0):
                x[i] = xs[i]
            train_step(x, p, bc, edem, dt, y)
    return standstill(ev, y[tr.Y_STOPPED], y[tr.Y_TIME], y[tr.Y_DISTANCE])


@njit(cache=True, inline="always")
def record_row(st, row, out_y, out_r, mode, dem):
    """Row ``row`` of the record: the train outputs and the brake side (``R_*`` columns)."""
    for j in range(st.y.shape[0]):  # a loop: a slice assignment may allocate (no NRT here)
        out_y[row, j] = st.y[j]
    r = out_r[row]
    for b in range(NB):
        r[R_V1 + b] = st.v1[b]
        r[R_BC + b] = st.bc[b]
        r[R_TARGET + b] = st.yc[b, cl.Y_TARGET_PA]
        r[R_INLET + b] = st.inlet[b]
        r[R_EXHAUST + b] = st.exhaust[b]
        r[R_WSP + b] = st.yc[b, cl.Y_WSP_ACTIVE]
        r[R_FDEM + b] = st.yc[b, cl.Y_FORCE_DEMAND_N]
        r[R_FAIR + b] = st.air_force[b]
    for k in range(NC):
        r[R_EDEM + k] = st.edem[k]
    r[R_DRIVER] = dem
    r[R_MODE] = mode


@njit(cache=True, error_model="numpy", _nrt=False)  # allocates nothing: no reference counting of its views
def _run_rows(sy, st, row, row_end, out_y, out_r, xs):
    """Simulate rows [row, row_end) of one controller cycle (``n_sub`` steps) each.

    ``sy``: the packed system (:class:`~hilbench.sim.cl_pack.ClSystem`), ``st``: the run's
    state (:class:`~hilbench.sim.cl_pack.ClState`).  The batched study kernel
    (:mod:`hilbench.study.kernel`) runs the same row — :func:`cycle_start`, ``n_sub`` × (EP
    step, :func:`mechanics_step`), :func:`record_row` — with the EP brakes of four variants in
    one SIMD call (``ep_advance_lanes``, bit for bit ``ep_advance``).  ``xs``: ``X_RING0``
    slots of scratch (a mechanics step's entry state, see :func:`mechanics_step`)."""
    pe, dt, n_sub = sy.p_ep, sy.sched[SC_DT], int(sy.sched[SC_N_SUB])
    ek = ep_step_consts(pe, dt)  # the EP sub-step constants, once per call instead of every step
    while row < row_end:
        ep_v1_pressures_pa(st.xe, NB, st.v1)
        mode, dem = cycle_start(sy, st)
        stopped = False
        for i in range(n_sub):
            ep_advance(st.xe, pe, NB, st.inlet, st.exhaust, dt, ek)
            ep_bc_pressures_pa(st.xe, NB, st.bc)
            if mechanics_step(st.x, sy.p_train, st.bc, st.edem, dt, st.y, st.ev, i == n_sub - 1, xs):
                stopped = True
                break
        record_row(st, row, out_y, out_r, mode, dem)
        row += 1
        if stopped:
            return row
    return row


def closed_loop_columns(y: np.ndarray, r: np.ndarray) -> tuple[tuple[str, ...], np.ndarray]:
    """signals.csv columns of a closed-loop run (CONTRACTS.md §5)."""
    kpa = 1e-3
    # column-major copies: each column below reads contiguous memory (the same values)
    y, r = np.asfortranarray(y), np.asfortranarray(r)

    def block(base: str, a: np.ndarray) -> list[tuple[str, np.ndarray]]:
        return [(f"{base}_{i + 1}", a[:, i]) for i in range(a.shape[1])]

    cols = train_columns(y)
    cols[4:4] = block("bc_pressure_kpa", (r[:, R_BC : R_BC + NB] - P_ATM_PA) * kpa)
    cols += block("output_chamber_pressure_kpa", (r[:, R_V1 : R_V1 + NB] - P_ATM_PA) * kpa)
    cols += block("bc_target_kpa", (r[:, R_TARGET : R_TARGET + NB] - P_ATM_PA) * kpa)
    cols += block("inlet_valve", r[:, R_INLET : R_INLET + NB])
    cols += block("exhaust_valve", r[:, R_EXHAUST : R_EXHAUST + NB])
    cols += block("ebrake_demand_kn", r[:, R_EDEM : R_EDEM + NC] * 1e-3)
    cols += block("wsp_active", r[:, R_WSP : R_WSP + NB])
    cols += block("force_demand_kn", r[:, R_FDEM : R_FDEM + NB] * 1e-3)
    cols += block("air_force_kn", r[:, R_FAIR : R_FAIR + NB] * 1e-3)
    cols += [("brake_demand_m_s2", r[:, R_DRIVER]), ("brake_mode", r[:, R_MODE])]
    names = tuple(n for n, _ in cols)
    data = np.column_stack([c for _, c in cols]) if y.shape[0] else np.zeros((0, len(cols)))
    return names, data


def _profile(spec: DriverDemand, a_step: Callable[[int], float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.array([s.time_s for s in spec.steps], dtype=np.float64)
    mode = np.array([float(MODE_CODES[s.mode]) for s in spec.steps])
    dem = np.array(
        [
            (s.demand_m_s2 if s.demand_m_s2 is not None else a_step(int(s.service_step or 0)))
            if s.mode == "service"
            else 0.0
            for s in spec.steps
        ]
    )
    return t, mode, dem


class ClosedLoopRun:
    """Runner of ``brake: {kind: driver_demand}`` scenarios (see module docstring)."""

    mode = "closed_loop"

    def __init__(self, scenario: Scenario, system: SystemParams | None = None) -> None:
        """:raises ConfigError: bad config sections, or a mode the formation cannot do."""
        from hilbench.control.pack import service_step_decel

        self.scenario = sc = scenario
        spec = sc.brake
        if not isinstance(spec, DriverDemand):
            raise TypeError(f"ClosedLoopRun cannot run brake kind {type(spec).__name__}")
        self.system = system if system is not None else load_system(sc.config_path)
        train = self.system.train
        if spec.uses_electric_brake and not any(train.car(k).motored for k in range(NC)):
            raise ConfigError(
                f"scenario {sc.name!r}: brake.blending: 'ep_compound' needs a motor car with an electric brake, "
                f"but formation {'-'.join(train.formation)} has none (use blending: pure_air)"
            )
        self.spec = spec
        cycle_s = self.system.control.cycle_s
        n = cycle_s / sc.step_s
        if abs(n - round(n)) > 1e-6 or abs(sc.output_period_s - cycle_s) > 1e-9:
            raise ConfigError(
                f"scenario {sc.name!r}: output_period_s: a closed-loop run samples once per controller cycle "
                f"({cycle_s:g} s, a whole multiple of step_s), got {sc.output_period_s:g}"
            )
        self.n_sub = int(round(n))
        self.cycle_s = cycle_s
        packed = pack_system(self.system, sc.load_case, sc.track, sc.step_s)
        self.p, self.pe, self.pc = packed.p_train, packed.p_ep, packed.p_control
        prof_t, prof_mode, prof_dem = _profile(spec, lambda step: service_step_decel(step, self.system.control))
        sched = np.zeros(N_SC)
        sched[SC_T_INIT] = sc.brake_initiation_time_s
        sched[SC_BLENDED] = 1.0 if spec.blending == "ep_compound" else 0.0
        sched[SC_DT] = sc.step_s
        sched[SC_CYCLE] = cycle_s
        sched[SC_N_SUB] = float(self.n_sub)
        self.sys = ClSystem(self.p, self.pe, self.pc, prof_t, prof_mode, prof_dem, sched)
        xe = ep_initial_state(self.pe, NB)
        bc, v1 = np.zeros(NB), np.zeros(NB)
        ep_bc_pressures_pa(xe, NB, bc)
        ep_v1_pressures_pa(xe, NB, v1)
        self.st = ClState(
            x=train_initial_state(self.p, kmh_to_m_s(sc.initial_speed_kmh)),
            y=np.zeros(tr.N_Y),
            xe=xe,
            s=np.stack([bcu_init(self.pc, b) for b in range(NB)]),
            bs=blend_init(self.pc),
            u=np.zeros((NB, cl.N_U)),
            yc=np.zeros((NB, cl.N_Y)),
            inlet=np.zeros(NB),
            exhaust=np.zeros(NB),
            bc=bc,
            v1=v1,
            air_force=np.zeros(NB),
            edem=np.zeros(NC),
            ev=np.zeros(N_EV),
            avail=np.zeros(NC),
            ach=np.zeros(NC),
            cc=np.zeros((N_SCRATCH, NB)),
            ts=np.zeros((NB, N_TS)),
        )
        n_max = int(math.ceil(sc.time_limit_s / cycle_s - 1e-9)) + 1
        self.out_y = np.zeros((n_max, tr.N_Y))
        self.out_r = np.zeros((n_max, N_R))
        self.rows = 0

    @property
    def x(self) -> np.ndarray:
        """The train state (time, positions, speeds, ...)."""
        return self.st.x

    @property
    def events(self) -> np.ndarray:
        return self.st.ev

    def first_row(self) -> None:
        """Row 0, the state at t = 0: a zero-length train step fills y (speeds, loads)."""
        st = self.st
        xc = st.x.copy()
        train_step(xc, self.p, st.bc, st.edem, 1e-9, st.y)
        st.y[tr.Y_TIME] = 0.0
        self.out_y[0] = st.y
        self.out_r[0, R_V1 : R_V1 + NB] = st.v1
        self.out_r[0, R_BC : R_BC + NB] = st.bc
        self.out_r[0, R_TARGET : R_TARGET + NB] = P_ATM_PA
        self.rows = 1

    def run(self, stop: Callable[[], bool] = lambda: False) -> None:
        """Run until standstill, the time limit, or ``stop()`` (checked every chunk)."""
        if self.rows == 0:
            self.first_row()
        xs = np.empty(tr.X_RING0)
        self.rows = run_chunks(
            self.scenario.name,
            self.rows,
            self.out_y.shape[0],
            self.cycle_s,
            self.st.ev,
            lambda row, end: _run_rows(self.sys, self.st, row, end, self.out_y, self.out_r, xs),
            stop,
            lambda: float(self.st.x[tr.X_TIME]),
        )

    def recording(self) -> SimRecording:
        names, data = closed_loop_columns(self.out_y[: self.rows], self.out_r[: self.rows])
        rec = SimRecording(names=names, data=data, n_rows=self.rows, events=self.events.copy())
        main = self.spec.main_mode
        rec.meta.update(
            mode=self.spec.mode_label,
            runner=self.mode,
            load_case=self.scenario.load_case,
            blending=self.spec.blending,
            brake_mode=main,
        )
        return rec
