"""The industrial PC's side of a session: train model, TCU emulation, frame exchange.

Per cycle k (:meth:`PcNode.mechanics` then :meth:`PcNode.frames`):

1. the train model advances ``steps_per_cycle`` × 1 ms in one njit call; each bogie's
   BC pressure is interpolated linearly between its previous and its latest
   ``BCUn_Status`` value (the BCU computed those pressures for the same interval),
   the electric demand per motor car is the master's latest ``BCU_EBrakeDemand``;
2. the PC sends the sensor frames of the state at the end of the interval (axle
   speeds, achieved/available electric force, load every 100 ms, valve-test and
   simulated-pressure frames when configured) and, last, ``PC_TrainCmd`` with the
   cycle number k — the BCUs' trigger.

Received frames go through :class:`~hilbench.protocol.codec.RxTable` (E2E, DLC, the
``Cycle`` echo check) into fixed arrays; a BCU whose status is not usable keeps its
last pressures.  The supervision alarm of a BCU switches the train command to the
safe state (emergency) for the remaining BCUs.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import can
import numpy as np

from hilbench.control.inputs import N_TS, TS_AIR_SPRING_PA, TS_AXLE0_M_S, TS_AXLE1_M_S, TS_REF_M_S, train_signals
from hilbench.control.layout import MODE_EMERGENCY, MODE_RELEASE, MODE_VALVE_TEST
from hilbench.emulation.node import ep_cycle
from hilbench.errors import RealtimeError
from hilbench.jit import njit
from hilbench.physics import pneumatics as pn
from hilbench.physics import train as tr
from hilbench.physics.ep_failsafe import fallback_bc_pa, fallback_target_pa
from hilbench.physics.train_pack import pack_train, train_initial_state
from hilbench.physics.train_params import LOAD_CASES, Track
from hilbench.protocol import layout as lay
from hilbench.protocol.batch_codec import RxBatch, TxBatch
from hilbench.protocol.codec import RxFrame, RxTable, TxFrame
from hilbench.protocol.e2e import frame_crc
from hilbench.protocol.supervision import Supervisor
from hilbench.runtime.bench import Bench
from hilbench.sim.recording import EV_INITIATED, EV_STOPPED, EV_T_INIT, EV_T_STOP, EV_V0, EV_X_INIT, EV_X_STOP, N_EV
from hilbench.units import P_ATM_PA

__all__ = [
    "PcNode",
    "pc_mechanics",
    "MODE_EMERGENCY",
    "S_BC",
    "S_V1",
    "S_TARGET",
    "S_INLET",
    "S_EXHAUST",
    "S_WSP",
    "S_FAULTS",
    "S_ECHO",
]

_KPA = 1000.0

# BCUn_Status signal order (dbc/hilbench.dbc)
S_V1, S_BC, S_TARGET, S_INLET, S_EXHAUST, S_WSP, S_FAULTS, S_ECHO = range(8)
_TS_AXLE = np.array([TS_AXLE0_M_S, TS_AXLE1_M_S, TS_REF_M_S])
"""Train-signal columns of PC_AxleSpeed_Bn's signals (Axle1Speed, Axle2Speed, RefSpeed)."""


@njit(cache=True)  # composes train_step: cached, the cache folder is keyed on every kernel source (hilbench.jit)
def pc_mechanics(
    x: np.ndarray,
    p: np.ndarray,
    bc0_pa: np.ndarray,
    bc1_pa: np.ndarray,
    ebrake_n: np.ndarray,
    n_steps: int,
    dt_s: float,
    y: np.ndarray,
    bc_pa: np.ndarray,
    ev: np.ndarray,
) -> None:
    """``n_steps`` train steps with BC pressures ramped from bc0 to bc1; records the standstill."""
    for i in range(n_steps):
        w = (i + 1.0) / n_steps
        for b in range(bc_pa.shape[0]):
            bc_pa[b] = bc0_pa[b] + w * (bc1_pa[b] - bc0_pa[b])
        tr.train_step(x, p, bc_pa, ebrake_n, dt_s, y)
        if ev[EV_INITIATED] > 0.0 and ev[EV_STOPPED] == 0.0 and y[tr.Y_STOPPED] == 1.0:
            ev[EV_STOPPED] = 1.0
            ev[EV_T_STOP] = y[tr.Y_TIME]
            ev[EV_X_STOP] = y[tr.Y_DISTANCE]


