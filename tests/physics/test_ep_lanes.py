"""The batched EP kernel (``ep_advance_lanes``): each lane is bit for bit the 1-D ``ep_advance``
of its own variant, after every step, through valve switching, WSP dumps, the piston regimes,
a fixed supply and a bench (rigid) cylinder side by side in one call."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from hilbench.config.loader import load_section
from hilbench.jit import njit
from hilbench.paths import DEFAULT_CONFIG
from hilbench.physics import ep_lanes as el
from hilbench.physics import pneumatics as pn
from hilbench.physics.pneumatic_params import EpBrakeParams

N_UNITS = 6
DT_S = 1e-3
W = el.LANES


@njit(cache=True)
def _commands(step: int, unit: int, lane: int) -> tuple[float, float]:
    """Staggered charge/hold/vent pattern with a WSP dump (exhaust command 2) in each period."""
    q = step + 270 * unit + 110 * lane
    ph = q - (q // 1600) * 1600
    inlet = 1.0 if ph < 400 or 900 <= ph < 930 else 0.0
    exhaust = 2.0 if 1200 <= ph < 1240 else (1.0 if 1240 <= ph < 1320 else 0.0)
    return inlet, exhaust


@njit(cache=True)
def _run_both(xs, ps, ks, xa, xu, xr, pl, kl, sc, inl, exh, n_steps, out_single, out_lanes):  # type: ignore[no-untyped-def]
    ic = np.zeros(N_UNITS)
    ec = np.zeros(N_UNITS)
    xb = np.zeros(xs.shape[1])
    for lane in range(W):
        el.put_lane(xs[lane], ps[lane], ks[lane], lane, xa, xu, xr, pl, kl)
    for step in range(n_steps):
        for lane in range(W):
            for i in range(N_UNITS):
                ic[i], ec[i] = _commands(step, i, lane)
                inl[i * W + lane] = ic[i]
                exh[i * W + lane] = ec[i]
            pn.ep_advance(xs[lane], ps[lane], N_UNITS, ic, ec, DT_S, ks[lane])
        el.ep_advance_lanes(xa, xu, xr, pl, kl, sc, N_UNITS, inl, exh, DT_S)
        for lane in range(W):
            el.get_lane(xa, xu, xr, lane, xb)
            out_single[step, lane] = xs[lane]
            out_lanes[step, lane] = xb


def _variants() -> list[np.ndarray]:
    base = load_section(EpBrakeParams, DEFAULT_CONFIG.parent / "vehicle.yaml", "ep_brake")  # pistons
    bench = load_section(EpBrakeParams, DEFAULT_CONFIG, "ep_brake")  # rigid bench cylinders
    fixed = replace(base, supply=replace(base.supply, mode="fixed"))
    ps = [pn.pack_ep(prm, N_UNITS, 2) for prm in (base, bench, fixed, base)]
    ps[3][pn.P_ORI_IN] *= 1.6  # a larger inlet orifice
    ps[3][pn.P_V1] *= 0.8
    return ps


def _simulate(n: int) -> tuple[list[np.ndarray], np.ndarray, np.ndarray, np.ndarray]:
    """(parameters, initial states, 1-D runs, lane runs) of the variants over ``n`` steps."""
    ps = _variants()
    ks = [pn.ep_step_consts(p, DT_S) for p in ps]
    assert len({el.lane_key(p, k) for p, k in zip(ps, ks, strict=True)}) == 1
    xs = np.stack([pn.ep_initial_state(p, N_UNITS) for p in ps])
    x0 = xs.copy()
    lanes = el.EpLanes(N_UNITS, int(ps[0][pn.P_N_RES]))
    single = np.zeros((n, W, xs.shape[1]))
    lane_out = np.zeros_like(single)
    _run_both(xs, np.stack(ps), tuple(ks), lanes.xa, lanes.xu, lanes.xr, lanes.p, lanes.k, lanes.scratch,
              lanes.inlet, lanes.exhaust, n, single, lane_out)  # fmt: skip
    return ps, x0, single, lane_out


def test_every_lane_equals_its_one_variant_kernel_bit_for_bit() -> None:
    _, _, single, lane_out = _simulate(3200)
    assert np.array_equal(single, lane_out)
    # the run went through what it should: charged cylinders, a vented one, piston regimes, dumps
    p2 = single[:, :, pn.X_UNIT0 + pn.U_P2]
    assert p2.max() > 2.5e5 and p2[1000:].min() < 1.6e5
    stroke = single[:, 0, pn.X_UNIT0 + pn.U_XP]
    assert stroke.min() == pytest.approx(0.0) and stroke.max() > 0.0
    dump = single[:, :, pn.X_UNIT0 + pn.U_MDOT_DUMP]
    assert dump.max() > 0.0
    # the fixed supply keeps its reservoir; the others draw theirs down and recharge
    rb = pn.ep_reservoir_base(N_UNITS) + pn.R_P
    assert np.all(single[:, 2, rb] == single[0, 2, rb])
    assert single[:, 0, rb].min() < single[0, 0, rb]


def test_lanes_conserve_mass_like_the_one_variant_kernel() -> None:
    """Mass inside − supplied + exhausted is constant in every lane (physics, not a copy)."""
    ps, x0, _, lane_out = _simulate(1700)
    m0 = [pn.ep_mass_inventory_kg(x0[j], ps[j], N_UNITS) for j in range(W)]
    for j in range(W):
        inside, sup, atm = pn.ep_mass_inventory_kg(lane_out[-1, j].copy(), ps[j], N_UNITS)
        inside0 = m0[j][0]
        assert inside - sup + atm == pytest.approx(inside0, rel=1e-9)
        assert atm > 0.0
