"""Three-car train mechanics: ``train_step`` (numba), the contract kernel of CONTRACTS.md §1.

Model (physics.md §1): per car a body (x, z, θ), two bogie frames (x, z, θ) and four wheelsets
(x_w, ẋ_w, Ω) on a rigid rail; primary (x, z) and secondary (x, z) spring–dampers, two
couplers; friction-brake torque per wheelset from its bogie's BC pressure, electric torque per
motor car through a dead-time + first-order-lag actuator capped by its availability curve;
Davis running resistance (rolling part A + B·v as an axle torque with its frame reaction,
aerodynamic part C·v² on the car bodies), gradient, speed-dependent adhesion with stick/slide/lock (see
:mod:`hilbench.physics.wheelset`).  Every brake torque acts on the wheelset (−T) and, as
reaction, on its bogie frame (+T).  z and θ are measured from static equilibrium; the static
preloads enter only the rail loads N and the air-spring pressure.

Integrator: semi-implicit (symplectic) Euler — all forces from the state on entry, then the
velocities, then the positions with the new velocities.  One force evaluation per step; stable
for ω·dt < 2 (the stiffest mode, primary longitudinal, has ω·dt ≈ 0.1 at 1 ms); bounded energy
error (no drift); the stick/slide/lock events are resolved exactly inside the step.  The step
allocates nothing.

Index constants (X_*, P_*, C_*, Y_*, N_Y) live in :mod:`train_layout` and are re-exported here;
``pack_train`` / ``train_initial_state`` are re-exported from :mod:`train_pack`.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from hilbench.jit import njit
from hilbench.physics.train_forces import (
    adhesion_limit,
    brake_torque_for_mu,
    ebrake_available,
    shoe_mu,
    slide_decay,
)
from hilbench.physics.train_layout import *  # noqa: F403  (the index constants are public API)
from hilbench.physics.wheelset import wheelset_step

Arr = npt.NDArray[np.float64]
F4 = tuple[float, float, float, float]
F6 = tuple[float, float, float, float, float, float]
F9 = tuple[float, float, float, float, float, float, float, float, float]
F11 = tuple[float, float, float, float, float, float, float, float, float, float, float]
Sums = tuple[float, float, float, float, float, float, float, float, float, float, float, float]

# ---- lane blocks: the step body reads and writes x and y as these blocks, slot s of lane l at
# block[s*w + l] (w lanes).  train_step passes views of one train's x and y (w = 1); the batched
# kernel (hilbench.physics.train_lanes) keeps every block as its own array of w interleaved trains.
XQ_N = X_WX0 - X_Q0
"""xq = x[X_Q0 : X_WX0]: body/frame coordinates then their rates, slot = the X_* index."""
XW_N = X_EF0 - X_WX0
"""xw = x[X_WX0 : X_EF0]: wheelset x, ẋ, Ω, mode, slot ``LW_* + axle``."""
LW_X, LW_V, LW_OM, LW_MODE = 0, X_WV0 - X_WX0, X_WOM0 - X_WX0, X_WMODE0 - X_WX0
XA_N = X_RING0 - X_EF0
"""xa = x[X_EF0 : X_RING0]: achieved e-brake forces, ring position, time, energy accumulators."""
LA_EF0 = 0
LA_RING_POS = X_RING_POS - X_EF0
LA_TIME = X_TIME - X_EF0
LA_W_SHOE = X_W_SHOE - X_EF0
LA_W_EBRAKE = X_W_EBRAKE - X_EF0
LA_W_SLIDE = X_W_SLIDE - X_EF0
LA_W_DAMPER = X_W_DAMPER - X_EF0
LA_W_RESIST = X_W_RESIST - X_EF0
LA_E_GRAVITY = X_E_GRAVITY - X_EF0
YT_N = Y_AXLE_SPEED0
"""yt = y[:Y_AXLE_SPEED0]: the train-level outputs, slot = the Y_* index."""
YA_N = Y_EBRAKE_ACHIEVED0 - Y_AXLE_SPEED0
"""ya = y[Y_AXLE_SPEED0 : Y_EBRAKE_ACHIEVED0]: the per-axle outputs, slot ``LY_* + axle``."""
LY_SPEED = 0
LY_LOAD = Y_AXLE_LOAD0 - Y_AXLE_SPEED0
LY_SLIP = Y_SLIP0 - Y_AXLE_SPEED0
LY_RAIL = Y_RAIL_FORCE0 - Y_AXLE_SPEED0
LY_MU = Y_MU_LIMIT0 - Y_AXLE_SPEED0
LY_BRAKE = Y_BRAKE_TORQUE0 - Y_AXLE_SPEED0
LY_ETORQUE = Y_ETORQUE0 - Y_AXLE_SPEED0
LY_SLIDING = Y_SLIDING0 - Y_AXLE_SPEED0
YC_N = Y_COUPLER_FORCE0 - Y_EBRAKE_ACHIEVED0
"""yc = y[Y_EBRAKE_ACHIEVED0 : Y_COUPLER_FORCE0]: the per-car outputs, slot ``LC_* + car``."""
YCP_N = Y_GEN_FORCE0 - Y_COUPLER_FORCE0
"""ycp = y[Y_COUPLER_FORCE0 : Y_GEN_FORCE0]: the coupler forces."""
LC_EB_ACH = 0
LC_EB_AVAIL = Y_EBRAKE_AVAILABLE0 - Y_EBRAKE_ACHIEVED0
LC_AIR = Y_AIR_SPRING_P0 - Y_EBRAKE_ACHIEVED0
LC_MASS = Y_CAR_MASS0 - Y_EBRAKE_ACHIEVED0
YG_N = N_Y - Y_GEN_FORCE0
"""yg = y[Y_GEN_FORCE0:]: the generalized forces on the body DOF, slot = DOF_PER_CAR·car + d."""


@njit(cache=True, inline="always")
def _ebrake_actuators(
    xa: Arr, ring: Arr, ring_stride: int, xw: Arr, p: Arr, ebrake_cmd_n: Arr, dt: float, w: int, lane: int, yc: Arr
) -> None:
    """F_ebr = e^(−τ_d s)/(T_e s + 1)·F_cmd, capped by F_avail(v) (§1.6); exact ZOH discretisation.

    The dead-time ring of car k of ``lane`` is ``ring[(lane*N_CARS + k)*ring_stride + i]``,
    i < its capacity ``P_RING_CAP`` (a lane's own; ``ring_stride`` ≥ every lane's)."""
    cap = int(p[P_RING_CAP * w + lane])
    pos = int(xa[LA_RING_POS * w + lane])
    for k in range(N_CARS):
        pc = p[(P_CAR0 + k * P_CAR_STRIDE) * w :]
        if pc[C_MOTORED * w + lane] == 0.0:
            xa[(LA_EF0 + k) * w + lane] = 0.0
            yc[(LC_EB_ACH + k) * w + lane] = 0.0
            yc[(LC_EB_AVAIL + k) * w + lane] = 0.0
            continue
        v = 0.0
        for a in range(4 * k, 4 * k + 4):
            v += xw[(LW_OM + a) * w + lane]
        v = max(v * pc[C_RW * w + lane] * 0.25, 0.0)
        avail = ebrake_available(pc, w, lane, v)
        rb = (lane * N_CARS + k) * ring_stride
        ring[rb + pos] = max(ebrake_cmd_n[k * w + lane], 0.0)
        if dt == p[P_STEP_NOM * w + lane]:  # the nominal step: discretisation packed (no division, no exp)
            nd = int(pc[C_E_ND_NOM * w + lane])
            alpha = pc[C_E_ALPHA_NOM * w + lane]
        else:
            nd = int(pc[C_E_DEAD * w + lane] / dt + 0.5)
            if nd > cap - 1:
                nd = cap - 1
            alpha = 1.0 - math.exp(-dt / pc[C_E_LAG * w + lane])
        i_old = pos - nd
        target = min(ring[rb + (i_old + cap if i_old < 0 else i_old)], avail)  # (pos - nd) mod cap, 0 <= nd < cap
        f = xa[(LA_EF0 + k) * w + lane]
        f += alpha * (target - f)
        f = min(max(f, 0.0), avail)
        xa[(LA_EF0 + k) * w + lane] = f
        yc[(LC_EB_ACH + k) * w + lane] = f
        yc[(LC_EB_AVAIL + k) * w + lane] = avail
    xa[LA_RING_POS * w + lane] = pos + 1 if pos + 1 < cap else 0


@njit(cache=True, inline="always")
def _axle_tables(xw: Arr, p: Arr, w: int, ya: Arr) -> None:
    """Per axle, from the state on entry: shoe μ_s(v) (a table search, branch-free) and the
    slide-friction decay (an exp: a scalar loop of its own), parked in the axle's brake-torque
    and slip outputs until its wheelset step reads them (the car loop then has no inner loop
    and no libm call).

    The decay is taken at the slip on entry of a sliding or locked (Ω = 0) wheel, and at zero
    slip for a rolling one (its slip is 0 ± rounding; it only enters if the wheel starts to slide
    in this step), so a rolling wheel costs no exp."""
    for a in range(N_AXLES):
        pc = p[(P_CAR0 + (a // 4) * P_CAR_STRIDE) * w : (P_CAR0 + (a // 4 + 1) * P_CAR_STRIDE) * w]
        om = xw[(LW_OM + a) * w : (LW_OM + a + 1) * w]
        mu = ya[(LY_BRAKE + a) * w : (LY_BRAKE + a + 1) * w]
        for lane in range(w):
            mu[lane] = shoe_mu(pc, w, lane, abs(om[lane]) * pc[C_RW * w + lane])
    for a in range(N_AXLES):
        for lane in range(w):
            om_l = xw[(LW_OM + a) * w + lane]
            slides = xw[(LW_MODE + a) * w + lane] != MODE_ROLL or om_l == 0.0
            rw = p[(P_CAR0 + (a // 4) * P_CAR_STRIDE + C_RW) * w + lane]
            slip = xw[(LW_V + a) * w + lane] - rw * om_l
            ya[(LY_SLIP + a) * w + lane] = slide_decay(p, w, lane, slip if slides else 0.0)


@njit(cache=True, inline="always")
def _couplers(xq: Arr, p: Arr, dt: float, w: int, lane: int, yt: Arr, ycp: Arr) -> None:
    """Coupler forces F_cp = k·Δ + c·Δ̇ (tension > 0, §1.2); starts the train's accumulators
    (parked in yt: elastic energy, damper work, ... see :func:`step_body`)."""
    pe = 0.0
    wd = 0.0
    kcp = p[P_K_CP * w + lane]
    ccp = p[P_C_CP * w + lane]
    for k in range(N_CARS - 1):
        ca = P_CAR0 + k * P_CAR_STRIDE
        cb = ca + P_CAR_STRIDE
        qa = DOF_PER_CAR * k
        qb = qa + DOF_PER_CAR
        ha = p[(ca + C_HCP) * w + lane] - p[(ca + C_HC) * w + lane]
        hb = p[(cb + C_HCP) * w + lane] - p[(cb + C_HC) * w + lane]
        d = (xq[(X_Q0 + qa + D_XC) * w + lane] + ha * xq[(X_Q0 + qa + D_TC) * w + lane]) - (
            xq[(X_Q0 + qb + D_XC) * w + lane] + hb * xq[(X_Q0 + qb + D_TC) * w + lane]
        )
        dd = (xq[(X_QD0 + qa + D_XC) * w + lane] + ha * xq[(X_QD0 + qa + D_TC) * w + lane]) - (
            xq[(X_QD0 + qb + D_XC) * w + lane] + hb * xq[(X_QD0 + qb + D_TC) * w + lane]
        )
        ycp[k * w + lane] = kcp * d + ccp * dd
        pe += 0.5 * kcp * d * d
        wd += ccp * dd * dd * dt
    yt[Y_E_SPRING * w + lane] = pe
    yt[Y_W_DAMPER * w + lane] = wd
    yt[Y_E_KINETIC * w + lane] = 0.0
    yt[Y_W_SHOE * w + lane] = 0.0
    yt[Y_W_EBRAKE * w + lane] = 0.0
    yt[Y_W_SLIDE * w + lane] = 0.0
    yt[Y_W_RESIST * w + lane] = 0.0
    yt[Y_E_GRAVITY * w + lane] = 0.0
    yt[Y_ACCEL_COM * w + lane] = 0.0
    yt[Y_BRAKE_FORCE * w + lane] = 0.0
    yt[Y_RAIL_FORCE * w + lane] = 0.0
    yt[Y_ADHESION_FORCE * w + lane] = 0.0
    yt[Y_ACCEL * w + lane] = 0.0
    yt[Y_STOPPED * w + lane] = 1.0


@njit(cache=True, inline="always")
def _wheelset(
    j: int,
    eta: float,
    w: int,
    lane: int,
    xwk: Arr,
    p: Arr,
    pc: Arr,
    frame: F6,
    wp: F9,
    wk: F4,
    p_bc: float,
    te_axle: float,
    gsin: float,
    gcos: float,
    dt: float,
    inv_dt: float,
    yak: Arr,
) -> tuple[float, float, float, float, float, Sums, bool]:
    """Primary suspension, rail load and :func:`wheelset_step` of the car's axle ``j`` (0..3;
    ``eta`` = ±lb from its bogie centre); writes the wheelset state and the axle outputs.
    Returns the primary forces on the frame (x, z), the applied torques (brake, electric,
    resistance), this wheelset's terms of the energies and sums (see :func:`_car_bogie`), and
    whether it moves."""
    xb, zb, tb, vxb, vzb, vtb = frame
    rw, hb, kpx, cpx, kpz, cpz, mw, jw, res_share = wp
    xd = xwk[(LW_V + j) * w + lane]
    om = xwk[(LW_OM + j) * w + lane]
    # primary suspension (forces on the frame); rigid rail contact z_w = 0
    dpx = (xb + (rw - hb) * tb) - xwk[(LW_X + j) * w + lane]
    ddpx = (vxb + (rw - hb) * vtb) - xd
    fpx = -kpx * dpx - cpx * ddpx
    dpz = zb - eta * tb
    ddpz = vzb - eta * vtb
    fpz = -kpz * dpz - cpz * ddpz
    pe = 0.5 * (kpx * dpx * dpx + kpz * dpz * dpz)
    wd = (cpx * ddpx * ddpx + cpz * ddpz * ddpz) * dt
    n_load = mw * gcos + pc[C_FPZ0 * w + lane] + fpz
    n_pos = n_load if n_load > 0.0 else 0.0
    fe = -fpx - mw * gsin
    vw = abs(om) * rw
    mu0 = adhesion_limit(p, w, lane, xd)
    mu_s = yak[(LY_BRAKE + j) * w + lane]  # parked by _axle_tables
    tb_cap = brake_torque_for_mu(pc, w, lane, p[P_P_ATM * w + lane], mu_s, p_bc)
    tr = res_share * (p[P_DAVIS_A * w + lane] + p[P_DAVIS_B * w + lane] * vw) * rw  # rolling part, at the axle
    decay = yak[(LY_SLIP + j) * w + lane]  # parked by _axle_tables
    xd1, om1, mode1, fr, tba, tea, tra = wheelset_step(
        xd, om, xwk[(LW_MODE + j) * w + lane], fe, n_pos, mu0, decay, tb_cap, te_axle, tr, mw, jw, rw, dt, inv_dt, wk
    )
    # energy: the torques' work on the wheel; the rail contact takes the rest
    xdm = 0.5 * (xd + xd1)
    omm = 0.5 * (om + om1)
    ke = 0.5 * (mw * xd * xd + jw * om * om)
    dke = 0.5 * (mw * (xd1 * xd1 - xd * xd) + jw * (om1 * om1 - om * om))
    w_shoe = tba * omm * dt
    w_eb = tea * omm * dt
    w_res = tra * omm * dt
    w_slide = (fe * xdm - (tba + tea + tra) * omm) * dt - dke
    e_grav = mw * gsin * xdm * dt
    mdv = mw * (xd1 - xd)
    xwk[(LW_V + j) * w + lane] = xd1
    xwk[(LW_OM + j) * w + lane] = om1
    xwk[(LW_MODE + j) * w + lane] = mode1
    xwk[(LW_X + j) * w + lane] += xd1 * dt
    moving = (xd1 != 0.0) | (om1 != 0.0)
    yak[(LY_SPEED + j) * w + lane] = om1 * rw
    yak[(LY_LOAD + j) * w + lane] = n_load
    yak[(LY_SLIP + j) * w + lane] = (xd1 - om1 * rw) / xd1 if abs(xd1) > 1e-3 else 0.0
    yak[(LY_RAIL + j) * w + lane] = fr
    yak[(LY_MU + j) * w + lane] = mu0
    yak[(LY_BRAKE + j) * w + lane] = tba
    yak[(LY_ETORQUE + j) * w + lane] = tea
    yak[(LY_SLIDING + j) * w + lane] = mode1
    sums = (pe, wd, ke, w_shoe, w_eb, w_slide, w_res, e_grav, mdv, (tba + tea) * wk[2], fr, mu0 * n_pos)
    return fpx, fpz, tba, tea, tra, sums, moving


@njit(cache=True, inline="always")
def _bogie(
    i: int,
    w: int,
    lane: int,
    xqk: Arr,
    xwk: Arr,
    p: Arr,
    pc: Arr,
    body: F6,
    cp: F11,
    wp: F9,
    wk: F4,
    bck: Arr,
    te_axle: float,
    gsin: float,
    gcos: float,
    dt: float,
    inv_dt: float,
    yak: Arr,
    ygk: Arr,
) -> tuple[float, float, float, Sums, bool]:
    """Secondary suspension, the two wheelsets and the frame update of bogie ``i`` (0, 1) of a car.

    Returns the secondary forces and moment on the body (x, z, θ), the frame's and wheelsets'
    terms of the energies and sums (as :func:`_wheelset`, the frame's kinetic energy
    included) and whether a wheelset moves."""
    xc, zc, tc, vxc, vzc, vtc = body
    hc, lc, lb, mb, jb, inv_mb, inv_jb, ksx, csx, ksz, csz = cp
    rw, hb, kpx, cpx, kpz, cpz, mw, jw, res_share = wp
    q = 3 * i  # the frame's coordinates in the car's block, its rates at + X_QD0
    hbc = pc[(C_HBC1 + i) * w + lane]  # C_HBC2 = C_HBC1 + 1
    xi = lc if i == 0 else -lc
    xb = xqk[(X_Q0 + D_XB + q) * w + lane]
    zb = xqk[(X_Q0 + D_ZB + q) * w + lane]
    tb = xqk[(X_Q0 + D_TB + q) * w + lane]
    vxb = xqk[(X_QD0 + D_XB + q) * w + lane]
    vzb = xqk[(X_QD0 + D_ZB + q) * w + lane]
    vtb = xqk[(X_QD0 + D_TB + q) * w + lane]
    # secondary suspension (forces on the body, + forward / up)
    dx = (xc + (hbc - hc) * tc) - (xb + (hbc - hb) * tb)
    ddx = (vxc + (hbc - hc) * vtc) - (vxb + (hbc - hb) * vtb)
    fsx = -ksx * dx - csx * ddx
    dz = (zc - xi * tc) - zb
    ddz = (vzc - xi * vtc) - vzb
    fsz = -ksz * dz - csz * ddz
    pe = 0.5 * (ksx * dx * dx + ksz * dz * dz)
    wd = (csx * ddx * ddx + csz * ddz * ddz) * dt
    fxb = -fsx - mb * gsin
    fzb = -fsz
    mtb = -(hbc - hb) * fsx
    p_bc = bck[i * w + lane]
    frame = (xb, zb, tb, vxb, vzb, vtb)
    fpx0, fpz0, tba0, tea0, tra0, s0, mv0 = _wheelset(
        2 * i, lb, w, lane, xwk, p, pc, frame, wp, wk, p_bc, te_axle, gsin, gcos, dt, inv_dt, yak
    )
    fpx1, fpz1, tba1, tea1, tra1, s1, mv1 = _wheelset(
        2 * i + 1, -lb, w, lane, xwk, p, pc, frame, wp, wk, p_bc, te_axle, gsin, gcos, dt, inv_dt, yak
    )
    fxb += fpx0
    fzb += fpz0
    mtb += (rw - hb) * fpx0 - lb * fpz0
    fxb += fpx1
    fzb += fpz1
    mtb += (rw - hb) * fpx1 + lb * fpz1
    t_frame_b = tba0 + tba1
    t_frame_e = tea0 + tea1
    t_frame_r = tra0 + tra1
    # reaction of the brake, motor and rolling-resistance torques on the frame (+T, §1.4)
    mtb += t_frame_b + t_frame_e + t_frame_r
    ygk[(D_XB + q) * w + lane] = fxb
    ygk[(D_ZB + q) * w + lane] = fzb
    ygk[(D_TB + q) * w + lane] = mtb
    ke = 0.5 * (mb * (vxb * vxb + vzb * vzb) + jb * vtb * vtb)
    nvxb = vxb + fxb * inv_mb * dt
    nvzb = vzb + fzb * inv_mb * dt
    nvtb = vtb + mtb * inv_jb * dt
    e_grav = mb * gsin * 0.5 * (vxb + nvxb) * dt
    vtm = 0.5 * (vtb + nvtb) * dt
    xqk[(X_QD0 + D_XB + q) * w + lane] = nvxb
    xqk[(X_QD0 + D_ZB + q) * w + lane] = nvzb
    xqk[(X_QD0 + D_TB + q) * w + lane] = nvtb
    xqk[(X_Q0 + D_XB + q) * w + lane] = xb + nvxb * dt
    xqk[(X_Q0 + D_ZB + q) * w + lane] = zb + nvzb * dt
    xqk[(X_Q0 + D_TB + q) * w + lane] = tb + nvtb * dt
    sums = (
        pe + s0[0] + s1[0],
        wd + s0[1] + s1[1],
        s0[2] + s1[2] + ke,
        s0[3] + s1[3] - t_frame_b * vtm,
        s0[4] + s1[4] - t_frame_e * vtm,
        s0[5] + s1[5],
        s0[6] + s1[6] - t_frame_r * vtm,
        s0[7] + s1[7] + e_grav,
        s0[8] + s1[8] + mb * (nvxb - vxb),
        s0[9] + s1[9],
        s0[10] + s1[10],
        s0[11] + s1[11],
    )
    return fsx, fsz, (hbc - hc) * fsx - xi * fsz, sums, mv0 | mv1


@njit(cache=True, inline="always")
def _car_bogie(
    k: int,
    i: int,
    w: int,
    lane: int,
    xqk: Arr,
    xwk: Arr,
    xak: Arr,
    p: Arr,
    pc: Arr,
    bck: Arr,
    ycp: Arr,
    dt: float,
    inv_dt: float,
    yt: Arr,
    yak: Arr,
    ygk: Arr,
) -> None:
    """Bogie ``i`` of car ``k`` of ``lane`` (:func:`_bogie`): adds its forces on the body to the
    car's generalized forces in ``ygk`` (bogie 0 starts them with the couplers, aerodynamic
    drag and gravity) and its terms to the train's energies and sums parked in ``yt``.

    The arrays are the car's blocks (sliced by :func:`step_body`): ``xqk`` its coordinates
    (rates at ``X_QD0``), ``xwk``/``yak`` its four axles, ``ygk`` its generalized forces,
    ``xak`` its e-brake force, ``pc`` its parameters, ``bck`` its bogies' BC pressures;
    ``ycp`` the couplers.  One loop over the lanes per bogie: fewer live values than a whole
    car (LLVM spills less)."""
    gsin = p[P_G_SIN * w + lane]
    gcos = p[P_G_COS * w + lane]
    hc = pc[C_HC * w + lane]
    cp = (
        hc,
        pc[C_LC * w + lane],
        pc[C_LB * w + lane],
        pc[C_MB * w + lane],
        pc[C_JB * w + lane],
        pc[C_INV_MB * w + lane],
        pc[C_INV_JB * w + lane],
        pc[C_KSX * w + lane],
        pc[C_CSX * w + lane],
        pc[C_KSZ * w + lane],
        pc[C_CSZ * w + lane],
    )
    wp = (
        pc[C_RW * w + lane],
        pc[C_HB * w + lane],
        pc[C_KPX * w + lane],
        pc[C_CPX * w + lane],
        pc[C_KPZ * w + lane],
        pc[C_CPZ * w + lane],
        pc[C_MW * w + lane],
        pc[C_JW * w + lane],
        pc[C_RES_SHARE * w + lane],
    )
    wk = (pc[C_INV_MW * w + lane], pc[C_INV_JW * w + lane], pc[C_INV_RW * w + lane], pc[C_INV_ROLL * w + lane])
    te_axle = xak[lane] * pc[C_E_RAIL_PER_REP * w + lane] * 0.25 * pc[C_REBR * w + lane]
    vxc = xqk[(X_QD0 + D_XC) * w + lane]
    body = (
        xqk[(X_Q0 + D_XC) * w + lane],
        xqk[(X_Q0 + D_ZC) * w + lane],
        xqk[(X_Q0 + D_TC) * w + lane],
        vxc,
        xqk[(X_QD0 + D_ZC) * w + lane],
        xqk[(X_QD0 + D_TC) * w + lane],
    )
    fsx, fsz, mts, sb, mv = _bogie(
        i, w, lane, xqk, xwk, p, pc, body, cp, wp, wk, bck, te_axle, gsin, gcos, dt, inv_dt, yak, ygk
    )
    # coupler forces: front (car k-1 to k) and rear; the indices stay inside ycp for the end cars
    cp_front = ycp[max(k - 1, 0) * w + lane]  # loaded unconditionally: the loop over the lanes has no branchy loads
    cp_rear = ycp[min(k, N_CARS - 2) * w + lane]
    x_front = cp_front if k > 0 else 0.0
    x_rear = -cp_rear if k < N_CARS - 1 else 0.0
    f_aero = pc[C_AERO_SHARE * w + lane] * p[P_DAVIS_C * w + lane] * vxc * abs(vxc)  # on the body, + rearward
    fxc0 = x_front + x_rear - pc[C_MC * w + lane] * gsin - f_aero
    mtc0 = (pc[C_HCP * w + lane] - hc) * (x_front + x_rear)
    fxc = ygk[D_XC * w + lane]
    fzc = ygk[D_ZC * w + lane]
    mtc = ygk[D_TC * w + lane]
    ygk[D_XC * w + lane] = (fxc0 if i == 0 else fxc) + fsx
    ygk[D_ZC * w + lane] = (0.0 if i == 0 else fzc) + fsz
    ygk[D_TC * w + lane] = (mtc0 if i == 0 else mtc) + mts
    stopped = yt[Y_STOPPED * w + lane]
    yt[Y_STOPPED * w + lane] = 0.0 if mv else stopped
    yt[Y_E_SPRING * w + lane] += sb[0]
    yt[Y_W_DAMPER * w + lane] += sb[1]
    yt[Y_E_KINETIC * w + lane] += sb[2]
    yt[Y_W_SHOE * w + lane] += sb[3]
    yt[Y_W_EBRAKE * w + lane] += sb[4]
    yt[Y_W_SLIDE * w + lane] += sb[5]
    yt[Y_W_RESIST * w + lane] += sb[6]
    yt[Y_E_GRAVITY * w + lane] += sb[7]
    yt[Y_ACCEL_COM * w + lane] += sb[8]
    yt[Y_BRAKE_FORCE * w + lane] += sb[9]
    yt[Y_RAIL_FORCE * w + lane] += sb[10]
    yt[Y_ADHESION_FORCE * w + lane] += sb[11]


@njit(cache=True, inline="always")
def _car_body(
    k: int, w: int, lane: int, xqk: Arr, p: Arr, pc: Arr, dt: float, inv_dt: float, yt: Arr, yck: Arr, ygk: Arr
) -> None:
    """The body update of car ``k`` of ``lane`` from its generalized forces (summed by
    :func:`_car_bogie`); its terms of the train's energies and sums; its car outputs."""
    gsin = p[P_G_SIN * w + lane]
    gcos = p[P_G_COS * w + lane]
    mc = pc[C_MC * w + lane]
    jc = pc[C_JC * w + lane]
    xc = xqk[(X_Q0 + D_XC) * w + lane]
    zc = xqk[(X_Q0 + D_ZC) * w + lane]
    tc = xqk[(X_Q0 + D_TC) * w + lane]
    vxc = xqk[(X_QD0 + D_XC) * w + lane]
    vzc = xqk[(X_QD0 + D_ZC) * w + lane]
    vtc = xqk[(X_QD0 + D_TC) * w + lane]
    fxc = ygk[D_XC * w + lane]
    fzc = ygk[D_ZC * w + lane]  # the secondary vertical forces on the body: its support
    mtc = ygk[D_TC * w + lane]
    f_aero = pc[C_AERO_SHARE * w + lane] * p[P_DAVIS_C * w + lane] * vxc * abs(vxc)
    ke = 0.5 * (mc * (vxc * vxc + vzc * vzc) + jc * vtc * vtc)
    nvxc = vxc + fxc * pc[C_INV_MC * w + lane] * dt
    nvzc = vzc + fzc * pc[C_INV_MC * w + lane] * dt
    nvtc = vtc + mtc * pc[C_INV_JC * w + lane] * dt
    vxm = 0.5 * (vxc + nvxc) * dt
    xqk[(X_QD0 + D_XC) * w + lane] = nvxc
    xqk[(X_QD0 + D_ZC) * w + lane] = nvzc
    xqk[(X_QD0 + D_TC) * w + lane] = nvtc
    xqk[(X_Q0 + D_XC) * w + lane] = xc + nvxc * dt
    xqk[(X_Q0 + D_ZC) * w + lane] = zc + nvzc * dt
    xqk[(X_Q0 + D_TC) * w + lane] = tc + nvtc * dt
    yck[LC_AIR * w + lane] = p[P_P_ATM * w + lane] + (mc * gcos + fzc) / pc[C_AS_AREA * w + lane]
    yck[LC_MASS * w + lane] = pc[C_MCAR * w + lane]
    accel = yt[Y_ACCEL * w + lane]
    yt[Y_ACCEL * w + lane] = (nvxc - vxc) * inv_dt if k == 0 else accel
    yt[Y_E_KINETIC * w + lane] += ke
    yt[Y_W_RESIST * w + lane] += f_aero * vxm
    yt[Y_E_GRAVITY * w + lane] += mc * gsin * vxm
    yt[Y_ACCEL_COM * w + lane] += mc * (nvxc - vxc)


