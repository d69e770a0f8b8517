"""One emulated BCU behind the DBC: controller kernels + one EP pneumatic unit.

The node is driven by the PC's ``PC_TrainCmd`` frame (the cycle/sync frame): every
frame received before it is already applied, then :meth:`EmulatedBcu.step` runs one
controller cycle and returns the frames to send.  Per cycle:

1. inputs ``u`` from the latest usable frames (stale data: load → NaN so the kernel
   falls back, others hold their last value and set ``Faults`` bit 0);
2. ``bcu_demand`` → ``BCUn_Demand`` (every 20 ms);
3. the blending master runs ``blend`` (with its blending state: TCU model, shaped demand)
   on its own fresh demand and the others' latest (stale → not blended) and sends
   ``BCU_AirForce_A/B`` and ``BCU_EBrakeDemand_Cn``;
   the other BCUs take their allocation from the master's last ``BCU_AirForce``
   frame (stale → pure air on their own demand);
4. ``bcu_control`` → valve commands; the EP unit (1 unit, half a reservoir) advances
   10 × 1 ms with them (controller-only option: pressures from ``PC_SimPressure``);
5. ``BCUn_Status`` with the pressures at the end of the cycle and the echoed cycle.

The node's clock is its cycle count (``n × cycle``), so lock-step runs are
deterministic.  Fault injection for tests and demos: :meth:`silence`,
:meth:`delay` and E2E disturbances on any outgoing message (:meth:`disturb`).
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from hilbench.control import Bcu, bcu_control, bcu_demand, blend, blend_init
from hilbench.control.handover import CONCEPTS, handover_init, handover_step, service_shadow
from hilbench.control.inputs import write_inputs
from hilbench.control.layout import (
    FAULT_BAD_COMMAND,
    FAULT_BLEND_STALE,
    FAULT_FALLBACK_EMERGENCY,
    FAULT_LOAD_SIGNAL,
    FAULT_SENSOR,
    FAULT_STALE_COMMAND,
    FAULT_TARGET_CLAMPED,
    FAULT_WSP_TIMEOUT,
    MODE_EMERGENCY,
    MODE_SERVICE,
    U_DEMAND_M_S2,
    U_INPUTS_VALID,
    U_MODE,
    U_PWM_ON_S,
    U_PWM_PERIOD_S,
    U_PWM_VALVE,
    Y_ADHESION_CAP_N,
    Y_DECEL_CMD_M_S2,
    Y_ELECTRIC_OK,
    Y_EXHAUST,
    Y_FAULTS,
    Y_FORCE_DEMAND_N,
    Y_INLET,
    Y_MODE,
    Y_TARGET_PA,
    Y_WSP_STATE,
)
from hilbench.control.pack import P_A_SERVICE_MAX, P_AIR_HORIZON_K, P_CYCLE_S, P_EB_DEAD_K, PC_IS_MOTOR, car_base
from hilbench.emulation.command_source import GARBAGE, CommandSource
from hilbench.errors import ConfigError
from hilbench.jit import njit
from hilbench.physics import pneumatics as pn
from hilbench.physics.pneumatic_params import EpBrakeParams
from hilbench.protocol import layout as lay
from hilbench.protocol.codec import RxFrame, RxTable, TxFrame
from hilbench.protocol.dbc import BenchDbc
from hilbench.units import P_ATM_PA

__all__ = ["EmulatedBcu", "blend_params", "ep_cycle", "status_faults"]

_KPA = 1000.0
_INPUT_FAULTS = FAULT_STALE_COMMAND | FAULT_BAD_COMMAND | FAULT_FALLBACK_EMERGENCY | FAULT_BLEND_STALE


def status_faults(control_faults: int, inputs_stale: bool) -> int:
    """Map the kernel's FAULT_* bits (and stale inputs) to the 4 ``Faults`` bits of the status."""
    bits = 1 if (control_faults & _INPUT_FAULTS) or inputs_stale else 0
    if control_faults & FAULT_LOAD_SIGNAL:
        bits |= 2
    if control_faults & FAULT_WSP_TIMEOUT:
        bits |= 4
    if control_faults & (FAULT_SENSOR | FAULT_TARGET_CLAMPED):
        bits |= 8
    return bits