Command = Callable[[float], "tuple[float, float, float]"]
"""t_s (session time) → (mode, demand m/s², blended 0/1) of the train brake command."""


class PcNode:
    def __init__(
        self,
        bench: Bench,
        *,
        initial_speed_m_s: float,
        load_case: str,
        track: Track,
        lockstep: bool,
        init_time_s: float | None = None,
    ) -> None:
        cfg = bench.bus
        dbc = bench.dbc
        self.bench = bench
        self.lockstep = lockstep
        self.init_time_s = init_time_s
        self.dt_s = cfg.mechanics_dt_s
        self.steps = cfg.steps_per_cycle
        self._train_signals = np.zeros((tr.N_BOGIES, N_TS))
        self.cycle_ns = round(cfg.cycle_s * 1e9)
        self.load_case = load_case
        self.train_p = pack_train(bench.train, load_case, track, step_s=self.dt_s)
        self.x = train_initial_state(self.train_p, initial_speed_m_s)
        self.y = np.zeros(tr.N_Y)
        self.ev = np.zeros(N_EV)
        self.bc_prev = np.full(6, P_ATM_PA)
        self.bc_now = np.full(6, P_ATM_PA)
        self._bc_tmp = np.zeros(6)
        self.ebrake_cmd = np.zeros(3)
        self.status = np.zeros((6, 8))
        self.status[:, S_ECHO] = -1
        self.motor = bench.motor_cars
        self.expected_echo = -1
        self.max_lag = 0 if lockstep else cfg.max_echo_lag_cycles
        # transmit
        self.tx_cmd = TxFrame(dbc, lay.TRAIN_CMD)
        self.tx_axle = [TxFrame(dbc, lay.axle_speed(b)) for b in range(1, 7)]
        self.tx_ebrake = {k: TxFrame(dbc, lay.ebrake(k)) for k in self.motor}
        self.tx_load = [TxFrame(dbc, lay.load(k)) for k in range(1, 4)]
        self.tx_vt = [TxFrame(dbc, lay.valve_test(b)) for b in range(1, 7)]
        self.every_ebrake = self._every(self.tx_ebrake[self.motor[0]].info.cycle_s) if self.motor else 1
        self.every_load = self._every(self.tx_load[0].info.cycle_s)
        self.every_vt = self._every(self.tx_vt[0].info.cycle_s)
        self.valve_test: list[tuple[float, float, float]] | None = None
        # controller-only option: the PC simulates these BCUs' pneumatics
        self.co_bogies = bench.layout.controller_only
        self.tx_sim = {b: TxFrame(dbc, lay.sim_pressure(b)) for b in self.co_bogies}
        if self.co_bogies:
            self.co_p = pn.pack_ep(bench.ep, 1, 1)
            self.co_x = {b: pn.ep_initial_state(self.co_p, 1) for b in self.co_bogies}
            self._valve = (np.zeros(1), np.zeros(1))

        # receive
        def rx(name: str, validator=None) -> RxFrame:  # type: ignore[no-untyped-def]
            return RxFrame(
                dbc,
                name,
                stale_after_cycles=cfg.stale_cycles(name),
                validator=validator,
                max_delta=cfg.e2e_max_delta_counter,
            )

        self.rx_status = [rx(lay.status(b), self._echo_check) for b in range(1, 7)]
        self.rx_demand = [rx(lay.demand(b)) for b in range(1, 7)]
        self.rx_air = [rx(m) for m in lay.AIR_FORCE]
        self.rx_ebd = {k: rx(lay.ebrake_demand(k)) for k in self.motor}
        frames = [*self.rx_status, *self.rx_demand, *self.rx_air, *self.rx_ebd.values()]
        self.rx_command: RxFrame | None = None
        if cfg.command_source == "bus":
            self.rx_command = rx(cfg.command_message)
            info = self.rx_command.info
            self._cmd_index = (info.index(cfg.command_mode_signal), info.index(cfg.command_demand_signal))
            frames.append(self.rx_command)
        self.table = RxTable(dbc, frames)
        self._status_index = {rx.frame_id: i for i, rx in enumerate(self.rx_status)}
        self.answered = np.zeros(6, np.bool_)
        master = cfg.blending_master
        watched: dict[str, list[RxFrame]] = {}
        for b in range(1, 7):
            name = f"BCU{b}"
            watched[name] = [self.rx_status[b - 1], self.rx_demand[b - 1]]
            if name == master:
                watched[name] += [*self.rx_air, *self.rx_ebd.values()]
        if self.rx_command is not None:
            watched["DRV"] = [self.rx_command]
        self.supervisor = Supervisor(watched, cycle_ns=self.cycle_ns)
        # every frame the PC sends, encoded together each cycle (slot order = send order)
        self._tx_all = [
            *self.tx_axle,
            *self.tx_ebrake.values(),
            *self.tx_load,
            *self.tx_vt,
            *self.tx_sim.values(),
            self.tx_cmd,
        ]
        self.tx_batch = TxBatch.build(self._tx_all)
        n_ax, n_eb, n_ld, n_vt = len(self.tx_axle), len(self.tx_ebrake), len(self.tx_load), len(self.tx_vt)
        self._slot_eb = list(range(n_ax, n_ax + n_eb))
        self._slot_ld = list(range(n_ax + n_eb, n_ax + n_eb + n_ld))
        self._slot_vt = list(range(n_ax + n_eb + n_ld, n_ax + n_eb + n_ld + n_vt))
        self._slot_sim = dict(zip(self.tx_sim, range(n_ax + n_eb + n_ld + n_vt, len(self._tx_all) - 1)))
        self._slot_cmd = len(self._tx_all) - 1
        a0 = int(_TS_AXLE[0])  # contiguous columns: a slice (a view), not a fancy-index copy
        self._ts_axle = slice(a0, a0 + 3) if list(_TS_AXLE) == [a0, a0 + 1, a0 + 2] else _TS_AXLE
        self._eb_y = np.array(
            [[tr.Y_EBRAKE_ACHIEVED0 + c - 1, tr.Y_EBRAKE_AVAILABLE0 + c - 1] for c in self.tx_ebrake], np.int64
        ).reshape(-1, 2)
        self.tx_names = {tx.frame_id: tx.info.name for tx in self._tx_all}
        """IDs this PC sends: the same ID from another node is a second sender."""
        # a drain's frames checked and decoded in one compiled call; usable status rows land in self.status
        self.rx_batch = RxBatch.build(
            self.table,
            echo={rx.frame_id: S_ECHO for rx in self.rx_status},
            sink=self._status_index,
            sink_width=self.status.shape[1],
        )
        if self.rx_batch is not None and set(self.table.by_id) & set(self.tx_names):
            self.rx_batch = None  # an ID both sent and received: on_frame's second-sender check on each frame
        if self.rx_batch is not None:
            self.rx_batch.sink[:] = self.status
            self.status = self.rx_batch.sink
        self._bc_live = np.array([b + 1 not in self.tx_sim for b in range(6)])
        """Bogies whose BC pressure comes from their status (not simulated here, not lost)."""
        self.safe_state = False
        self.safe_state_t_s: float | None = None
        self.fail_safe = bench.ep.fail_safe
        self.lost: dict[int, tuple[float, float]] = {}
        """0-based bogie → (time s, BC Pa abs) of its last usable status: its EP unit is in its fail-safe state."""
        self.command = (0.0, 0.0, 0.0)

    def _every(self, cycle_s: float) -> int:
        return max(1, round(cycle_s * 1e9 / self.cycle_ns))

    def _echo_check(self, v: np.ndarray) -> str | None:
        if self.expected_echo < 0:
            return None
        lag = (self.expected_echo - int(v[S_ECHO])) % 256
        if lag > self.max_lag:
            return f"delayed (echoes cycle {int(v[S_ECHO])}, expected {self.expected_echo}" + (
                ")" if self.max_lag == 0 else f" at most {self.max_lag} behind)"
            )
        return None

    def warm_up(self) -> None:
        """Compile/load the mechanics and codec kernels on scratch copies (first real cycle on time)."""
        pc_mechanics(
            self.x.copy(),
            self.train_p,
            self.bc_prev,
            self.bc_now,
            self.ebrake_cmd,
            1,
            self.dt_s,
            self.y.copy(),
            self._bc_tmp,
            self.ev.copy(),
        )
        if self.co_bogies:
            b = self.co_bogies[0]
            ep_cycle(self.co_x[b].copy(), self.co_p, 1, *self._valve, 1, self.dt_s)
        for batch in (self.tx_batch, self.rx_batch):
            if batch is not None:
                batch.warm_up()

    # --- receive ----------------------------------------------------------------------------
    def on_frame(
        self,
        frame_id: int,
        data: bytes | bytearray,
        t_ns: int,
        *,
        extended: bool = False,
        remote: bool = False,
        error: bool = False,
    ) -> None:
        if not extended and not error and not remote and frame_id in self.tx_names:
            info = self.bench.dbc.by_id[frame_id]
            if len(data) == info.dlc and (not info.protected or frame_crc(info.data_id, data) == data[0]):
                self.supervisor.foreign(self.tx_names[frame_id])  # a valid frame: another sender of our ID
        rx = self.table.feed(frame_id, data, t_ns, extended=extended, remote=remote, error=error)
        if rx is None:
            return
        i = self._status_index.get(frame_id)
        if i is not None:
            self.status[i] = rx.values
            if i + 1 not in self.tx_sim and i not in self.lost:
                self.bc_now[i] = rx.values[S_BC] * _KPA + P_ATM_PA
            if int(rx.values[S_ECHO]) == self.expected_echo:
                self.answered[i] = True

    def on_frames(self, msgs: Sequence[can.Message], t_ns: int) -> None:
        """Received python-can messages, oldest first: what :meth:`on_frame` does with each, in one
        compiled pass for the session's messages (:class:`~hilbench.protocol.batch_codec.RxBatch`)."""
        batch = self.rx_batch
        if batch is None:
            for m in msgs:
                self._on_message(m, t_ns)
            return
        batch.feed(msgs, t_ns, self.expected_echo, self.max_lag, lambda m: self._on_message(m, t_ns))
        touched = batch.touched
        if touched.any():
            upd = touched & self._bc_live
            self.bc_now[upd] = self.status[upd, S_BC] * _KPA + P_ATM_PA
            self.answered |= batch.answered

    def _on_message(self, m: can.Message, t_ns: int) -> None:
        self.on_frame(
            m.arbitration_id, m.data, t_ns, extended=m.is_extended_id, remote=m.is_remote_frame, error=m.is_error_frame
        )

    def pending(self, ignore: set[int]) -> list[int]:
        """0-based bogies that have not answered the current cycle (excluding ``ignore``)."""
        return [i for i in range(6) if not self.answered[i] and i not in ignore]

    # --- one cycle ----------------------------------------------------------------------------
    def mechanics(self, now_ns: int) -> None:
        """Advance the model one cycle; electric demand from the master (stale → 0)."""
        for k, rx in self.rx_ebd.items():
            self.ebrake_cmd[k - 1] = rx.values[0] if rx.fresh(now_ns) else 0.0
        if self.lost:
            self._fail_safe_pressures()
        pc_mechanics(
            self.x,
            self.train_p,
            self.bc_prev,
            self.bc_now,
            self.ebrake_cmd,
            self.steps,
            self.dt_s,
            self.y,
            self._bc_tmp,
            self.ev,
        )
        self.bc_prev[:] = self.bc_now

    def bcu_lost(self, bogie: int, last_valid_t_s: float | None, t_s: float) -> None:
        """BCU ``bogie`` (0-based) is in fault: from now on its cylinder follows the EP unit's
        fail-safe state (:mod:`hilbench.physics.ep_failsafe`) from its last usable status."""
        if self.fail_safe is None or bogie in self.lost:
            return
        self.lost[bogie] = (t_s if last_valid_t_s is None else last_valid_t_s, float(self.bc_now[bogie]))
        self._bc_live[bogie] = False

    def _fail_safe_pressures(self) -> None:
        fs = self.fail_safe
        if fs is None:
            raise RealtimeError("PC: fail-safe pressures requested without a fail-safe profile")
        t_end = float(self.x[tr.X_TIME]) + self.steps * self.dt_s
        cars = self.bench.chain.cars
        for b, (t0, p0) in self.lost.items():
            car = cars[b // 2]
            target = fallback_target_pa(
                fs, float(self.y[tr.Y_AIR_SPRING_P0 + b // 2]), car.air_spring_aw0_pa, car.air_spring_aw3_pa
            )
            self.bc_now[b] = fallback_bc_pa(fs, p0, target, t_end - t0)

    def brake_command(self, command: Command, t_s: float) -> tuple[float, float, float]:
        if self.rx_command is not None:
            rx = self.rx_command
            mode_i, dem_i = self._cmd_index
            if rx.last_valid_ns >= 0:  # a lost driver command trips the DRV alarm → safe state
                base = command(t_s)
                cmd = (float(rx.values[mode_i]), float(rx.values[dem_i]), base[2])
            else:
                cmd = (float(MODE_RELEASE), 0.0, 0.0)
        else:
            cmd = command(t_s)
        if self.safe_state:
            cmd = (float(MODE_EMERGENCY), cmd[1], 0.0)
        return cmd

    def note_initiation(self, t_s: float, mode: float, demand: float) -> None:
        """Brake initiation: the scenario's initiation time, or the first brake command from the bus."""
        ev = self.ev
        if ev[EV_INITIATED] != 0.0:
            return
        if self.init_time_s is not None and self.rx_command is None:
            start = t_s >= self.init_time_s - 0.5 * self.dt_s
        else:
            start = mode == MODE_EMERGENCY or (mode != MODE_RELEASE and mode != MODE_VALVE_TEST and demand > 0.0)
        if start:
            ev[EV_INITIATED] = 1.0
            ev[EV_T_INIT] = self.x[tr.X_TIME]
            ev[EV_V0] = self.x[tr.X_QD0 + tr.D_XC]
            ev[EV_X_INIT] = self.x[tr.X_Q0 + tr.D_XC]

    def frames(self, k: int, command: Command) -> list[tuple[int, bytearray]]:
        """The PC's frames of cycle k, ``PC_TrainCmd`` last (each a fresh bytearray: the sender's to keep)."""
        batch = self.tx_batch
        if batch is None:
            return self._frames_per_message(k, command)
        y = self.y
        t_s = float(self.x[tr.X_TIME])
        train_signals(y, self._train_signals)  # what each bogie's BCU gets from the train, as in ``hilbench sim``
        ts = self._train_signals
        v = batch.values
        v[:6, :3] = ts[:, self._ts_axle]
        slots = list(range(6))
        if k % self.every_ebrake == 0 and self._slot_eb:
            v[self._slot_eb, :2] = y[self._eb_y]
            slots += self._slot_eb
        if k % self.every_load == 0:  # car c's load: the air spring of its bogies 2c, 2c+1
            v[self._slot_ld, 0] = (ts[0::2, TS_AIR_SPRING_PA] - P_ATM_PA) / _KPA
            slots += self._slot_ld
        mode, demand, blended = self.brake_command(command, t_s)
        if self.valve_test is not None and k % self.every_vt == 0:
            v[self._slot_vt, :3] = self.valve_test
            slots += self._slot_vt
        for b, m in self._slot_sim.items():
            if b - 1 in self.lost:
                continue
            v[m, :2] = self._simulate(b)
            slots.append(m)
        self.note_initiation(t_s, mode, demand)
        self.command = (mode, demand, blended)
        self.expected_echo = k % 256
        self.answered[:] = False
        v[self._slot_cmd, :5] = (mode, float(LOAD_CASES.index(self.load_case)), demand, k % 256, blended)
        slots.append(self._slot_cmd)
        return batch.encode(slots)

    def _frames_per_message(self, k: int, command: Command) -> list[tuple[int, bytearray]]:
        """:meth:`frames` through each message's ``TxFrame.encode`` (a DBC whose messages need cantools)."""
        y = self.y
        t_s = float(self.x[tr.X_TIME])
        out: list[tuple[int, bytearray]] = []
        train_signals(y, self._train_signals)  # what each bogie's BCU gets from the train, as in ``hilbench sim``
        ts = self._train_signals.tolist()  # Python floats: cheaper to index and to encode than numpy scalars
        for b, tx in enumerate(self.tx_axle):
            row = ts[b]
            out.append((tx.frame_id, tx.encode((row[TS_AXLE0_M_S], row[TS_AXLE1_M_S], row[TS_REF_M_S]))))
        if k % self.every_ebrake == 0:
            for c, tx in self.tx_ebrake.items():
                out.append(
                    (
                        tx.frame_id,
                        tx.encode((y[tr.Y_EBRAKE_ACHIEVED0 + c - 1], y[tr.Y_EBRAKE_AVAILABLE0 + c - 1])),
                    )
                )
        if k % self.every_load == 0:
            for c, tx in enumerate(self.tx_load):  # car c's load: the air spring of its bogies 2c, 2c+1
                out.append((tx.frame_id, tx.encode(((ts[2 * c][TS_AIR_SPRING_PA] - P_ATM_PA) / _KPA,))))
        mode, demand, blended = self.brake_command(command, t_s)
        if self.valve_test is not None and k % self.every_vt == 0:
            for b, tx in enumerate(self.tx_vt):
                out.append((tx.frame_id, tx.encode(self.valve_test[b])))
        for b, tx in self.tx_sim.items():
            if b - 1 in self.lost:
                continue
            v1, bc = self._simulate(b)
            out.append((tx.frame_id, tx.encode((v1, bc))))
        self.note_initiation(t_s, mode, demand)
        self.command = (mode, demand, blended)
        load_case = float(LOAD_CASES.index(self.load_case))
        self.expected_echo = k % 256
        self.answered[:] = False
        out.append((self.tx_cmd.frame_id, self.tx_cmd.encode((mode, load_case, demand, k % 256, blended))))
        return out

    def _simulate(self, bogie: int) -> tuple[float, float]:
        """Controller-only option: this bogie's EP unit driven by the valve states in its status."""
        x = self.co_x[bogie]
        st = self.status[bogie - 1]
        inlet, exhaust = self._valve
        inlet[0], exhaust[0] = st[S_INLET], st[S_EXHAUST]
        ep_cycle(x, self.co_p, 1, inlet, exhaust, self.steps, self.dt_s)
        v1, bc = pn.ep_v1_pressure_pa(x, 0), pn.ep_bc_pressure_pa(x, 0)
        self.bc_now[bogie - 1] = bc
        return (v1 - P_ATM_PA) / _KPA, (bc - P_ATM_PA) / _KPA

    def enter_safe_state(self, t_s: float) -> None:
        if not self.safe_state:
            self.safe_state = True
            self.safe_state_t_s = t_s

    @property
    def stopped(self) -> bool:
        return bool(self.ev[EV_STOPPED])

    @property
    def time_s(self) -> float:
        return float(self.x[tr.X_TIME])

    def finite_status(self) -> bool:
        return all(math.isfinite(v) for v in self.bc_now)
