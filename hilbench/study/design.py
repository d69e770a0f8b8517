"""The runs of a study: one parameter-value tuple per run id, from the seeded design.

Sampled designs draw unit-cube points (``scipy.stats.qmc`` Latin hypercube / scrambled
Sobol, SALib's Saltelli and Morris samplers) and map each coordinate through the
parameter's inverse CDF (:meth:`~hilbench.study.spec.ParamSpec.from_unit`).  Run id =
row of the design, so the same study file and seed always give the same runs (resume,
Dask and local runners agree on what run 17 is).
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np

from hilbench.study.spec import StudySpec

__all__ = ["design_values", "salib_problem", "unit_design"]


def salib_problem(spec: StudySpec) -> dict[str, Any]:
    """SALib's problem on the unit cube (indices are invariant under the per-axis maps)."""
    return {"num_vars": len(spec.params), "names": list(spec.param_names), "bounds": [[0.0, 1.0]] * len(spec.params)}


def unit_design(spec: StudySpec) -> np.ndarray:
    """(runs, params) unit-cube coordinates of a sampled design."""
    d, n, seed = len(spec.params), spec.design.samples, spec.design.seed
    kind = spec.design.kind
    if kind == "lhs":
        from scipy.stats import qmc

        return np.asarray(qmc.LatinHypercube(d=d, seed=seed).random(n))
    if kind == "sobol":
        from scipy.stats import qmc

        return np.asarray(qmc.Sobol(d=d, scramble=True, seed=seed).random(n))
    if kind == "saltelli":
        from SALib.sample import sobol as sobol_sample

        return np.asarray(
            sobol_sample.sample(salib_problem(spec), n, calc_second_order=spec.design.second_order, seed=seed)
        )
    if kind == "morris":
        from SALib.sample import morris as morris_sample

        return np.asarray(morris_sample.sample(salib_problem(spec), n, num_levels=spec.design.levels, seed=seed))
    raise ValueError(f"{kind} is not a sampled design")


def design_values(spec: StudySpec) -> list[tuple[Any, ...]]:
    """Parameter values of every run, in run-id order."""
    kind = spec.design.kind
    if kind == "grid":
        return [tuple(c) for c in itertools.product(*(p.values for p in spec.params))]
    if kind == "list":
        return [tuple(r[p.text] for p in spec.params) for r in spec.runs]
    u = unit_design(spec)
    return [tuple(p.from_unit(float(u[i, j])) for j, p in enumerate(spec.params)) for i in range(u.shape[0])]
