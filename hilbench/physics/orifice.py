"""ISO 6358 compressible orifice flow with m = 0.5 (Sanville form), physics.md §2.1.

    ṁ = C·ρ0·p_u·√(T0/T_u)·φ(r),   r = p_d/p_u
    φ = 1                             r ≤ b          (choked)
    φ = √(1 − ((r − b)/(1 − b))²)    b < r ≤ β_lam  (subsonic)
    φ = φ(β_lam)·(1 − r)/(1 − β_lam) r > β_lam      (laminar, linear, matched at β_lam)

Flow goes from the higher to the lower pressure; the upstream temperature is that of
the higher-pressure side.  Only square roots: cheap in the sub-stepped kernels.  Both are
taken as ``math.sqrt(abs(·))`` (the same number for the non-negative arguments they have), so
numba emits the ``llvm.sqrt`` instruction, not a libm call, and the batched EP kernel
vectorises (:mod:`hilbench.physics.pneumatics_substep`).
"""

from __future__ import annotations

import math

from hilbench.jit import njit
from hilbench.physics.pneumatic_params import ISO_RHO0_KG_M3, ISO_T0_K

__all__ = ["OrificeConsts", "orifice_consts", "iso6358_flow", "orifice_mass_flow"]

OrificeConsts = tuple[float, float, float, float]
"""(k = C·ρ0·√T0, b, 1/(1−b), φ(β_lam)/(1−β_lam)): what the kernel needs."""


def orifice_consts(sonic_conductance_m3_s_pa: float, critical_ratio: float, laminar_ratio: float) -> OrificeConsts:
    """Pre-computed kernel constants of one restriction."""
    if not 0.0 <= critical_ratio < laminar_ratio < 1.0:
        raise ValueError(f"need 0 <= b < beta_lam < 1, got b={critical_ratio}, beta_lam={laminar_ratio}")
    k = sonic_conductance_m3_s_pa * ISO_RHO0_KG_M3 * math.sqrt(ISO_T0_K)
    inv_1mb = 1.0 / (1.0 - critical_ratio)
    z = (laminar_ratio - critical_ratio) * inv_1mb
    lam_slope = math.sqrt(1.0 - z * z) / (1.0 - laminar_ratio)
    return (k, critical_ratio, inv_1mb, lam_slope)


@njit(cache=True, inline="always")
def iso6358_flow(
    p_a: float,
    t_a: float,
    p_b: float,
    t_b: float,
    k: float,
    b: float,
    inv_1mb: float,
    beta_lam: float,
    lam_slope: float,
) -> tuple[float, float, float]:
    """Mass flow a→b [kg/s] (negative: b→a) and its partials ∂ṁ/∂p_a, ∂ṁ/∂p_b [kg/(s·Pa)].

    ``k`` = C·ρ0·√T0 times the opening fraction; k = 0 gives no flow.
    """
    if k <= 0.0:
        return 0.0, 0.0, 0.0
    if p_a >= p_b:
        p_u = p_a
        t_u = t_a
        sign = 1.0
    else:
        p_u = p_b
        t_u = t_b
        sign = -1.0
    r = (p_b if sign > 0.0 else p_a) / p_u
    g = k / math.sqrt(abs(t_u))
    if r <= b:
        phi = 1.0
        dphi = 0.0
    elif r <= beta_lam:
        z = (r - b) * inv_1mb
        phi = math.sqrt(abs(1.0 - z * z))
        dphi = -z * inv_1mb / phi
    else:
        phi = lam_slope * (1.0 - r)
        dphi = -lam_slope
    mdot_u = g * p_u * phi
    d_up = g * (phi - r * dphi)
    d_down = g * dphi
    if sign > 0.0:
        return mdot_u, d_up, d_down
    return -mdot_u, -d_down, -d_up


def orifice_mass_flow(
    p_a_pa: float,
    t_a_k: float,
    p_b_pa: float,
    t_b_k: float,
    sonic_conductance_m3_s_pa: float,
    critical_ratio: float,
    laminar_ratio: float,
) -> float:
    """Mass flow a→b [kg/s] through a fully open ISO 6358 restriction (Python helper)."""
    k, b, inv_1mb, lam = orifice_consts(sonic_conductance_m3_s_pa, critical_ratio, laminar_ratio)
    return float(iso6358_flow(p_a_pa, t_a_k, p_b_pa, t_b_k, k, b, inv_1mb, laminar_ratio, lam)[0])
