"""Issue 10 physics corrections: return spring at the working stroke, WSP dump valve at the cylinder.

Hand calculations from physics.md §1.6 (brake chain), §2.1 (ISO 6358 orifice), §2.2 (adiabatic
chamber), written here independently of the kernels.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hilbench.errors import ConfigError
from hilbench.paths import CONFIG_DIR
from hilbench.physics import pneumatics as pn
from hilbench.physics.train_forces import brake_torque_capacity
from hilbench.physics.train_layout import P_CAR0, P_CAR_STRIDE
from hilbench.physics.train_params import Track
from hilbench.system import load_system, pack_system
from hilbench.units import P_ATM_PA

VEHICLE = CONFIG_DIR / "vehicle.yaml"
GAMMA, R_AIR, T_AMB = 1.4, 287.05, 293.15


# --- (a) return spring ----------------------------------------------------------------------


def test_brake_chain_subtracts_the_piston_force_at_the_working_stroke():
    system = load_system(VEHICLE)
    pi = system.ep_brake.brake_cylinder.piston
    area = pi.piston_area_m2
    p_thr = P_ATM_PA + pi.return_spring_preload_n / area  # piston starts to move
    f_ws = pi.return_spring_preload_n + pi.return_spring_stiffness_n_m * pi.slack_stroke_m
    p_contact = P_ATM_PA + f_ws / area  # slack taken up
    packed = pack_system(system, "AW0", Track(), 0.001)
    assert packed.p_ep[pn.P_P_CONTACT] == pytest.approx(p_contact, rel=1e-12)
    c = P_CAR0 + 1 * P_CAR_STRIDE  # the trailer
    # no shoe force anywhere on the slack stroke, shoe force as soon as the piston touches
    for p_bc in np.linspace(p_thr, p_contact, 25):
        assert brake_torque_capacity(packed.p_train, c, p_bc, 10.0) == 0.0
    assert brake_torque_capacity(packed.p_train, c, p_contact + 1e3, 10.0) > 0.0
    # at 300 kPa(g): T = n_u·μ_s(v)·η_r·i_r·[(p − p_a)·A_p − F_rs]·Rbr with F_rs at the working stroke
    br = system.train.car(1).brake
    v = 10.0
    mu = br.friction_level * float(np.interp(v * 3.6, br.friction_speed_kmh, br.friction_coefficient))
    rw = system.train.car(1).bogie.wheel_radius_m
    hand = br.units_per_wheelset * mu * br.lever_efficiency * br.lever_ratio * (300e3 * area - f_ws) * rw
    assert brake_torque_capacity(packed.p_train, c, P_ATM_PA + 300e3, v) == pytest.approx(hand, rel=1e-9)
    # the old 1000 N spring overstated it by 2.3 % (physics audit, issue 10)
    assert (300e3 * area - pi.return_spring_preload_n) / (300e3 * area - f_ws) == pytest.approx(1.023, abs=0.001)


def test_a_chain_spring_other_than_the_piston_is_refused(tmp_path: Path):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(
        f"extends: {VEHICLE}\ntrain:\n  car_types:\n    T:\n      brake:\n        return_spring_force_n: 1000.0\n"
    )
    with pytest.raises(ConfigError) as e:
        load_system(cfg)
    msg = str(e.value)
    assert "\n" not in msg and "train.car_types.T.brake.return_spring_force_n" in msg and "1200" in msg


# --- (b) WSP dump valve ---------------------------------------------------------------------


def _iso6358(p_u: float, t_u: float, p_d: float, c: float, b: float) -> float:
    """ṁ = C·ρ0·p_u·√(T0/T_u)·φ(r), m = 0.5 (physics.md §2.1), subsonic and choked only."""
    r = p_d / p_u
    phi = 1.0 if r <= b else math.sqrt(max(0.0, 1.0 - ((r - b) / (1.0 - b)) ** 2))
    return c * 1.185 * p_u * math.sqrt(293.15 / t_u) * phi


def _charge_v2(x: np.ndarray, p_pa: float, volume_m3: float) -> None:
    u = pn.X_UNIT0
    x[u + pn.U_M2] = p_pa * volume_m3 / (R_AIR * T_AMB)
    x[u + pn.U_E2] = p_pa * volume_m3 / (GAMMA - 1.0)
    x[u + pn.U_P2] = p_pa
    x[u + pn.U_T2] = T_AMB


def test_dump_valve_blowdown_matches_the_adiabatic_hand_calculation():
    """Rigid 4 L cylinder, no wall heat, the tube nearly shut: only the dump valve vents V2."""
    system = load_system(CONFIG_DIR / "default.yaml")
    ep = system.ep_brake
    dump = dataclasses.replace(ep.dump_valve, dead_time_s=0.0, ramp_time_constant_s=0.0)
    ep = dataclasses.replace(
        ep,
        dump_valve=dump,
        tube=dataclasses.replace(ep.tube, diameter_m=1e-5),
        brake_cylinder=dataclasses.replace(ep.brake_cylinder, heat_transfer_w_m2k=0.0),
    )
    p = pn.pack_ep(ep, 1, 1)
    x = pn.ep_initial_state(p, 1)
    vol = ep.brake_cylinder.volume_m3 * ep.brake_cylinder.count
    p0 = P_ATM_PA + 330e3
    _charge_v2(x, p0, vol)
    o = ep.dump_valve.orifice
    c = 1.99e-3 * o.discharge_coefficient * math.pi * o.diameter_m**2 / 4  # C ≈ 1.99e-3·C_d·A (§2.1)

    def rhs(_t: float, y: np.ndarray) -> list[float]:
        t_gas = T_AMB * (y[0] / p0) ** ((GAMMA - 1) / GAMMA)  # adiabatic expansion of what stays
        return [-GAMMA * R_AIR * t_gas * _iso6358(y[0], t_gas, P_ATM_PA, c, o.critical_pressure_ratio) / vol]

    t_hand = np.linspace(0.0, 0.3, 31)
    hand = solve_ivp(rhs, (0.0, 0.3), [p0], t_eval=t_hand, rtol=1e-9, atol=1.0).y[0]
    model = []
    closed, dumping = np.zeros(1), np.array([2.0])
    for i in range(300):
        if i % 10 == 0:
            model.append(pn.ep_bc_pressure_pa(x, 0))
        pn.ep_step(x, p, 1, closed, dumping, 0.001)
    model.append(pn.ep_bc_pressure_pa(x, 0))
    np.testing.assert_allclose(np.array(model) - P_ATM_PA, hand - P_ATM_PA, rtol=0.02, atol=1.5e3)


def _fill_and_dump(exhaust_cmd: float) -> float:
    """Vehicle cylinders charged to 330 kPa(g), then vented with ``exhaust_cmd``: seconds until
    the cylinders are below their zero-force pressure (piston force at the working stroke)."""
    system = load_system(VEHICLE)
    ep = system.ep_brake
    p = pn.pack_ep(ep, 1, 1)
    x = pn.ep_initial_state(p, 1)
    on, off = np.ones(1), np.zeros(1)
    for _ in range(20000):
        if pn.ep_bc_pressure_pa(x, 0) >= P_ATM_PA + 330e3:
            break
        pn.ep_step(x, p, 1, on, off, 0.001)
    for _ in range(300):  # lap: V1 and the cylinders equalise
        pn.ep_step(x, p, 1, off, off, 0.001)
    p_zero = p[pn.P_P_CONTACT]
    cmd = np.array([exhaust_cmd])
    for i in range(10000):
        if pn.ep_bc_pressure_pa(x, 0) < p_zero:
            return i * 0.001
        pn.ep_step(x, p, 1, off, cmd, 0.001)
    return math.inf


def test_wsp_dump_vents_the_cylinders_in_a_quarter_second_not_through_the_tube():
    """Sizing check of the [G] dump valve against the metro figure (0.2–0.3 s), and the path it
    replaces: the EP exhaust through V1 and the tube alone takes several times longer."""
    t_dump = _fill_and_dump(2.0)
    t_ep = _fill_and_dump(1.0)
    assert 0.15 <= t_dump <= 0.35
    assert t_ep > 3 * t_dump
