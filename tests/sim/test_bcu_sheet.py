"""A BCU that does not know its train (issue 10): air under-delivers, the electric brake does not.

The BCUs compute cylinder pressures from their sheet; the train delivers what its actual
rigging makes of those pressures.  With a sheet whose force gain is k times the plant's, a
pure-air stop decelerates by the air force ÷ k, while a blended stop at speed — where the
force-controlled electric brake carries the demand — delivers the demand.  With sheet = plant
both deliver the demand.  The expected decelerations are computed here from the demand law
(1+ρ)·m·a/2 per bogie (physics.md §3.2), the plant's translating + rotating mass and the Davis
resistance, not from the model's outputs.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hilbench.control.bcu import bcu_init
from hilbench.control.blending import blend_init
from hilbench.control.pack import pack_control
from hilbench.paths import SCENARIO_DIR
from hilbench.sim.closed_loop import ClosedLoopRun
from hilbench.sim.scenario import load_scenario
from hilbench.system import load_system, plant_chain

K = 1.25  # sheet gain ÷ plant gain
DEMAND = 0.8  # m/s², within the electric capacity and the design adhesion at speed
WINDOW_KMH = (35.0, 20.0)  # after the build-up, before the electric fade


def _run(blending: str, k_sheet: float):  # type: ignore[no-untyped-def]
    sc = load_scenario(SCENARIO_DIR / "ep_compound_45kmh.yaml")
    steps = (dataclasses.replace(sc.brake.steps[0], service_step=None, demand_m_s2=DEMAND),)
    sc = dataclasses.replace(sc, brake=dataclasses.replace(sc.brake, blending=blending, steps=steps))
    system = load_system(sc.config_path)
    # all of the trailer's demand to the motor cars' electric brake while it is available
    system = dataclasses.replace(
        system,
        control=dataclasses.replace(
            system.control, blending=dataclasses.replace(system.control.blending, trailer_cover_fraction=1.0)
        ),
    )
    chain = plant_chain(system.train)  # the BCU that knows its train exactly ...
    chain = dataclasses.replace(
        chain, bogies=tuple(dataclasses.replace(b, shoe_mu=b.shoe_mu * k_sheet) for b in chain.bogies)
    )  # ... or over-rates μ by k
    run = ClosedLoopRun(sc, system)
    run.pc[:] = pack_control(system.control, chain)
    run.st.s[:] = np.stack([bcu_init(run.pc, b) for b in range(6)])
    run.st.bs[:] = blend_init(run.pc)
    run.run()
    return run.recording(), system


def _measured_decel(rec) -> tuple[float, float]:  # type: ignore[no-untyped-def]
    """(deceleration m/s² from a straight-line fit of v(t), mean speed m/s) over WINDOW_KMH."""
    v = rec.column("speed_m_s")
    t = rec.column("time_s")
    hi, lo = WINDOW_KMH[0] / 3.6, WINDOW_KMH[1] / 3.6
    i0 = int(np.argmax(v < hi))
    i1 = int(np.argmax(v < lo))
    slope = np.polyfit(t[i0:i1], v[i0:i1], 1)[0]
    return -float(slope), float(np.mean(v[i0:i1]))


def _masses(system) -> tuple[float, float]:  # type: ignore[no-untyped-def]
    """(Σ (1+ρ)·m over the cars — the BCUs' demand per m/s² —, Σ (m + 4·J_eff/Rw²)), plant AW0."""
    tr, ld = system.train, system.control.load
    f_per_a, m_eff = 0.0, 0.0
    for k in range(3):
        car = tr.car(k)
        bg = car.bogie
        m = car.body.aw0.mass_kg + 2 * bg.frame_mass_kg + 4 * bg.wheelset_mass_kg
        rho = ld.rotating_mass_factor_motor if car.motored else ld.rotating_mass_factor_trailer
        f_per_a += (1 + rho) * m
        j = bg.wheelset_spin_inertia_kg_m2
        if car.motored:
            j += car.drive.gear_ratio**2 * car.drive.rotor_inertia_kg_m2
        m_eff += m + 4 * j / bg.wheel_radius_m**2
    return f_per_a, m_eff


def _resistance_n(system, v: float) -> float:  # type: ignore[no-untyped-def]
    r = system.train.resistance
    return r.davis_a_n + r.davis_b_n_s_m * v + r.davis_c_n_s2_m2 * v * v


def _expected_decel(system, delivered_fraction: float, speed_m_s: float) -> float:  # type: ignore[no-untyped-def]
    """Independent: the bogies demand Σ(1+ρ)·m·a (plant AW0 masses: the exact sheet's); the
    train receives ``delivered_fraction`` of it, plus the Davis resistance, on Σ(m + 4·J_eff/Rw²)."""
    f_per_a, m_eff = _masses(system)
    return (delivered_fraction * f_per_a * DEMAND + _resistance_n(system, speed_m_s)) / m_eff


@pytest.fixture(scope="module")
def runs():  # type: ignore[no-untyped-def]
    return {(b, k): _run(b, k) for b in ("pure_air", "ep_compound") for k in (1.0, K)}


@pytest.mark.parametrize("k_sheet", [1.0, K])
def test_pure_air_delivers_the_demand_divided_by_the_gain_ratio(runs, k_sheet):
    rec, system = runs[("pure_air", k_sheet)]
    a, v = _measured_decel(rec)
    assert np.all(rec.column("ebrake_force_kn_1") == 0.0)
    assert a == pytest.approx(_expected_decel(system, 1.0 / k_sheet, v), rel=0.02)


@pytest.mark.parametrize("k_sheet", [1.0, K])
def test_blended_at_speed_delivers_the_demand_whatever_the_sheet(runs, k_sheet):
    rec, system = runs[("ep_compound", k_sheet)]
    a, v = _measured_decel(rec)
    assert np.median(rec.column("ebrake_force_kn_1")) > 10.0  # the electric brake carries it
    assert a == pytest.approx(_expected_decel(system, 1.0, v), rel=0.02)


def test_the_shortfall_is_the_physical_one(runs):
    """Brake force (M_eff·a − R) of the over-rating sheet ÷ that of the exact sheet = 1/K."""
    (rec1, system), (rec_k, _) = runs[("pure_air", 1.0)], runs[("pure_air", K)]
    _, m_eff = _masses(system)
    a1, v1 = _measured_decel(rec1)
    ak, vk = _measured_decel(rec_k)
    ratio = (m_eff * ak - _resistance_n(system, vk)) / (m_eff * a1 - _resistance_n(system, v1))
    assert ratio == pytest.approx(1.0 / K, rel=0.02)
