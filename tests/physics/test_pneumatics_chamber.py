"""Charging, conservation and reservoir sharing of the EP unit model (physics.md §2.2, §2.5)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hilbench.config.loader import load_section
from hilbench.paths import DEFAULT_CONFIG
from hilbench.physics import pneumatics as pn
from hilbench.physics.pneumatic_params import EpBrakeParams

R = 287.05  # J/(kg·K), dry air
GAMMA = 1.4
RHO0, T0 = 1.185, 293.15  # ISO 6358 reference
DT = 1e-3


def default_params() -> EpBrakeParams:
    return load_section(EpBrakeParams, DEFAULT_CONFIG, "ep_brake")


def choked_inlet(prm: EpBrakeParams) -> EpBrakeParams:
    """Fixed supply; an inlet small against the tube so that V1 stays below b·p_s (choked)."""
    inlet = replace(
        prm.inlet_valve, orifice=replace(prm.inlet_valve.orifice, diameter_m=1.5e-3), ramp_time_constant_s=1e-3
    )
    return replace(prm, inlet_valve=inlet, supply=replace(prm.supply, mode="fixed"))


def adiabatic(prm: EpBrakeParams) -> EpBrakeParams:
    """All wall heat transfer off, supply held fixed."""
    return replace(
        prm,
        supply=replace(prm.supply, mode="fixed", heat_transfer_w_m2k=0.0),
        output_chamber=replace(prm.output_chamber, heat_transfer_w_m2k=0.0),
        brake_cylinder=replace(prm.brake_cylinder, heat_transfer_w_m2k=0.0),
    )


def charge(prm: EpBrakeParams, t_end_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inlet open from t = 0; returns (time, volume-weighted mean pressure, V1 pressure)."""
    p = pn.pack_ep(prm, 1, 1)
    x = pn.ep_initial_state(p, 1)
    v1 = prm.output_chamber.volume_m3
    v2 = prm.brake_cylinder.volume_m3 * prm.brake_cylinder.count
    n = int(round(t_end_s / DT))
    t, pm, p1 = np.zeros(n), np.zeros(n), np.zeros(n)
    u = pn.X_UNIT0
    for k in range(n):
        pn.ep_step(x, p, 1, np.ones(1), np.zeros(1), DT)
        t[k] = (k + 1) * DT
        pm[k] = (x[u + pn.U_P1] * v1 + x[u + pn.U_P2] * v2) / (v1 + v2)
        p1[k] = x[u + pn.U_P1]
    return t, pm, p1


