import llvmlite.binding as llvm
llvm.set_option("", "-pass-remarks-missed=loop-vectorize|slp-vectorizer")
llvm.set_option("", "-pass-remarks=loop-vectorize|loop-unroll")
import sys
import numpy as np
from numba import njit
from hilbench.physics.noalias import NOALIAS
from hilbench.physics import pneumatics as pn
from hilbench.physics.pneumatics_substep import valve_update, unit_substep, _ix, K_H, K_A_IN
from hilbench.physics.orifice import iso6358_flow
W = 16
O = dict(_nrt=False, error_model="numpy", fastmath={"arcp", "contract"}, **NOALIAS)
@njit(**O)
def valves_only(x, p, k, inlet, n):
    for i in range(n):
        u = 8 + i * 28
        for l in range(16):
            s = valve_update(x, _ix(l + (u + 10) * 16), 16, inlet[_ix(i * 16 + l)], k[_ix(l + K_H * 16)], p[_ix(l + 21 * 16)], k[_ix(l + K_A_IN * 16)], True)
            k[_ix(l + 14 * 16)] += s
@njit(**O)
def unit_only(x, p, k, inlet, n):
    for i in range(n):
        u = 8 + i * 28
        for l in range(16):
            dm, de = unit_substep(x, l, p, l, k, l, 16, u, 6e5, 293.0, 1.0, 0.0, 0.0, True)
            k[_ix(l + 14 * 16)] += dm
@njit(**O)
def flow_only(x, p, k, inlet, n):
    for i in range(n):
        u = 8 + i * 28
        for l in range(16):
            m, a, b = iso6358_flow(x[_ix(l + (u + 2) * 16)], 293.0, x[_ix(l + (u + 6) * 16)], 293.0, p[_ix(l + 28 * 16)], 0.3, 1.4, 0.999, 20.0)
            x[_ix(l + (u + 18) * 16)] = m
x = np.random.rand(200 * 16) + 1; p = np.random.rand(52 * 16) + 1; k = np.random.rand(22 * 16) + 1; inl = np.random.rand(6 * 16)
for f in (flow_only, valves_only, unit_only):
    print(f.__name__, file=sys.stderr, flush=True)
    f(x, p, k, inl, 6)
import re
for f in (flow_only, valves_only, unit_only):
    asm = "\n".join(f.inspect_asm().values())
    print(f.__name__, "ymm pd", len(re.findall(r"v\w+pd\s+[^\n]*ymm", asm)), "scalar sd", len(re.findall(r"v\w+sd\s", asm)), file=sys.stderr)
