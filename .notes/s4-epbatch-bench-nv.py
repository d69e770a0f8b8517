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
batched = hasattr(pn, "ep_advance_batch")
if batched:
    @njit
    def loopb(X, P, n, dt):
        nv = X.shape[1]
        ic = np.zeros((6, nv)); ec = np.zeros((6, nv))
        k = pn.ep_consts_batch(P, dt)
        for s in range(n):
            t = s*dt
            for i in range(6):
                ph = (t + 0.27*i) % 1.6
                a = 1.0 if ph < 0.4 else 0.0
                b = 1.0 if 1.2 < ph < 1.3 else 0.0
                for v in range(nv):
                    ic[i, v] = a; ec[i, v] = b
            pn.ep_advance_batch(X, P, 6, ic, ec, dt, k)
n = 5000
x = pn.ep_initial_state(p, 6); loop1(x, p, 10, 1e-3)
best = 1e9
for r in range(3):
    x = pn.ep_initial_state(p, 6); t0 = time.perf_counter(); loop1(x, p, n, 1e-3); best = min(best, time.perf_counter()-t0)
print("nv=1 ep_advance us/step", best/n*1e6)
if batched:
    for nv in (1, 64):
        X = np.ascontiguousarray(np.repeat(pn.ep_initial_state(p, 6)[:, None], nv, axis=1))
        P = np.ascontiguousarray(np.repeat(p[:, None], nv, axis=1))
        loopb(X.copy(), P, 10, 1e-3)
        best = 1e9
        for r in range(3):
            X2 = X.copy(); t0 = time.perf_counter(); loopb(X2, P, n, 1e-3); best = min(best, time.perf_counter()-t0)
        print(f"nv={nv} batch us/variant-step", best/n/nv*1e6)
    asm = "\n".join(pn.ep_advance_batch.inspect_asm().values())
    print("ymm pd ops", len(re.findall(r"v\w+pd\s+[^\n]*ymm", asm)), "vsqrtpd ymm", len(re.findall(r"vsqrtpd\s+[^\n]*ymm", asm)))
