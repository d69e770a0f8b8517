"""Bounded nonlinear least squares over simulations, with its statistics.

The fit runs on scaled parameters z = x / scale (scale = |start|, or HI − LO for a zero
start), so a step of 1 in z is 100 % of the start value for every parameter.

**Finite differences.**  The simulations integrate with a fixed 1 ms step and contain
discrete events: valve dead times and PWM edges fall on step boundaries, the BCU decides
its valves once per 10 ms cycle, the pneumatic sub-step count is raised in whole steps when
a chamber fills fast (fixed per run, so a jump between runs), a stop is detected at the
first step at rest.  A residual is smooth in a parameter only down to the level of these
jumps ("integration noise"), far above float round-off, so scipy's default forward step
(√ε ≈ 1.5e-8 relative) would difference noise.  Forward steps relative to the start
value (away from a bound), chosen as √(noise/curvature):

* valve test (:data:`FD_REL_STEP_VALVE_TEST` = 1e-3): measured on the PWM valve test
  (V1 and V2 at 10 ms, inlet Ø, tube Ø, V1 volume, BC h), the derivative for steps 1e-7 …
  1e-4 agrees with the 1e-3 one within 0.05–0.2 % (the difference is the truncation error,
  ∝ step: no noise visible down to 1e-7), at 1e-2 it is 0.5–2 % off; 1e-3 keeps the
  truncation error at ≤ 0.2 % with three decades of margin above round-off (a parameter
  crossing the threshold of the automatic sub-step count is a jump no step smooths: the
  trust region steps over it);
* closed loop / model only (:data:`FD_REL_STEP_SIM` = 1e-2): a 10 ms valve decision or a
  1 ms later standstill moves a residual by a fixed amount whatever the step, so the step
  must make the smooth change dominate: 1 % of the value (truncation ≈ 1 %);
* a column that comes out exactly zero (a parameter quantized by the time base, e.g.
  ``control.demand.command_delay_s`` in whole 10 ms cycles: 1 % of 0.4 s moves nothing) is
  evaluated again with a 10× and then a 100× wider step before it counts as "no effect".

**Statistics** at the optimum, from the Jacobian J (what ``least_squares`` returns at its
solution): the covariance s²·(JᵀJ)⁺ with s² = Σr²/(m − n) (the residual scale; σ of the
records is thus only a relative weight), standard errors, 95 % intervals with the Student t
quantile of m − n degrees of freedom, the correlation matrix.  Identifiability from the
singular values of J in log-parameter space (J·diag(x)): a singular value below
:data:`NULL_RATIO` × the largest is a direction the records cannot see; the parameters
that load on it are not identifiable (no standard error, no interval, left out of
``calibrated.yaml``), and the direction is named in words (a product, a ratio, no effect).
"""

from __future__ import annotations

import math
import multiprocessing
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import optimize, stats

from hilbench.calibrate.fitparams import FitParam
from hilbench.calibrate.model import Model
from hilbench.calibrate.residuals import Layout, residuals
from hilbench.errors import HilbenchError

__all__ = [
    "DEFAULT_BUDGET",
    "FD_REL_STEP_SIM",
    "FD_REL_STEP_VALVE_TEST",
    "LOSSES",
    "NULL_RATIO",
    "FitResult",
    "identifiability",
    "run_fit",
]

LOSSES = ("linear", "soft_l1", "huber", "cauchy", "arctan")
FD_REL_STEP_VALVE_TEST = 1e-3
FD_REL_STEP_SIM = 1e-2
NULL_RATIO = 1e-4
LOADING = 0.1
"""A parameter whose component in a null direction exceeds this is not identifiable."""
DEFAULT_BUDGET = 200
ZERO_COLUMN_RETRIES, ZERO_COLUMN_WIDEN = 2, 10.0
"""A Jacobian column that is exactly zero is evaluated again with a step this much wider, up to twice."""
"""Default evaluation budget (simulations, Jacobian columns included)."""
FTOL, XTOL, GTOL = 1e-6, 1e-6, 1e-10

_MODEL: Model | None = None
_LAYOUT: Layout | None = None