@njit(cache=True, inline="always")
def _snapshot(yt: Arr, ys: int, xa: Arr, xs: int, w: int, lane: int) -> None:
    """Accumulator ``xs`` on entry into output ``ys``, which held this step's increment; then add it."""
    inc = yt[ys * w + lane]
    yt[ys * w + lane] = xa[xs * w + lane]
    xa[xs * w + lane] += inc


@njit(cache=True, inline="always")
def _finish(xq: Arr, xa: Arr, p: Arr, dt: float, w: int, lane: int, yt: Arr) -> None:
    """The energy snapshot on entry into yt (the step's increments parked there go into xa), time, lead car."""
    _snapshot(yt, Y_W_SHOE, xa, LA_W_SHOE, w, lane)
    _snapshot(yt, Y_W_EBRAKE, xa, LA_W_EBRAKE, w, lane)
    _snapshot(yt, Y_W_SLIDE, xa, LA_W_SLIDE, w, lane)
    _snapshot(yt, Y_W_DAMPER, xa, LA_W_DAMPER, w, lane)
    _snapshot(yt, Y_W_RESIST, xa, LA_W_RESIST, w, lane)
    _snapshot(yt, Y_E_GRAVITY, xa, LA_E_GRAVITY, w, lane)
    xa[LA_TIME * w + lane] += dt
    yt[Y_SPEED * w + lane] = xq[(X_QD0 + D_XC) * w + lane]
    yt[Y_DISTANCE * w + lane] = xq[(X_Q0 + D_XC) * w + lane]
    yt[Y_TIME * w + lane] = xa[LA_TIME * w + lane]
    yt[Y_ACCEL_COM * w + lane] = yt[Y_ACCEL_COM * w + lane] / (p[P_M_TOTAL * w + lane] * dt)


