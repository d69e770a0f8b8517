import llvmlite.binding as llvm
llvm.set_option("", "-pass-remarks-missed=.*")
llvm.set_option("", "-pass-remarks=loop-vectorize")
import sys, re, inspect, textwrap
import numpy as np
from numba import njit
from hilbench.physics.noalias import NOALIAS
import hilbench.physics.pneumatics_substep as ps
src = inspect.getsource(ps.unit_substep.py_func)
src = src[src.index("def "):]
O = dict(_nrt=False, error_model="numpy", fastmath={"arcp", "contract"}, **NOALIAS)
probes = {
 "no_cyl": [("p2n, v2n = cylinder_pressure(e2q, v2, p[_ix(pb + P_VEHICLE * w)], v_d, p_thr, p_c, p[_ix(pb + P_V2_MAX * w)], kap)", "p2n, v2n = e2q * 1e-3, v2")],
 "no_flows": [("mi, _, di1 = _flow(p_r, t_r, p1, t1, p, pb, w, P_ORI_IN, p[_ix(pb + P_ORI_IN * w)] * s_in, beta)", "mi, di1 = p_r * 1e-9, 1e-9"),
              ("mt, dt1, dt2 = _flow(p1, t1, p2, t2, p, pb, w, P_ORI_TUBE, p[_ix(pb + P_ORI_TUBE * w)], beta)", "mt, dt1, dt2 = p1*1e-9, 1e-9, 1e-9"),
              ("me, de1, _ = _flow(p1, t1, P_ATM_PA, t_w, p, pb, w, P_ORI_EX, p[_ix(pb + P_ORI_EX * w)] * s_ex, beta)", "me, de1 = p1*1e-10, 1e-10"),
              ("md, dd2, _ = _flow(p2, t2, P_ATM_PA, t_w, p, pb, w, P_ORI_DUMP, p[_ix(pb + P_ORI_DUMP * w)] * s_dump, beta)", "md, dd2 = p2*1e-10, 1e-10")],
 "no_kput": [(l, "") for l in re.findall(r"    _put\(k, [^\n]*\n", src)],
 "full": [],
}
ns = dict(vars(ps))
for name, reps in probes.items():
    s2 = src
    for a, b in reps:
        assert a in s2, (name, a)
        s2 = s2.replace(a, b)
    s2 = s2.replace("def unit_substep(", f"def us_{name}(", 1)
    exec(s2, ns)
    fn = njit(inline="always")(ns[f"us_{name}"])
    ns2 = dict(ns); ns2["UF"] = fn; ns2["np"] = np
    exec(textwrap.dedent(f'''
def drive_{name}(x, p, k, n, nl):
    for i in range(n):
        u = 8 + i * 28
        for l in range(nl):
            dm, de = UF(x, l, p, l, k, l, 16, u, 6e5, 293.0, 1.0, 0.0, 0.0, True)
            k[_ix(l + 14 * 16)] += dm
'''), ns2)
    d = njit(**O)(ns2[f"drive_{name}"])
    print(name, file=sys.stderr, flush=True)
    x = np.random.rand(200 * 16) + 1; p = np.random.rand(52 * 16) + 1; k = np.random.rand(22 * 16) + 1
    d(x, p, k, 6, 16)
    asm = "\n".join(d.inspect_asm().values())
    print(name, "ymm pd", len(re.findall(r"v\w+pd\s+[^\n]*ymm", asm)), "sd", len(re.findall(r"v\w+sd\s", asm)), file=sys.stderr, flush=True)