def _worker_eval(x: np.ndarray) -> np.ndarray:
    if not (_MODEL is not None and _LAYOUT is not None):
        raise HilbenchError("internal error: expected _MODEL is not None and _LAYOUT is not None")
    return residuals(_MODEL.simulate(x), _LAYOUT)


class _BudgetExhausted(Exception):
    pass


@dataclass
class FitResult:
    params: list[FitParam]
    x: np.ndarray
    converged: bool
    reason: str
    simulations: int
    wall_s: float
    r0: np.ndarray
    r: np.ndarray
    jac_log: np.ndarray | None
    """Jacobian of the residuals in log-parameter space (∂r/∂ln x) at ``x`` (None: never computed)."""
    dof: int
    s2: float
    se: list[float | None] = field(default_factory=list)
    ci: list[tuple[float, float] | None] = field(default_factory=list)
    corr: list[list[float | None]] = field(default_factory=list)
    singular_values: list[float] = field(default_factory=list)
    condition_number: float | None = None
    not_identifiable: list[dict[str, Any]] = field(default_factory=list)
    bound_hit: list[str | None] = field(default_factory=list)
    jacobian_at_optimum: bool = True
    cov: np.ndarray | None = None
    """Covariance of the identifiable parameters in x (NaN rows/columns for the others)."""

    @property
    def identifiable(self) -> list[bool]:
        return [se is not None for se in self.se]


class _Evaluator:
    """Counts simulations against the budget, caches the last point, runs the Jacobian in parallel."""

    def __init__(self, model: Model, lay: Layout, scale: np.ndarray, budget: int, jobs: int, step: float) -> None:
        self.model, self.lay, self.scale, self.budget, self.step = model, lay, scale, budget, step
        self.n = 0
        self.best: tuple[float, np.ndarray, np.ndarray] | None = None
        self.cache: dict[bytes, np.ndarray] = {}
        self.last_jac: tuple[np.ndarray, np.ndarray] | None = None
        self.pool: ProcessPoolExecutor | None = None
        if jobs > 1:
            global _MODEL, _LAYOUT
            _MODEL, _LAYOUT = model, lay
            self.pool = ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("fork"))

    def close(self) -> None:
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)

    def _count(self, k: int) -> None:
        if self.n + k > self.budget:
            raise _BudgetExhausted(f"evaluation budget of {self.budget} simulations exhausted")
        self.n += k

    def _note(self, z: np.ndarray, r: np.ndarray) -> None:
        self.cache[z.tobytes()] = r
        cost = float(r @ r)
        if self.best is None or cost < self.best[0]:
            self.best = (cost, z.copy(), r.copy())

    def fun(self, z: np.ndarray) -> np.ndarray:
        key = z.tobytes()
        if key in self.cache:
            return self.cache[key]
        self._count(1)
        r = residuals(self.model.simulate(z * self.scale), self.lay)
        self._note(z, r)
        return r

    def many(self, zs: Sequence[np.ndarray]) -> list[np.ndarray]:
        self._count(len(zs))
        xs = [z * self.scale for z in zs]
        if self.pool is not None and len(xs) > 1:
            rs = list(self.pool.map(_worker_eval, xs))
        else:
            rs = [residuals(self.model.simulate(x), self.lay) for x in xs]
        for z, r in zip(zs, rs):
            self._note(z, r)
        return rs

    def jac(self, z: np.ndarray, lb: np.ndarray, ub: np.ndarray) -> np.ndarray:
        r0 = self.fun(z)
        steps = []
        for i in range(z.size):
            h = self.step * max(abs(z[i]), 1e-3)
            if z[i] + h > ub[i]:
                h = -h
            steps.append(h)
        points = []
        for i, h in enumerate(steps):
            zi = z.copy()
            zi[i] += h
            points.append(zi)
        rs = self.many(points)
        cols = [(ri - r0) / h for ri, h in zip(rs, steps)]
        for i, h in enumerate(steps):
            # a parameter quantized by the time base (a delay in whole 10 ms cycles, a time in 1 ms
            # steps) does not move any residual over a small step: widen that step tenfold, twice
            for _ in range(ZERO_COLUMN_RETRIES):
                if np.any(cols[i] != 0.0):
                    break
                h = h * ZERO_COLUMN_WIDEN
                if not lb[i] <= z[i] + h <= ub[i]:
                    h = -h
                    if not lb[i] <= z[i] + h <= ub[i]:
                        break
                zi = z.copy()
                zi[i] += h
                cols[i] = (self.many([zi])[0] - r0) / h
        J = np.column_stack(cols)
        self.last_jac = (z.copy(), J)
        return J


