import numpy as np, time, re, sys
from hilbench.config.loader import load_section
from hilbench.paths import DEFAULT_CONFIG
from hilbench.physics import pneumatics as pn
from hilbench.physics.pneumatic_params import EpBrakeParams
from hilbench.jit import njit
prm = load_section(EpBrakeParams, DEFAULT_CONFIG, 'ep_brake')
p = pn.pack_ep(prm, 6, 2)
@njit
def loop1(x, p, n, dt):
    ic = np.zeros(6); ec = np.zeros(6)
    k = pn.ep_step_consts(p, dt)
    for s in range(n):
        t = s*dt
        for i in range(6):
            ph = (t + 0.27*i) % 1.6
            ic[i] = 1.0 if ph < 0.4 else 0.0
            ec[i] = 1.0 if 1.2 < ph < 1.3 else 0.0
        pn.ep_advance(x, p, 6, ic, ec, dt, k)
@njit
def loopb(X, P, nblk, n, dt):
    W = pn.LANES
    ic = np.zeros(6*nblk*W); ec = np.zeros(6*nblk*W)
    k = pn.ep_consts_lanes(P, nblk, dt)
    for s in range(n):
        t = s*dt
        for i in range(6):
            ph = (t + 0.27*i) % 1.6
            a = 1.0 if ph < 0.4 else 0.0
            b = 1.0 if 1.2 < ph < 1.3 else 0.0
            for q in range(nblk):
                for l in range(W):
                    ic[(q*6+i)*W+l] = a; ec[(q*6+i)*W+l] = b
        pn.ep_advance_lanes(X, P, 6, ic, ec, dt, k, nblk)
n = 5000
x = pn.ep_initial_state(p, 6); loop1(x, p, 10, 1e-3)
best = 1e9
for r in range(3):
    x = pn.ep_initial_state(p, 6); t0 = time.perf_counter(); loop1(x, p, n, 1e-3); best = min(best, time.perf_counter()-t0)
print("nv=1 ep_advance us/step", best/n*1e6)
x1 = x.copy()
for nv in (64,):
    X = pn.to_lanes(np.repeat(pn.ep_initial_state(p, 6)[:, None], nv, axis=1))
    P = pn.to_lanes(np.repeat(p[:, None], nv, axis=1))
    nb = pn.lane_blocks(nv)
    loopb(X.copy(), P, nb, 10, 1e-3)
    best = 1e9
    for r in range(3):
        X2 = X.copy(); t0 = time.perf_counter(); loopb(X2, P, nb, n, 1e-3); best = min(best, time.perf_counter()-t0)
    print(f"nv={nv} batch us/variant-step", best/n/nv*1e6)
    Xb = pn.from_lanes(X2, x.shape[0], nv)
    print("equal to single:", np.array_equal(Xb[:, 5], x1), np.abs(Xb[:, 5]-x1).max())
asm = "\n".join(pn.ep_advance_lanes.inspect_asm().values())
print("ymm pd ops", len(re.findall(r"v\w+pd\s+[^\n]*ymm", asm)), "vsqrtpd ymm", len(re.findall(r"vsqrtpd\s+[^\n]*ymm", asm)))