def choked_window(prm: EpBrakeParams, t: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """Valve fully open (dead time + 20 τ_v) and V1 below b·p_s (inlet choked)."""
    v = prm.inlet_valve
    t_open = v.dead_time_s + 20 * v.ramp_time_constant_s
    b = v.orifice.critical_pressure_ratio
    return (t > t_open) & (p1 < 0.98 * b * prm.supply.initial_pressure_pa)


def choked_mdot(prm: EpBrakeParams) -> float:
    c = prm.inlet_valve.orifice.sonic_conductance()
    return c * RHO0 * prm.supply.initial_pressure_pa * np.sqrt(T0 / prm.ambient_temperature_k)


def test_adiabatic_charge_rate_is_the_closed_form() -> None:
    """h = 0, rigid: d(Σp·V)/dt = γ·R·T_s·ṁ exactly, whatever the tube does."""
    prm = adiabatic(choked_inlet(default_params()))
    t, pm, p1 = charge(prm, 1.0)
    w = choked_window(prm, t, p1)
    assert w.sum() > 20
    v = prm.output_chamber.volume_m3 + prm.brake_cylinder.volume_m3 * prm.brake_cylinder.count
    expected = GAMMA * R * prm.ambient_temperature_k * choked_mdot(prm) / v
    rate = np.diff(pm[w]) / DT
    assert rate == pytest.approx(np.full_like(rate, expected), rel=1e-6)


def test_charge_rate_lies_between_isothermal_and_adiabatic_bounds() -> None:
    prm = choked_inlet(default_params())
    t, pm, p1 = charge(prm, 1.0)
    w = choked_window(prm, t, p1)
    assert w.sum() > 100
    v = prm.output_chamber.volume_m3 + prm.brake_cylinder.volume_m3 * prm.brake_cylinder.count
    mdot = choked_mdot(prm)
    iso = R * prm.ambient_temperature_k * mdot / v
    adi = GAMMA * iso
    rate = np.diff(pm[w]) / DT
    assert np.all(rate > iso) and np.all(rate < adi)
    # very strong wall exchange drives the chamber to the isothermal bound
    hot = replace(
        prm,
        output_chamber=replace(prm.output_chamber, heat_transfer_w_m2k=2e4),
        brake_cylinder=replace(prm.brake_cylinder, heat_transfer_w_m2k=2e4),
    )
    t, pm, p1 = charge(hot, 1.0)
    rate = np.diff(pm[choked_window(hot, t, p1)]) / DT
    assert rate[-1] == pytest.approx(iso, rel=0.02)


def run_mixed(prm: EpBrakeParams, n_units: int, upr: int, exhaust: bool, t_end_s: float = 12.0):
    """Staggered PWM on every unit (inlet; exhaust pulses when ``exhaust``)."""
    p = pn.pack_ep(prm, n_units, upr)
    x = pn.ep_initial_state(p, n_units)
    ic, ec = np.zeros(n_units), np.zeros(n_units)
    m0 = pn.ep_mass_inventory_kg(x, p, n_units)[0]
    e0 = pn.ep_energy_inventory_j(x, p, n_units)[0]
    for k in range(int(round(t_end_s / DT))):
        t = k * DT
        for i in range(n_units):
            phase = (t + 0.13 * i) % 1.6
            ic[i] = 1.0 if phase < 0.4 else 0.0
            ec[i] = 1.0 if exhaust and 1.0 < phase < 1.15 else 0.0
        pn.ep_step(x, p, n_units, ic, ec, DT)
    return x, p, m0, e0


@pytest.mark.parametrize("mode", ["fixed", "recharged"])
def test_mass_is_conserved_across_reservoir_v1_v2(mode: str) -> None:
    prm = default_params()
    prm = replace(prm, supply=replace(prm.supply, mode=mode))
    x, p, m0, _ = run_mixed(prm, 6, 2, exhaust=False)
    inside, supplied, exhausted = pn.ep_mass_inventory_kg(x, p, 6)
    assert exhausted == 0.0
    assert inside - supplied == pytest.approx(m0, rel=1e-9)
    assert inside > m0 if mode == "recharged" else supplied > 0.0


def test_mass_and_energy_accounts_close_with_exhaust_and_recharge() -> None:
    x, p, m0, e0 = run_mixed(default_params(), 6, 2, exhaust=True)
    inside, supplied, exhausted = pn.ep_mass_inventory_kg(x, p, 6)
    assert exhausted > 0.0 and supplied > 0.0
    assert inside - supplied + exhausted == pytest.approx(m0, rel=1e-9)
    e, h_in, h_out, q_wall, w_piston = pn.ep_energy_inventory_j(x, p, 6)
    assert q_wall < 0.0 and w_piston == 0.0
    assert e - h_in + h_out - q_wall + w_piston == pytest.approx(e0, rel=1e-9)


def test_shared_reservoir_equals_one_unit_with_its_share() -> None:
    """Two units on one reservoir, same commands ≡ one unit on half the reservoir."""
    prm = default_params()
    assert prm.supply.units_sharing == 2
    p2, p1 = pn.pack_ep(prm, 2, 2), pn.pack_ep(prm, 1, 1)
    x2, x1 = pn.ep_initial_state(p2, 2), pn.ep_initial_state(p1, 1)
    for k in range(6000):
        cmd = 1.0 if (k * DT) % 1.6 < 0.4 else 0.0
        pn.ep_step(x2, p2, 2, np.full(2, cmd), np.zeros(2), DT)
        pn.ep_step(x1, p1, 1, np.full(1, cmd), np.zeros(1), DT)
    for i in (0, 1):
        assert pn.ep_bc_pressure_pa(x2, i) == pytest.approx(pn.ep_bc_pressure_pa(x1, 0), rel=1e-12)
    assert pn.ep_reservoir_pressure_pa(x2, p2, 2, 1) == pytest.approx(
        pn.ep_reservoir_pressure_pa(x1, p1, 1, 0), rel=1e-12
    )


def test_isolated_reservoir_sag_matches_isothermal_estimate() -> None:
    """No recharge (tiny choke): after the BCs are charged and everything has cooled, the
    reservoir has dropped by ΣV_bc·Δp_bc/V_res (physics.md §2.5)."""
    prm = default_params()
    choke = replace(prm.supply.charging_choke, diameter_m=1e-7)
    prm = replace(
        prm,
        supply=replace(prm.supply, charging_choke=choke, heat_transfer_w_m2k=200.0),
        output_chamber=replace(prm.output_chamber, heat_transfer_w_m2k=200.0),
        brake_cylinder=replace(prm.brake_cylinder, heat_transfer_w_m2k=200.0),
    )
    p = pn.pack_ep(prm, 2, 2)
    x = pn.ep_initial_state(p, 2)
    for k in range(40000):
        cmd = 1.0 if k * DT < 1.0 else 0.0
        pn.ep_step(x, p, 2, np.full(2, cmd), np.zeros(2), DT)
    p_bc = pn.ep_bc_pressure_pa(x, 0)
    p_r = pn.ep_reservoir_pressure_pa(x, p, 2, 0)
    v_r = prm.supply.volume_m3
    v_units = 2 * (prm.output_chamber.volume_m3 + prm.brake_cylinder.volume_m3 * prm.brake_cylinder.count)
    p_s = prm.supply.initial_pressure_pa
    # isothermal mass balance: p_s·V_r + p_a·V_units = p_r·V_r + p_bc·V_units
    assert p_r == pytest.approx((p_s * v_r + 101325.0 * v_units - p_bc * v_units) / v_r, rel=1e-4)


@settings(max_examples=25, deadline=None)
@given(
    v1_m3=st.floats(1e-6, 1e-3),
    d_in_m=st.floats(0.5e-3, 8e-3),
    d_tube_m=st.floats(0.5e-3, 10e-3),
    d_ex_m=st.floats(0.5e-3, 8e-3),
    v2_m3=st.floats(0.1e-3, 5e-3),
    mode=st.sampled_from(["bench", "vehicle"]),
    substeps=st.integers(1, 3),
)
def test_any_geometry_stays_between_atmosphere_and_supply(
    v1_m3: float, d_in_m: float, d_tube_m: float, d_ex_m: float, v2_m3: float, mode: str, substeps: int
) -> None:
    """Engineers tune diameters and volumes freely: no overshoot, no NaN, mass conserved."""
    prm = default_params()
    prm = replace(
        prm,
        substeps=substeps,
        output_chamber=replace(prm.output_chamber, volume_m3=v1_m3),
        inlet_valve=replace(prm.inlet_valve, orifice=replace(prm.inlet_valve.orifice, diameter_m=d_in_m)),
        exhaust_valve=replace(prm.exhaust_valve, orifice=replace(prm.exhaust_valve.orifice, diameter_m=d_ex_m)),
        tube=replace(prm.tube, diameter_m=d_tube_m),
        brake_cylinder=replace(prm.brake_cylinder, mode=mode, volume_m3=v2_m3),
    )
    p = pn.pack_ep(prm, 2, 2)
    x = pn.ep_initial_state(p, 2)
    m0 = pn.ep_mass_inventory_kg(x, p, 2)[0]
    p_s = prm.supply.initial_pressure_pa
    lo, hi = np.inf, 0.0
    for k in range(2000):
        ph = (k * DT) % 1.0
        ic = np.array([1.0 if ph < 0.3 else 0.0, 1.0 if ph < 0.05 else 0.0])
        ec = np.array([1.0 if 0.6 < ph < 0.8 else 0.0, 0.0])
        pn.ep_step(x, p, 2, ic, ec, DT)
        for i in range(2):
            lo = min(lo, pn.ep_v1_pressure_pa(x, i), pn.ep_bc_pressure_pa(x, i))
            hi = max(hi, pn.ep_v1_pressure_pa(x, i), pn.ep_bc_pressure_pa(x, i))
    assert np.all(np.isfinite(x))
    assert 101325.0 * (1 - 1e-6) <= lo and hi <= p_s * (1 + 1e-6)
    inside, supplied, exhausted = pn.ep_mass_inventory_kg(x, p, 2)
    assert inside - supplied + exhausted == pytest.approx(m0, rel=1e-9)