def run_fit(
    model: Model,
    lay: Layout,
    *,
    loss: str = "linear",
    f_scale: float = 1.0,
    jobs: int = 1,
    budget: int = DEFAULT_BUDGET,
    diff_step: float | None = None,
    progress: Callable[[int, float], None] | None = None,
) -> FitResult:
    """Fit ``model.params`` to the records of ``lay``; never raises for non-convergence."""
    params = model.params
    x0 = np.array([p.start for p in params])
    scale = np.array([abs(p.start) if p.start != 0 else (p.hi - p.lo) for p in params])
    lb = np.array([p.lo for p in params]) / scale
    ub = np.array([p.hi for p in params]) / scale
    z0 = np.clip(x0 / scale, lb, ub)
    step = (
        diff_step
        if diff_step is not None
        else (FD_REL_STEP_VALVE_TEST if model.kind == "valve_test" else FD_REL_STEP_SIM)
    )
    ev = _Evaluator(model, lay, scale, budget, jobs, step)
    t0 = time.perf_counter()
    converged, reason = False, ""
    z = z0
    jac_z: np.ndarray | None = None
    jac_at_opt = True
    r0 = np.zeros(lay.size)

    def fun(zz: np.ndarray) -> np.ndarray:
        r = ev.fun(zz)
        if progress is not None and ev.best is not None:
            progress(ev.n, 0.5 * ev.best[0])
        return r

    try:
        r0 = ev.fun(z0)
        res = optimize.least_squares(
            fun,
            z0,
            jac=lambda zz: ev.jac(zz, lb, ub),
            bounds=(lb, ub),
            method="trf",
            loss=loss,
            f_scale=f_scale,
            x_scale=1.0,
            ftol=FTOL,
            xtol=XTOL,
            gtol=GTOL,
            max_nfev=budget,
        )
        z = res.x
        converged = bool(res.status > 0)
        reason = res.message if converged else f"{res.message} (max_nfev {budget})"
        jac_z = ev.last_jac[1] if ev.last_jac is not None and np.array_equal(ev.last_jac[0], z) else None
        if jac_z is None:
            jac_z = np.asarray(res.jac)
    except _BudgetExhausted as e:
        reason = str(e)
        if not (ev.best is not None):
            raise HilbenchError("internal error: expected ev.best is not None") from e
        z = ev.best[1]
        if ev.last_jac is not None:
            jac_z = ev.last_jac[1]
            jac_at_opt = bool(np.array_equal(ev.last_jac[0], z))
    finally:
        ev.close()
    wall = time.perf_counter() - t0
    r = ev.cache.get(z.tobytes())
    if r is None:
        r = ev.best[2] if ev.best is not None else r0
    x = z * scale
    m, n = r.size, x.size
    # with residuals to spare, σ of the records are relative weights (s² from the residuals);
    # with none (m ≤ n), they are taken as absolute: s² = 1 and a normal quantile (dof = 0)
    dof = max(m - n, 0)
    s2 = float(r @ r) / dof if dof else 1.0
    out = FitResult(
        params=list(params),
        x=x,
        converged=converged,
        reason=reason,
        simulations=ev.n,
        wall_s=wall,
        r0=r0,
        r=r,
        jac_log=None if jac_z is None else jac_z * (x / scale)[None, :],
        dof=dof,
        s2=s2,
        jacobian_at_optimum=jac_at_opt,
    )
    out.bound_hit = [
        (
            "lower"
            if math.isclose(xi, p.lo, rel_tol=1e-6, abs_tol=1e-12)
            else "upper"
            if math.isclose(xi, p.hi, rel_tol=1e-6, abs_tol=1e-12)
            else None
        )
        for xi, p in zip(x, params)
    ]
    _statistics(out)
    return out