@njit(cache=True)  # composes ep_step: cached, the cache folder is keyed on every kernel source (hilbench.jit)
def ep_cycle(
    x: np.ndarray, p: np.ndarray, n_units: int, inlet: np.ndarray, exhaust: np.ndarray, n_steps: int, dt_s: float
) -> None:
    """``n_steps`` EP steps of ``dt_s`` with constant valve commands (one call per cycle)."""
    for _ in range(n_steps):
        pn.ep_step(x, p, n_units, inlet, exhaust, dt_s)


def blend_params(control_p: np.ndarray, every: int) -> np.ndarray:
    """The master's blending parameters for one ``blend`` call every ``every`` controller cycles.

    Over CAN the blending inputs arrive on the demand frame grid (``BCUn_Demand``,
    ``PC_EBrake_Cn``: 20 ms), not every 10 ms controller cycle, and in alternating cycles.
    A blend every cycle then saw a staircase of zero-order-held inputs: its rate filters and
    its Smith correction (achieved − model) alternated cycle by cycle and so did the motor
    bogies' air (bogie 1's target flipping 0 ↔ p_0 every 10 ms while ``hilbench sim``,
    with every input fresh each cycle, kept it at 0).  So the master blends once per demand
    frame period, on inputs that are each fresh once per call, with the blending's time base
    (cycle, dead time and horizon in cycles) at that period, and sends what it applies.
    """
    p = control_p.copy()
    if every > 1:
        c = control_p[P_CYCLE_S]
        p[P_CYCLE_S] = c * every
        for k in (P_EB_DEAD_K, P_AIR_HORIZON_K):
            p[k] = float(round(control_p[k] / every))
    return p