@njit(cache=True, inline="always")
def step_body(
    xq: Arr,
    xw: Arr,
    xa: Arr,
    ring: Arr,
    ring_stride: int,
    p: Arr,
    bc: Arr,
    ebrake_cmd_n: Arr,
    dt: float,
    w: int,
    yt: Arr,
    ya: Arr,
    yc: Arr,
    ycp: Arr,
    yg: Arr,
) -> None:
    """One step of ``w`` trains in lane addressing (the blocks above; ``p`` slot j of lane l at
    ``p[j*w + l]``, BC pressures ``bc[b*w + l]``, e-brake demands ``ebrake_cmd_n[k*w + l]``).

    The train's energies and sums accumulate in their outputs in ``yt`` (the works as this
    step's increments, turned into the snapshot on entry by :func:`_finish`).  The per-lane
    work that does not vectorise (dead-time rings, μ_s(v) table, exp) runs first, in loops
    of its own; the loops over the lanes per bogie and car body are straight-line code on
    the car's blocks, sliced outside them, at constant offsets."""
    inv_dt = 1.0 / dt
    for lane in range(w):
        _ebrake_actuators(xa, ring, ring_stride, xw, p, ebrake_cmd_n, dt, w, lane, yc)
    _axle_tables(xw, p, w, ya)
    for lane in range(w):
        _couplers(xq, p, dt, w, lane, yt, ycp)
    for k in range(N_CARS):
        xqk = xq[DOF_PER_CAR * k * w : (X_QD0 + DOF_PER_CAR * (k + 1)) * w]
        xwk = xw[4 * k * w : (LW_MODE + 4 * k + 4) * w]
        yak = ya[4 * k * w : (LY_SLIDING + 4 * k + 4) * w]
        ygk = yg[DOF_PER_CAR * k * w : DOF_PER_CAR * (k + 1) * w]
        yck = yc[k * w : (LC_MASS + k + 1) * w]
        xak = xa[(LA_EF0 + k) * w : (LA_EF0 + k + 1) * w]
        pc = p[(P_CAR0 + k * P_CAR_STRIDE) * w : (P_CAR0 + (k + 1) * P_CAR_STRIDE) * w]
        bck = bc[2 * k * w : (2 * k + 2) * w]
        for lane in range(w):
            _car_bogie(k, 0, w, lane, xqk, xwk, xak, p, pc, bck, ycp, dt, inv_dt, yt, yak, ygk)
        for lane in range(w):
            _car_bogie(k, 1, w, lane, xqk, xwk, xak, p, pc, bck, ycp, dt, inv_dt, yt, yak, ygk)
        for lane in range(w):
            _car_body(k, w, lane, xqk, p, pc, dt, inv_dt, yt, yck, ygk)
    for lane in range(w):
        _finish(xq, xa, p, dt, w, lane, yt)


