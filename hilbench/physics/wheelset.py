"""One wheelset over one step: rolling (stick) / sliding on the rail, brake lock at Ω = 0.

physics.md §1.5 with a rigid vertical rail contact.  Equations (T ≥ 0 opposes Ω > 0)::

    m·ẍ_w = F_e − F_r            F_e: frame force on the wheelset + gravity along the track
    J·Ω̇   = Rw·F_r − T           F_r: rail force on the wheel, + retarding

* Rolling: F_r = F_cr = [J·F_e + m·Rw·T]/(J + m·Rw²) while |F_cr| ≤ μ0·N, else sliding.
* Sliding: F_r = μ_k(v_s)·N·sign(v_s), v_s = ẋ_w − Rw·Ω.  Re-stick is event based: when
  v_s changes sign within the step and |F_cr| ≤ μ0·N, both velocities are merged to the
  common rolling velocity that conserves m·ẋ_w + J·Ω/Rw (a small plastic impact; the caller
  books it, with the slide work, as rail dissipation).
* Friction torques (shoe T_b, running resistance T_r) never reverse Ω: if Ω would cross 0
  within the step, Ω lands on 0 and all torques are scaled to exactly what lands it there.
  At Ω = 0 the shoe holds like static friction, up to T_b (resistance and electric torque
  are zero at rest), so a locked or standing wheel does not chatter.

Returns ``(ẋ_w', Ω', mode', F_r, T_b applied, T_e applied, T_r applied)`` (torques signed,
+ opposing Ω > 0; F_r is the step-average rail force incl. any merge impulse).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from hilbench.jit import njit
from hilbench.physics.train_forces import slide_friction
from hilbench.physics.train_layout import MODE_ROLL, MODE_SLIDE

Arr = npt.NDArray[np.float64]
Result = tuple[float, float, float, float, float, float, float]


@njit(cache=True, inline="always")
def _sign(v: float) -> float:
    return 1.0 if v > 0.0 else (-1.0 if v < 0.0 else 0.0)


@njit(cache=True, inline="always")
def _critical_force(fe: float, t: float, m: float, j: float, rw: float, inv_roll: float) -> float:
    """F_cr = (J·F_e + m·Rw·T)/(J + m·Rw²); ``inv_roll`` = 1/(J + m·Rw²)."""
    return (j * fe + m * rw * t) * inv_roll


@njit(cache=True, inline="always")
def wheelset_step(
    p: Arr,
    xd: float,
    om: float,
    mode: float,
    fe: float,
    n: float,
    mu0: float,
    tb: float,
    te: float,
    tr: float,
    m: float,
    j: float,
    rw: float,
    dt: float,
    inv: tuple[float, float, float, float],
) -> Result:
    """Advance one wheelset by ``dt`` (see module docstring); ``inv`` = (1/m, 1/J, 1/Rw, 1/(J + m·Rw²))."""
    inv_m, inv_j, inv_rw, inv_roll = inv
    fmax = mu0 * n
    if om != 0.0:
        # ---------------- wheel turning: shoe and resistance slip, kinetic torques
        s_om = _sign(om)
        te_on = te if om > 0.0 else 0.0
        t = s_om * (tb + tr) + te_on
        fcr = _critical_force(fe, t, m, j, rw, inv_roll)
        vs = xd - rw * om
        sv = _sign(vs) if vs != 0.0 else _sign(fcr)
        if mode == MODE_ROLL and abs(fcr) > fmax:
            mode = MODE_SLIDE
            sv = _sign(fcr)  # v_s is 0 (± rounding) on the transition: slide the way F_cr pushes
        if mode == MODE_ROLL:
            fr = fcr
            acc = (fe - fr) * inv_m
            alpha = acc * inv_rw
        else:
            fr = sv * slide_friction(p, mu0, vs) * n
            acc = (fe - fr) * inv_m
            alpha = (rw * fr - t) * inv_j
        xd1 = xd + acc * dt
        om1 = om + alpha * dt
        scale = 1.0
        if om1 * s_om < 0.0:
            # Ω reaches 0 within the step: land exactly on it (the torques stop there)
            om1 = 0.0
            if mode == MODE_ROLL:
                xd1 = 0.0
                fr = fe + m * xd / dt
            t_eff = rw * fr + j * om / dt
            scale = t_eff / t if t != 0.0 else 0.0
            if scale < 0.0:
                scale = 0.0
            elif scale > 1.0:
                scale = 1.0
        elif mode == MODE_SLIDE:
            vs1 = xd1 - rw * om1
            if vs1 * vs <= 0.0 and abs(fcr) <= fmax:
                vc = (m * xd1 + j * om1 / rw) / (m + j / (rw * rw))
                fr += m * (xd1 - vc) / dt
                xd1 = vc
                om1 = vc / rw
                mode = MODE_ROLL
        return xd1, om1, mode, fr, scale * s_om * tb, scale * te_on, scale * s_om * tr
    # ---------------- wheel at rest in rotation (locked or standing): the shoe holds up to tb
    if mode == MODE_ROLL:
        t_req = rw * fe  # torque that keeps the standing wheelset at rest (ẍ_w = Ω̇ = 0)
        if abs(t_req) <= tb:
            if abs(fe) <= fmax:
                return 0.0, 0.0, MODE_ROLL, fe, t_req, 0.0, 0.0
            mode = MODE_SLIDE  # brake holds the wheel, the rail does not: locked slide
        else:
            th = _sign(t_req) * tb  # brake slips: the wheelset starts rolling
            fcr = _critical_force(fe, th, m, j, rw, inv_roll)
            if abs(fcr) <= fmax:
                acc = (fe - fcr) * inv_m
                return xd + acc * dt, om + acc / rw * dt, MODE_ROLL, fcr, th, 0.0, 0.0
            mode = MODE_SLIDE
    # sliding on the rail with Ω = 0
    vs = xd
    sv = _sign(vs) if vs != 0.0 else _sign(fe)
    fr = sv * slide_friction(p, mu0, vs) * n
    t_req = rw * fr
    if abs(t_req) <= tb:
        th = t_req
        alpha = 0.0
    else:
        th = _sign(t_req) * tb
        alpha = (t_req - th) * inv_j
    acc = (fe - fr) * inv_m
    xd1 = xd + acc * dt
    om1 = alpha * dt
    vs1 = xd1 - rw * om1
    if vs1 * vs <= 0.0 and vs != 0.0:
        if om1 == 0.0:
            # locked wheel stops sliding: the rail takes the remaining momentum
            fr += m * xd1 / dt
            return 0.0, 0.0, MODE_ROLL, fr, th, 0.0, 0.0
        fcr = _critical_force(fe, th, m, j, rw, inv_roll)
        if abs(fcr) <= fmax:
            vc = (m * xd1 + j * om1 / rw) / (m + j / (rw * rw))
            fr += m * (xd1 - vc) / dt
            return vc, vc / rw, MODE_ROLL, fr, th, 0.0, 0.0
    return xd1, om1, mode, fr, th, 0.0, 0.0