class EmulatedBcu:
    """BCU ``bogie`` (1..6) as a CAN node; see the module docstring for the cycle."""

    def __init__(
        self,
        dbc: BenchDbc,
        bogie: int,
        control_p: np.ndarray,
        ep_params: EpBrakeParams | None,
        *,
        master: bool,
        motor_cars: tuple[int, ...],
        cycle_s: float,
        mechanics_dt_s: float,
        stale_after_cycles: int = 3,
        electric_handover: str = "hold_until_air",
        max_delta_counter: int = 1,
    ) -> None:
        if not 1 <= bogie <= 6:
            raise ValueError(f"bogie: expected 1..6, got {bogie}")
        if electric_handover not in CONCEPTS:
            raise ValueError(f"electric_handover: expected one of {', '.join(CONCEPTS)}, got {electric_handover!r}")
        self.bogie = bogie
        self.name = f"BCU{bogie}"
        self.car = (bogie + 1) // 2
        self.master = master
        self.motor_cars = motor_cars
        self.cycle_ns = round(cycle_s * 1e9)
        self.ep_steps = round(cycle_s / mechanics_dt_s)
        self.ep_dt_s = mechanics_dt_s
        self.ctrl = Bcu(control_p, bogie - 1)
        self.controller_only = ep_params is None
        if ep_params is not None:
            self.ep_p = pn.pack_ep(ep_params, 1, 1)
            self.ep_x = pn.ep_initial_state(self.ep_p, 1)
        self._inlet = np.zeros(1)
        self._exhaust = np.zeros(1)
        self.v1_pa = P_ATM_PA
        self.bc_pa = P_ATM_PA
        n = stale_after_cycles

        def rx(name: str) -> RxFrame:
            return RxFrame(dbc, name, stale_after_cycles=n, max_delta=max_delta_counter)

        self.rx_cmd = rx(lay.TRAIN_CMD)
        self.rx_axle = rx(lay.axle_speed(bogie))
        self.rx_load = rx(lay.load(self.car))
        self.rx_vt = rx(lay.valve_test(bogie))
        frames = [self.rx_cmd, self.rx_axle, self.rx_load, self.rx_vt]
        self.rx_sim = rx(lay.sim_pressure(bogie)) if self.controller_only else None
        if self.rx_sim is not None:
            frames.append(self.rx_sim)
        self.rx_demand: dict[int, RxFrame] = {}
        self.rx_ebrake: dict[int, RxFrame] = {}
        if master:
            self.rx_demand = {b: rx(lay.demand(b)) for b in range(1, 7) if b != bogie}
            self.rx_ebrake = {k: rx(lay.ebrake(k)) for k in motor_cars}
            # the other bogies' BC pressures: the electric → air hand-over in emergency (control.handover)
            self.rx_peer_status = {b: rx(lay.status(b)) for b in range(1, 7) if b != bogie}
            frames += [*self.rx_demand.values(), *self.rx_ebrake.values(), *self.rx_peer_status.values()]
            self.rx_air = None
        else:
            self.rx_air = rx(lay.air_force_message(bogie))
            frames.append(self.rx_air)
            self._air_index = self.rx_air.info.index(f"AirForce_B{bogie}")
        self.table = RxTable(dbc, frames)
        self.tx_status = TxFrame(dbc, lay.status(bogie))
        self.tx_demand = TxFrame(dbc, lay.demand(bogie))
        self.tx: dict[str, TxFrame] = {f.info.name: f for f in (self.tx_status, self.tx_demand)}
        if master:
            self.tx_air = [TxFrame(dbc, n_) for n_ in lay.AIR_FORCE]
            self.tx_ebd = {k: TxFrame(dbc, lay.ebrake_demand(k)) for k in motor_cars}
            self.tx.update({f.info.name: f for f in (*self.tx_air, *self.tx_ebd.values())})
            self._is_motor = np.array([control_p[car_base(control_p, k) + PC_IS_MOTOR] for k in range(3)])
            self._dem = np.zeros(6)
            self._cap = np.zeros(6)
            self._ok = np.zeros(6)
            self._avail = np.zeros(3)
            self._ach = np.zeros(3)
            self.air_force_n = np.zeros(6)
            self.ebrake_demand_n = np.zeros(3)
            self._bs = blend_init(control_p)
            self._hs = handover_init(control_p)
            self._hold = electric_handover == "hold_until_air"
            self._bc_all = np.full(6, math.nan)
            # the service stop an emergency replaced (control.handover.service_shadow): blend inputs
            self._sh_dem = np.zeros(6)
            self._sh_cap = np.zeros(6)
            self._sh_ok = np.zeros(6)
            self._blend_e = np.zeros(3)  # blend's electric request and air of its last call
            self._blend_air = np.zeros(6)
            self._bc_index = self.tx_status.info.index("BcPressure")
        self._every_demand = max(1, round(self.tx_demand.info.cycle_s * 1e9 / self.cycle_ns))
        if master:
            self._blend_p = blend_params(control_p, self._every_demand)
        self.n = 0
        self.last_echo = -1
        self.source = CommandSource(max_delta_counter)
        self.conflict_cycle = -1
        """Cycle at which a conflicting command source was seen (-1: none): emergency from then on."""
        self.silenced = False
        self.delay_cycles = 0
        self._delayed: deque[tuple[int, int, bytes]] = deque()

    # --- fault injection ------------------------------------------------------------------
    def silence(self, on: bool = True) -> None:
        """Stop (or resume) sending anything — a BCU that died or lost its bus."""
        self.silenced = on

    def delay(self, cycles: int) -> None:
        """Send every frame ``cycles`` cycles late (0: on time)."""
        self.delay_cycles = max(0, cycles)

    def disturb(self, message: str, mode: str, count: int = -1, gap: int = 1) -> None:
        """E2E disturbance on outgoing ``message``: freeze, skip (``gap`` values) or corrupt_crc."""
        tx = self.tx[message]
        if tx.e2e is None:
            raise ConfigError(f"{self.name}: {message} is not E2E-protected: no {mode} disturbance possible")
        tx.e2e.inject(mode, count, gap)

    def warm_up(self) -> None:
        """Compile (or load from the numba cache) every kernel of a cycle on scratch copies,
        so the first real cycle is not late (real-time sessions)."""
        c = self.ctrl
        s, u, y = c.s.copy(), c.u.copy(), c.y.copy()
        bcu_demand(s, c.p, u, y, c.dt_s)
        bcu_control(s, c.p, u, y, c.dt_s)
        if self.master:
            blend(
                self._dem.copy(),
                self._cap.copy(),
                self._ok.copy(),
                self._is_motor,
                self._avail.copy(),
                self._ach.copy(),
                0.0,
                c.p,
                self._bs.copy(),
                self.air_force_n.copy(),
                self.ebrake_demand_n.copy(),
            )
            hs = self._hs.copy()
            service_shadow(
                hs,
                c.p,
                True,
                0.0,
                0.0,
                self._cap,
                self._ok,
                self._sh_dem.copy(),
                self._sh_cap.copy(),
                self._sh_ok.copy(),
            )
            handover_step(hs, c.p, True, True, self._bc_all.copy(), self.ebrake_demand_n.copy(), self._blend_air.copy())
        if not self.controller_only:
            ep_cycle(self.ep_x.copy(), self.ep_p, 1, self._inlet, self._exhaust, self.ep_steps, self.ep_dt_s)
            pn.ep_v1_pressure_pa(self.ep_x, 0)
            pn.ep_bc_pressure_pa(self.ep_x, 0)

    def admit_trigger(self, usable: bool, data: bytes | bytearray) -> bool:
        """Whether this ``PC_TrainCmd`` frame steps the BCU (:mod:`hilbench.emulation.command_source`)."""
        if not usable and self.rx_cmd.last_fault in GARBAGE:
            self.source.garbage()
            return False
        if self.rx_cmd.checker is None:
            return True
        ok = self.source.admit(data[1] & 0x0F)
        if self.source.conflict and self.conflict_cycle < 0:
            self.conflict_cycle = self.n
        return ok

    # --- one cycle ------------------------------------------------------------------------
    @property
    def now_ns(self) -> int:
        return self.n * self.cycle_ns

    def step(self, cmd_usable: bool) -> list[tuple[int, bytes]]:
        """One controller cycle, triggered by a ``PC_TrainCmd`` frame; returns frames to send."""
        now = self.now_ns
        c = self.ctrl
        u = c.u
        cmd = self.rx_cmd.values
        echo = int(cmd[3]) if cmd_usable else (self.last_echo + 1) % 256
        self.last_echo = echo
        mode, demand, blended, valid = float(cmd[0]), float(cmd[2]), float(cmd[4]), 1.0 if cmd_usable else 0.0
        if self.conflict_cycle >= 0:  # conflicting command source: own safe reaction, no command obeyed
            mode, blended, valid = float(MODE_EMERGENCY), 0.0, 1.0
        stale = not self.rx_axle.fresh(now)
        ax0, ax1, ref = (float(v) for v in self.rx_axle.values[:3])
        if math.isnan(ax0) or math.isnan(ax1) or math.isnan(ref):
            ax0 = ax1 = ref = 0.0
        air_spring = (self.rx_load.values[0] * _KPA + P_ATM_PA) if self.rx_load.fresh(now) else math.nan
        if self.rx_vt.fresh(now):
            vt = self.rx_vt.values
            u[U_PWM_PERIOD_S], u[U_PWM_ON_S], u[U_PWM_VALVE] = vt[0], vt[1], vt[2]
        else:
            u[U_PWM_PERIOD_S] = u[U_PWM_ON_S] = u[U_PWM_VALVE] = 0.0
        if self.rx_sim is not None:
            if self.rx_sim.fresh(now):
                self.v1_pa = self.rx_sim.values[0] * _KPA + P_ATM_PA
                self.bc_pa = self.rx_sim.values[1] * _KPA + P_ATM_PA
            else:
                stale = True
        write_inputs(u, mode, demand, blended, valid, ax0, ax1, ref, air_spring, self.v1_pa)
        c.demand()
        y = c.y
        out: list[tuple[int, bytes]] = []
        if self.n % self._every_demand == 0:
            out.append(self._encode(self.tx_demand, (y[Y_FORCE_DEMAND_N], y[Y_ADHESION_CAP_N], y[Y_ELECTRIC_OK])))
        air: float | None
        if self.master:
            air = self._blend(now, y, out)
        else:
            air = float(self.rx_air.values[self._air_index]) if self.rx_air.fresh(now) else None  # type: ignore[union-attr]  # set for non-masters
        c.control(air)
        if not self.controller_only:
            self._inlet[0] = y[Y_INLET]
            self._exhaust[0] = y[Y_EXHAUST]
            ep_cycle(self.ep_x, self.ep_p, 1, self._inlet, self._exhaust, self.ep_steps, self.ep_dt_s)
            self.v1_pa = pn.ep_v1_pressure_pa(self.ep_x, 0)
            self.bc_pa = pn.ep_bc_pressure_pa(self.ep_x, 0)
        faults = status_faults(int(y[Y_FAULTS]), stale or self.conflict_cycle >= 0)
        out.append(
            self._encode(
                self.tx_status,
                (
                    (self.v1_pa - P_ATM_PA) / _KPA,
                    (self.bc_pa - P_ATM_PA) / _KPA,
                    (y[Y_TARGET_PA] - P_ATM_PA) / _KPA,
                    y[Y_INLET],
                    1.0 if y[Y_EXHAUST] >= 0.5 else 0.0,
                    y[Y_WSP_STATE],
                    faults,
                    echo,
                ),
            )
        )
        self.n += 1
        return self._release(out)

    def _blend(self, now: int, y: np.ndarray, out: list[tuple[int, bytes]]) -> float:
        me = self.bogie - 1
        dem, cap, ok = self._dem, self._cap, self._ok
        dem[me], cap[me], ok[me] = y[Y_FORCE_DEMAND_N], y[Y_ADHESION_CAP_N], y[Y_ELECTRIC_OK]
        for b, rx in self.rx_demand.items():
            if rx.fresh(now):
                dem[b - 1], cap[b - 1], ok[b - 1] = rx.values[0], rx.values[1], rx.values[2]
            else:
                dem[b - 1] = cap[b - 1] = ok[b - 1] = 0.0
        self._avail[:] = 0.0
        self._ach[:] = 0.0
        for k, rx in self.rx_ebrake.items():
            if rx.fresh(now):
                self._ach[k - 1], self._avail[k - 1] = rx.values[0], rx.values[1]
        frame_cycle = self.n % self._every_demand == 0
        emergency = int(y[Y_MODE]) == MODE_EMERGENCY
        u = self.ctrl.u
        service = u[U_MODE] == MODE_SERVICE and u[U_INPUTS_VALID] > 0.5
        goal = min(max(u[U_DEMAND_M_S2], 0.0), self.ctrl.p[P_A_SERVICE_MAX]) if service else 0.0
        sdem, scap, sok = self._sh_dem, self._sh_cap, self._sh_ok
        service_shadow(self._hs, self.ctrl.p, emergency, y[Y_DECEL_CMD_M_S2], goal, cap, ok, sdem, scap, sok)
        shadow = emergency and self._hold  # blend on as the service stop would (control.handover)
        if frame_cycle:  # between the demand frames the allocation is held (see blend_params)
            speed = self.rx_axle.values[2]
            blend(
                sdem if shadow else dem,
                scap if shadow else cap,
                sok if shadow else ok,
                self._is_motor,
                self._avail,
                self._ach,
                0.0 if math.isnan(speed) else speed,
                self._blend_p,
                self._bs,
                self.air_force_n,
                self.ebrake_demand_n,
            )
            self._blend_e[:] = self.ebrake_demand_n
            self._blend_air[:] = self.air_force_n
            if shadow:  # every bogie brakes its own demand in air: what the frames say
                self.air_force_n[:] = dem
        self.ebrake_demand_n[:] = self._blend_e
        bc = self._bc_all
        bc[me] = self.bc_pa
        for b, rx in self.rx_peer_status.items():
            bc[b - 1] = rx.values[self._bc_index] * _KPA + P_ATM_PA if rx.fresh(now) else math.nan
        handover_step(self._hs, self.ctrl.p, emergency, self._hold, bc, self.ebrake_demand_n, self._blend_air)
        if frame_cycle:
            a = self.air_force_n
            out.append(self._encode(self.tx_air[0], (a[0], a[1], a[2])))
            out.append(self._encode(self.tx_air[1], (a[3], a[4], a[5])))
            for k, tx in self.tx_ebd.items():
                out.append(self._encode(tx, (self.ebrake_demand_n[k - 1],)))
        elif ok[me] <= 0.5:  # not blended (pure air, emergency): its own demand at once, as blend() gives it
            return float(dem[me])
        return float(self.air_force_n[me])

    @staticmethod
    def _encode(tx: TxFrame, values: tuple[float, ...]) -> tuple[int, bytes]:
        return tx.frame_id, bytes(tx.encode(values))

    def _release(self, out: list[tuple[int, bytes]]) -> list[tuple[int, bytes]]:
        if self.silenced:
            return []
        if self.delay_cycles == 0 and not self._delayed:
            return out
        due = self.n + self.delay_cycles
        self._delayed.extend((due, fid, data) for fid, data in out)
        ready = []
        while self._delayed and self._delayed[0][0] <= self.n:
            _, fid, data = self._delayed.popleft()
            ready.append((fid, data))
        return ready
