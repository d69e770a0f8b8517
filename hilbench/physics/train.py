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

from hilbench.jit import FAST, NOALIAS, njit
from hilbench.physics.train_forces import adhesion_limit, brake_torque_capacity, ebrake_available
from hilbench.physics.train_layout import *  # noqa: F403  (the index constants are public API)
from hilbench.physics.wheelset import wheelset_step

Arr = npt.NDArray[np.float64]


@njit(cache=True, inline="always")
def _ebrake_actuators(x: Arr, p: Arr, ebrake_cmd_n: Arr, dt: float, y: Arr) -> None:
    """F_ebr = e^(−τ_d s)/(T_e s + 1)·F_cmd, capped by F_avail(v) (§1.6); exact ZOH discretisation."""
    cap = int(p[P_RING_CAP])
    pos = int(x[X_RING_POS])
    for k in range(N_CARS):
        c = P_CAR0 + k * P_CAR_STRIDE
        if p[c + C_MOTORED] == 0.0:
            x[X_EF0 + k] = 0.0
            y[Y_EBRAKE_ACHIEVED0 + k] = 0.0
            y[Y_EBRAKE_AVAILABLE0 + k] = 0.0
            continue
        v = 0.0
        for a in range(4 * k, 4 * k + 4):
            v += x[X_WOM0 + a]
        v = max(v * p[c + C_RW] * 0.25, 0.0)
        avail = ebrake_available(p, c, v)
        ring = X_RING0 + k * cap
        x[ring + pos] = max(ebrake_cmd_n[k], 0.0)
        if dt == p[P_STEP_NOM]:  # the nominal step: discretisation packed (no division, no exp)
            nd = int(p[c + C_E_ND_NOM])
            alpha = p[c + C_E_ALPHA_NOM]
        else:
            nd = int(p[c + C_E_DEAD] / dt + 0.5)
            if nd > cap - 1:
                nd = cap - 1
            alpha = 1.0 - math.exp(-dt / p[c + C_E_LAG])
        i_old = pos - nd
        target = min(x[ring + (i_old + cap if i_old < 0 else i_old)], avail)  # (pos - nd) mod cap, 0 <= nd < cap
        f = x[X_EF0 + k]
        f += alpha * (target - f)
        f = min(max(f, 0.0), avail)
        x[X_EF0 + k] = f
        y[Y_EBRAKE_ACHIEVED0 + k] = f
        y[Y_EBRAKE_AVAILABLE0 + k] = avail
    x[X_RING_POS] = pos + 1 if pos + 1 < cap else 0


@njit(cache=True, inline="always")
def _couplers(x: Arr, p: Arr, dt: float, y: Arr) -> tuple[float, float]:
    """Coupler forces F_cp = k·Δ + c·Δ̇ (tension > 0, §1.2); returns (elastic energy, damper power·dt)."""
    pe = 0.0
    wd = 0.0
    for k in range(N_CARS - 1):
        ca = P_CAR0 + k * P_CAR_STRIDE
        cb = ca + P_CAR_STRIDE
        qa = DOF_PER_CAR * k
        qb = qa + DOF_PER_CAR
        ha = p[ca + C_HCP] - p[ca + C_HC]
        hb = p[cb + C_HCP] - p[cb + C_HC]
        d = (x[X_Q0 + qa + D_XC] + ha * x[X_Q0 + qa + D_TC]) - (x[X_Q0 + qb + D_XC] + hb * x[X_Q0 + qb + D_TC])
        dd = (x[X_QD0 + qa + D_XC] + ha * x[X_QD0 + qa + D_TC]) - (x[X_QD0 + qb + D_XC] + hb * x[X_QD0 + qb + D_TC])
        y[Y_COUPLER_FORCE0 + k] = p[P_K_CP] * d + p[P_C_CP] * dd
        pe += 0.5 * p[P_K_CP] * d * d
        wd += p[P_C_CP] * dd * dd * dt
    return pe, wd


@njit(cache=True, _nrt=False, error_model="numpy", fastmath=FAST, **NOALIAS)  # allocates nothing
def train_step(x: Arr, p: Arr, bc_pressure_pa: Arr, ebrake_cmd_n: Arr, dt_s: float, y: Arr) -> None:
    """Advance the train state ``x`` in place by ``dt_s`` and fill the outputs ``y``.

    ``bc_pressure_pa[6]``: brake-cylinder pressure per bogie (Pa abs); ``ebrake_cmd_n[3]``:
    electric brake force demand per car at the rail (N, ignored for trailers).
    """
    _advance(x, p, bc_pressure_pa, ebrake_cmd_n, dt_s, y, True)