@njit(cache=True, _nrt=False, error_model="numpy")  # no reference counting: allocates nothing
def train_step(x: Arr, p: Arr, bc_pressure_pa: Arr, ebrake_cmd_n: Arr, dt_s: float, y: Arr) -> None:
    """Advance the train state ``x`` in place by ``dt_s`` and fill the outputs ``y``.

    ``bc_pressure_pa[6]``: brake-cylinder pressure per bogie (Pa abs); ``ebrake_cmd_n[3]``:
    electric brake force demand per car at the rail (N, ignored for trailers).  The one-lane
    case of :func:`step_body` (no fast-math flags: :mod:`hilbench.physics.train_lanes` computes
    each of its lanes bit for bit as this).
    """
    step_body(
        x[X_Q0:X_WX0], x[X_WX0:X_EF0], x[X_EF0:X_RING0], x[X_RING0:], int(p[P_RING_CAP]), p, bc_pressure_pa,
        ebrake_cmd_n, dt_s, 1, y[:Y_AXLE_SPEED0], y[Y_AXLE_SPEED0:Y_EBRAKE_ACHIEVED0],
        y[Y_EBRAKE_ACHIEVED0:Y_COUPLER_FORCE0], y[Y_COUPLER_FORCE0:Y_GEN_FORCE0], y[Y_GEN_FORCE0:N_Y],
    )  # fmt: skip


# re-exports below the kernels (train_pack imports this module's layout)
from hilbench.physics.train_pack import car_mass_kg as car_mass_kg  # noqa: E402
from hilbench.physics.train_pack import pack_train as pack_train  # noqa: E402
from hilbench.physics.train_pack import (  # noqa: E402
    static_air_spring_pressure_pa as static_air_spring_pressure_pa,
)
from hilbench.physics.train_pack import train_initial_state as train_initial_state  # noqa: E402