def identifiability(jac_log: np.ndarray, names: Sequence[str]) -> tuple[np.ndarray, np.ndarray, list[dict[str, Any]]]:
    """(singular values, V, null directions in words) of a log-parameter Jacobian."""
    _, sv, vt = np.linalg.svd(jac_log, full_matrices=False)
    smax = float(sv[0]) if sv.size else 0.0
    nulls = []
    for k, s in enumerate(sv):
        if smax == 0.0 or s < NULL_RATIO * smax:
            v = vt[k]
            v = v * (1.0 if v[np.argmax(np.abs(v))] > 0 else -1.0)
            involved = [i for i in range(v.size) if abs(v[i]) > LOADING]
            nulls.append(
                {
                    "parameters": [names[i] for i in involved],
                    "direction_log": {names[i]: float(v[i]) for i in involved},
                    "singular_value_ratio": float(s / smax) if smax else 0.0,
                    "words": _words([names[i] for i in involved], [float(v[i]) for i in involved]),
                }
            )
    return sv, vt, nulls


def _words(names: list[str], v: list[float]) -> str:
    if len(names) == 1:
        return (
            f"{names[0]} has no effect on the records (not even over a step of 100× the finite-difference "
            f"step): they cannot determine it"
        )
    if len(names) == 2 and abs(abs(v[0]) - abs(v[1])) < 0.1 * max(abs(v[0]), abs(v[1])):
        if v[0] * v[1] < 0:
            return (
                f"{names[0]} and {names[1]} enter the records only as their product: only "
                f"{names[0]} × {names[1]} is determined, not each of them"
            )
        return (
            f"{names[0]} and {names[1]} enter the records only as their ratio: only "
            f"{names[0]} / {names[1]} is determined, not each of them"
        )
    terms = " · ".join(f"{n}^{-c / v[0]:+.2f}".replace("^+1.00", "").replace("^-1.00", "^-1") for n, c in zip(names, v))
    return (
        f"{', '.join(names)} are determined only in the combination {terms} = const: "
        f"changing them together along it leaves every record unchanged"
    )


def _statistics(out: FitResult) -> None:
    n = out.x.size
    out.se = [None] * n
    out.ci = [None] * n
    out.corr = [[None] * n for _ in range(n)]
    if out.jac_log is None or not np.all(np.isfinite(out.jac_log)):
        return
    names = [p.path for p in out.params]
    sv, vt, nulls = identifiability(out.jac_log, names)
    out.singular_values = [float(s) for s in sv]
    out.condition_number = float(sv[0] / sv[-1]) if sv.size and sv[-1] > 0 else math.inf
    out.not_identifiable = nulls
    bad = {p for d in nulls for p in d["parameters"]}
    keep = [i for i, p in enumerate(names) if p not in bad]
    if not keep:
        return
    # covariance of ln x: s²·(JᵀJ)⁺ with the null directions left out (Moore–Penrose); the
    # identifiable parameters' variances then include what the undetermined ones leave open
    # along the determined combinations (e.g. the product), unlike dropping their columns
    null_k = len(nulls)
    vk = vt[: sv.size - null_k] if null_k else vt
    sk = sv[: sv.size - null_k]
    cov_ln_full = out.s2 * (vk.T / sk**2) @ vk
    cov_ln = cov_ln_full[np.ix_(keep, keep)]
    xk = out.x[keep]
    cov = cov_ln * np.outer(xk, xk)
    tq = float(stats.t.ppf(0.975, out.dof)) if out.dof else float(stats.norm.ppf(0.975))
    full = np.full((n, n), np.nan)
    for a, i in enumerate(keep):
        se = math.sqrt(max(cov[a, a], 0.0))
        out.se[i] = se
        out.ci[i] = (float(out.x[i] - tq * se), float(out.x[i] + tq * se))
        for b, j in enumerate(keep):
            full[i, j] = cov[a, b]
            d = math.sqrt(max(cov[a, a], 0.0) * max(cov[b, b], 0.0))
            out.corr[i][j] = float(cov[a, b] / d) if d > 0 else None
    out.cov = full