@njit(cache=True, _nrt=False, error_model="numpy", fastmath=FAST, **NOALIAS)
def train_partial(x: Arr, p: Arr, bc_pressure_pa: Arr, ebrake_cmd_n: Arr, dt_s: float, y: Arr) -> None:
    """:func:`train_step` filling only the outputs a step between two reads of ``y`` needs
    (``Y_TIME``, ``Y_DISTANCE``, ``Y_STOPPED``, the coupler forces, the e-brake
    achieved/available): the state ``x`` is bit for bit :func:`train_step`'s (the energy
    integrals included), the other outputs keep their last values.  The closed loop reads ``y``
    once per controller cycle and takes the other steps with this
    (:func:`hilbench.sim.closed_loop.mechanics_step`)."""
    _advance(x, p, bc_pressure_pa, ebrake_cmd_n, dt_s, y, False)


@njit(cache=True, inline="always")
def _advance(x: Arr, p: Arr, bc_pressure_pa: Arr, ebrake_cmd_n: Arr, dt_s: float, y: Arr, full: bool) -> None:
    """The step; ``full`` is a constant of each caller, so each compiles without the other's branches."""
    dt = dt_s
    gsin = p[P_G_SIN]
    gcos = p[P_G_COS]
    _ebrake_actuators(x, p, ebrake_cmd_n, dt, y)
    pe, w_damp = _couplers(x, p, dt, y)
    # the step's work integrals are sums of power terms (midpoint velocities), each sum times dt
    # once at the end: damper power, shoe/e-brake/resistance torque power, slide power, m·v on
    # the gradient; the wheelsets' kinetic energy change is summed as m·Δv·v_mid
    p_damp = 0.0
    ke = 0.0
    pw_shoe = 0.0
    pw_eb = 0.0
    pw_slide = 0.0
    pw_res = 0.0
    mv_grav = 0.0  # Σ m·v_mid: × g·sin θ·dt, the potential energy gained
    dke = 0.0  # the wheelsets' kinetic energy change
    sum_mdv = 0.0
    f_brake = 0.0
    f_rail = 0.0
    f_adh = 0.0
    stopped = 1.0
    lead_accel = 0.0
    for k in range(N_CARS):
        c = P_CAR0 + k * P_CAR_STRIDE
        q = X_Q0 + DOF_PER_CAR * k
        v = X_QD0 + DOF_PER_CAR * k
        g = Y_GEN_FORCE0 + DOF_PER_CAR * k
        mc = p[c + C_MC]
        jc = p[c + C_JC]
        hc = p[c + C_HC]
        mb = p[c + C_MB]
        jb = p[c + C_JB]
        hb = p[c + C_HB]
        mw = p[c + C_MW]
        jw = p[c + C_JW]
        rw = p[c + C_RW]
        lc = p[c + C_LC]
        lb = p[c + C_LB]
        kpx = p[c + C_KPX]
        cpx = p[c + C_CPX]
        kpz = p[c + C_KPZ]
        cpz = p[c + C_CPZ]
        ksx = p[c + C_KSX]
        csx = p[c + C_CSX]
        ksz = p[c + C_KSZ]
        csz = p[c + C_CSZ]
        inv_mc = p[c + C_INV_MC]
        inv_jc = p[c + C_INV_JC]
        inv_mb = p[c + C_INV_MB]
        inv_jb = p[c + C_INV_JB]
        wk = (p[c + C_INV_MW], p[c + C_INV_JW], p[c + C_INV_RW], p[c + C_INV_ROLL])
        te_axle = x[X_EF0 + k] * p[c + C_E_RAIL_PER_REP] * 0.25 * p[c + C_REBR]
        res_share = p[c + C_RES_SHARE]
        xc = x[q + D_XC]
        zc = x[q + D_ZC]
        tc = x[q + D_TC]
        vxc = x[v + D_XC]
        vzc = x[v + D_ZC]
        vtc = x[v + D_TC]
        x_front = y[Y_COUPLER_FORCE0 + k - 1] if k > 0 else 0.0
        x_rear = -y[Y_COUPLER_FORCE0 + k] if k < N_CARS - 1 else 0.0
        f_aero = p[c + C_AERO_SHARE] * p[P_DAVIS_C] * vxc * abs(vxc)  # on the body, + rearward
        fxc = x_front + x_rear - mc * gsin - f_aero
        fzc = 0.0
        mtc = (p[c + C_HCP] - hc) * (x_front + x_rear)
        support = 0.0
        for i in range(2):
            ob = 3 * i
            hbc = p[c + C_HBC1] if i == 0 else p[c + C_HBC2]
            xi = lc if i == 0 else -lc
            xb = x[q + D_XB + ob]
            zb = x[q + D_ZB + ob]
            tb = x[q + D_TB + ob]
            vxb = x[v + D_XB + ob]
            vzb = x[v + D_ZB + ob]
            vtb = x[v + D_TB + ob]
            # secondary suspension (forces on the body, + forward / up)
            dx = (xc + (hbc - hc) * tc) - (xb + (hbc - hb) * tb)
            ddx = (vxc + (hbc - hc) * vtc) - (vxb + (hbc - hb) * vtb)
            fsx = -ksx * dx - csx * ddx
            dz = (zc - xi * tc) - zb
            ddz = (vzc - xi * vtc) - vzb
            fsz = -ksz * dz - csz * ddz
            if full:
                pe += 0.5 * (ksx * dx * dx + ksz * dz * dz)
            p_damp += csx * ddx * ddx + csz * ddz * ddz
            fxc += fsx
            fzc += fsz
            mtc += (hbc - hc) * fsx - xi * fsz
            support += fsz
            fxb = -fsx - mb * gsin
            fzb = -fsz
            mtb = -(hbc - hb) * fsx
            t_frame_b = 0.0
            t_frame_e = 0.0
            t_frame_r = 0.0
            p_bc = bc_pressure_pa[2 * k + i]
            for jj in range(2):
                a = 4 * k + 2 * i + jj
                eta = lb if jj == 0 else -lb
                xd = x[X_WV0 + a]
                om = x[X_WOM0 + a]
                # primary suspension (forces on the frame); rigid rail contact z_w = 0
                dpx = (xb + (rw - hb) * tb) - x[X_WX0 + a]
                ddpx = (vxb + (rw - hb) * vtb) - xd
                fpx = -kpx * dpx - cpx * ddpx
                dpz = zb - eta * tb
                ddpz = vzb - eta * vtb
                fpz = -kpz * dpz - cpz * ddpz
                if full:
                    pe += 0.5 * (kpx * dpx * dpx + kpz * dpz * dpz)
                p_damp += cpx * ddpx * ddpx + cpz * ddpz * ddpz
                fxb += fpx
                fzb += fpz
                mtb += (rw - hb) * fpx - eta * fpz
                n_load = mw * gcos + p[c + C_FPZ0] + fpz
                n_pos = n_load if n_load > 0.0 else 0.0
                fe = -fpx - mw * gsin
                vw = abs(om) * rw
                mu0 = adhesion_limit(p, xd)
                tb_cap = brake_torque_capacity(p, c, p_bc, vw)
                tr = res_share * (p[P_DAVIS_A] + p[P_DAVIS_B] * vw) * rw  # rolling part, at the axle
                xd1, om1, mode1, fr, tba, tea, tra = wheelset_step(
                    p, xd, om, x[X_WMODE0 + a], fe, n_pos, mu0, tb_cap, te_axle, tr, mw, jw, rw, dt, wk
                )
                # energy: the torques' work on the wheel; the rail contact takes the rest
                xdm = 0.5 * (xd + xd1)
                omm = 0.5 * (om + om1)
                pw_b = tba * omm
                pw_e = tea * omm
                pw_r = tra * omm
                pw_shoe += pw_b
                pw_eb += pw_e
                pw_res += pw_r
                pw_slide += fe * xdm - (pw_b + pw_e + pw_r)
                dke += mw * (xd1 - xd) * xdm + jw * (om1 - om) * omm
                mv_grav += mw * xdm
                t_frame_b += tba
                t_frame_e += tea
                t_frame_r += tra
                x[X_WV0 + a] = xd1
                x[X_WOM0 + a] = om1
                x[X_WMODE0 + a] = mode1
                x[X_WX0 + a] += xd1 * dt
                if xd1 != 0.0 or om1 != 0.0:
                    stopped = 0.0
                if full:
                    ke += 0.5 * (mw * xd * xd + jw * om * om)
                    sum_mdv += mw * (xd1 - xd)
                    f_brake += (tba + tea) / rw
                    f_rail += fr
                    f_adh += mu0 * n_pos
                    y[Y_AXLE_SPEED0 + a] = om1 * rw
                    y[Y_AXLE_LOAD0 + a] = n_load
                    y[Y_SLIP0 + a] = (xd1 - om1 * rw) / xd1 if abs(xd1) > 1e-3 else 0.0
                    y[Y_RAIL_FORCE0 + a] = fr
                    y[Y_MU_LIMIT0 + a] = mu0
                    y[Y_BRAKE_TORQUE0 + a] = tba
                    y[Y_ETORQUE0 + a] = tea
                    y[Y_SLIDING0 + a] = mode1
            # reaction of the brake, motor and rolling-resistance torques on the frame (+T, §1.4)
            mtb += t_frame_b + t_frame_e + t_frame_r
            if full:
                y[g + D_XB + ob] = fxb
                y[g + D_ZB + ob] = fzb
                y[g + D_TB + ob] = mtb
                ke += 0.5 * (mb * (vxb * vxb + vzb * vzb) + jb * vtb * vtb)
            nvxb = vxb + fxb * inv_mb * dt
            nvzb = vzb + fzb * inv_mb * dt
            nvtb = vtb + mtb * inv_jb * dt
            mv_grav += mb * 0.5 * (vxb + nvxb)
            vtm = 0.5 * (vtb + nvtb)
            pw_shoe -= t_frame_b * vtm
            pw_eb -= t_frame_e * vtm
            pw_res -= t_frame_r * vtm
            if full:
                sum_mdv += mb * (nvxb - vxb)
            x[v + D_XB + ob] = nvxb
            x[v + D_ZB + ob] = nvzb
            x[v + D_TB + ob] = nvtb
            x[q + D_XB + ob] = xb + nvxb * dt
            x[q + D_ZB + ob] = zb + nvzb * dt
            x[q + D_TB + ob] = tb + nvtb * dt
        if full:
            y[g + D_XC] = fxc
            y[g + D_ZC] = fzc
            y[g + D_TC] = mtc
            ke += 0.5 * (mc * (vxc * vxc + vzc * vzc) + jc * vtc * vtc)
        nvxc = vxc + fxc * inv_mc * dt
        nvzc = vzc + fzc * inv_mc * dt
        nvtc = vtc + mtc * inv_jc * dt
        vxm = 0.5 * (vxc + nvxc)
        mv_grav += mc * vxm
        pw_res += f_aero * vxm
        if full:
            sum_mdv += mc * (nvxc - vxc)
            if k == 0:
                lead_accel = (nvxc - vxc) / dt
        x[v + D_XC] = nvxc
        x[v + D_ZC] = nvzc
        x[v + D_TC] = nvtc
        x[q + D_XC] = xc + nvxc * dt
        x[q + D_ZC] = zc + nvzc * dt
        x[q + D_TC] = tc + nvtc * dt
        if full:
            y[Y_AIR_SPRING_P0 + k] = p[P_P_ATM] + (mc * gcos + support) / p[c + C_AS_AREA]
            y[Y_CAR_MASS0 + k] = p[c + C_MCAR]
    if full:  # energy snapshot on entry (before this step's increments), then accumulate
        y[Y_E_KINETIC] = ke
        y[Y_E_SPRING] = pe
        y[Y_W_SHOE] = x[X_W_SHOE]
        y[Y_W_EBRAKE] = x[X_W_EBRAKE]
        y[Y_W_SLIDE] = x[X_W_SLIDE]
        y[Y_W_DAMPER] = x[X_W_DAMPER]
        y[Y_W_RESIST] = x[X_W_RESIST]
        y[Y_E_GRAVITY] = x[X_E_GRAVITY]
    x[X_W_SHOE] += pw_shoe * dt
    x[X_W_EBRAKE] += pw_eb * dt
    x[X_W_SLIDE] += pw_slide * dt - dke
    x[X_W_DAMPER] += w_damp + p_damp * dt
    x[X_W_RESIST] += pw_res * dt
    x[X_E_GRAVITY] += gsin * mv_grav * dt
    x[X_TIME] += dt
    y[Y_DISTANCE] = x[X_Q0 + D_XC]
    y[Y_TIME] = x[X_TIME]
    y[Y_STOPPED] = stopped
    if full:
        y[Y_SPEED] = x[X_QD0 + D_XC]
        y[Y_ACCEL] = lead_accel
        y[Y_ACCEL_COM] = sum_mdv / (p[P_M_TOTAL] * dt)
        y[Y_BRAKE_FORCE] = f_brake
        y[Y_RAIL_FORCE] = f_rail
        y[Y_ADHESION_FORCE] = f_adh


# re-exports below the kernels (train_pack imports this module's layout)
from hilbench.physics.train_pack import car_mass_kg as car_mass_kg  # noqa: E402
from hilbench.physics.train_pack import pack_train as pack_train  # noqa: E402
from hilbench.physics.train_pack import (  # noqa: E402
    static_air_spring_pressure_pa as static_air_spring_pressure_pa,
)
from hilbench.physics.train_pack import train_initial_state as train_initial_state  # noqa: E402
