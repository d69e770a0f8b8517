"""ISO 6358 orifice flow (physics.md §2.1) against the formula evaluated here."""

from __future__ import annotations

import math

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from hilbench.physics.orifice import iso6358_flow, orifice_consts, orifice_mass_flow
from hilbench.physics.pneumatic_params import OrificeParams

RHO0 = 1.185  # kg/m3, ISO 6358 reference density
T0 = 293.15  # K, ISO 6358 reference temperature
C = 1.0e-8  # m3/(s·Pa) = 1 dm3/(s·bar)
B = 0.4
BETA = 0.999


def iso_formula(p_u: float, t_u: float, p_d: float) -> float:
    """ISO 6358 with m = 0.5 and the linear laminar end, written out independently."""
    r = p_d / p_u
    base = C * RHO0 * p_u * math.sqrt(T0 / t_u)
    if r <= B:
        return base
    if r <= BETA:
        return base * math.sqrt(1.0 - ((r - B) / (1.0 - B)) ** 2)
    phi_beta = math.sqrt(1.0 - ((BETA - B) / (1.0 - B)) ** 2)
    return base * phi_beta * (1.0 - r) / (1.0 - BETA)


def flow(p_a: float, t_a: float, p_b: float, t_b: float) -> float:
    return orifice_mass_flow(p_a, t_a, p_b, t_b, C, B, BETA)


def test_choked_flow_is_independent_of_downstream_pressure() -> None:
    p_u = 800e3
    flows = [flow(p_u, 300.0, r * p_u, 250.0) for r in (0.05, 0.2, 0.35, B)]
    assert max(flows) - min(flows) <= 1e-12 * flows[0]
    assert flow(p_u, 300.0, 0.6 * p_u, 250.0) < 0.95 * flows[0]


@pytest.mark.parametrize("r", [0.3, 0.8, 0.9995])
def test_matches_analytic_formula(r: float) -> None:
    """Choked, subsonic and laminar operating points."""
    p_u, t_u = 700e3, 320.0
    assert flow(p_u, t_u, r * p_u, 280.0) == pytest.approx(iso_formula(p_u, t_u, r * p_u), rel=1e-12)


def test_flow_reverses_with_the_pressure_difference_and_upstream_temperature() -> None:
    fwd = flow(600e3, 330.0, 200e3, 290.0)
    rev = flow(200e3, 290.0, 600e3, 330.0)
    assert fwd > 0.0 and rev == pytest.approx(-fwd, rel=1e-14)
    # the upstream (higher-pressure) side's temperature sets the flow
    assert flow(600e3, 330.0, 200e3, 200.0) == pytest.approx(fwd, rel=1e-14)
    assert fwd == pytest.approx(iso_formula(600e3, 330.0, 200e3), rel=1e-12)


def test_zero_at_equal_pressure_and_linear_near_it() -> None:
    assert flow(500e3, 300.0, 500e3, 300.0) == 0.0
    small = flow(500e3 * (1 + 1e-5), 300.0, 500e3, 300.0)
    double = flow(500e3 * (1 + 2e-5), 300.0, 500e3, 300.0)
    assert small > 0.0 and double == pytest.approx(2.0 * small, rel=1e-4)


@pytest.mark.parametrize("r", [B, BETA])
def test_continuous_at_region_boundaries(r: float) -> None:
    p_u = 800e3
    below, above = flow(p_u, 300.0, r * p_u * (1 - 1e-10), 300.0), flow(p_u, 300.0, r * p_u * (1 + 1e-10), 300.0)
    assert above == pytest.approx(below, rel=1e-6)


def _region(p_a: float, p_b: float) -> tuple[bool, int]:
    """(flow direction, ISO 6358 region 0 choked / 1 subsonic / 2 laminar) of an operating point."""
    r = min(p_a, p_b) / max(p_a, p_b)
    return p_a >= p_b, 0 if r <= B else (1 if r <= BETA else 2)


@settings(max_examples=200, deadline=None)
# issue 11.10: the kind of point that failed about 1 seed in 60 (stencil across r = b)
@example(p_a=5.0e5, ratio=B + 1e-7, t_a=300.0, t_b=300.0)
@given(
    p_a=st.floats(1.0e5, 1.0e6), ratio=st.floats(0.05, 1.5), t_a=st.floats(250.0, 400.0), t_b=st.floats(250.0, 400.0)
)
def test_partials_match_finite_differences(p_a: float, ratio: float, t_a: float, t_b: float) -> None:
    """The linearly-implicit step relies on ∂ṁ/∂p; check them numerically."""
    p_b = ratio * p_a
    k, b, inv, lam = orifice_consts(C, B, BETA)
    m, dpa, dpb = iso6358_flow(p_a, t_a, p_b, t_b, k, b, inv, BETA, lam)
    h = 1e-3 * abs(p_a - p_b) / 10.0 + 1e-6
    for analytic, shift_a in ((dpa, True), (dpb, False)):
        pa2, pb2 = (p_a + h, p_b) if shift_a else (p_a, p_b + h)
        pa0, pb0 = (p_a - h, p_b) if shift_a else (p_a, p_b - h)
        if (pa2 - pb2) * (pa0 - pb0) <= 0.0:
            continue  # the upstream temperature switches inside the stencil
        if len({_region(pa2, pb2), _region(p_a, p_b), _region(pa0, pb0)}) > 1:
            # the stencil straddles r = b (choked/subsonic) or r = β (subsonic/laminar): ṁ is C¹ at
            # b and only C⁰ at β, so a central difference there has an O(h) error, not O(h²)
            continue
        fd = (
            iso6358_flow(pa2, t_a, pb2, t_b, k, b, inv, BETA, lam)[0]
            - iso6358_flow(pa0, t_a, pb0, t_b, k, b, inv, BETA, lam)[0]
        ) / (2 * h)
        assert analytic == pytest.approx(fd, rel=2e-3, abs=1e-14)
    assert m == pytest.approx(
        math.copysign(1.0, p_a - p_b) * iso_formula(max(p_a, p_b), t_a if p_a >= p_b else t_b, min(p_a, p_b)),
        rel=1e-12,
        abs=1e-18,
    )


def test_diameter_conversion_matches_physics_md_rule() -> None:
    """C [dm3/(s·bar)] ≈ 0.2 × S_eff [mm2] (physics.md §2.1), S_eff = C_d·A."""
    o = OrificeParams(diameter_m=3.0e-3, discharge_coefficient=0.8, critical_pressure_ratio=0.5)
    s_eff_mm2 = 0.8 * math.pi * 3.0**2 / 4.0
    c_dm3_s_bar = o.sonic_conductance() * 1e3 * 1e5
    assert c_dm3_s_bar == pytest.approx(0.2 * s_eff_mm2, rel=0.01)
    # and equal choked flow with the St-Venant form ṁ = C_d·A·C1·p_u/√T_u, C1 = 0.040418
    p_u, t_u = 900e3, 293.15
    st_venant = 0.8 * math.pi * (3.0e-3) ** 2 / 4.0 * 0.040418 * p_u / math.sqrt(t_u)
    iso = orifice_mass_flow(p_u, t_u, 100e3, t_u, o.sonic_conductance(), 0.5, BETA)
    assert iso == pytest.approx(st_venant, rel=2e-4)
