"""``calibration.json`` and ``calibrated.yaml`` of a calibration folder.

``calibrated.yaml`` ``extends:`` the scenario's config (path relative to the folder) and holds
only the fitted, identifiable config values; fitted ``scenario.KEY`` values go to
``calibrated.scenario.yaml`` (``extends:`` the scenario).  A parameter the records cannot
identify keeps its start value (named in a comment).
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from hilbench import __version__
from hilbench.calibrate.fit import FitResult
from hilbench.calibrate.model import Model
from hilbench.calibrate.residuals import Layout
from hilbench.sim.outputs import write_summary_json
from hilbench.sim.overrides import override_tree, write_override

__all__ = [
    "CALIBRATED_SCENARIO",
    "CALIBRATED_YAML",
    "CALIBRATION_JSON",
    "load_calibration",
    "record_stats",
    "write_json",
    "write_yaml",
]

CALIBRATION_JSON = "calibration.json"
CALIBRATED_YAML = "calibrated.yaml"
CALIBRATED_SCENARIO = "calibrated.scenario.yaml"


def record_stats(fit: FitResult, lay: Layout, r: np.ndarray) -> list[dict[str, Any]]:
    """Per record: residual RMS per channel in the channel's unit, and per scalar."""
    out = []
    for rec, slices in zip(lay.records, lay.slices):
        k = 0
        chans = []
        for c in rec.channels:
            phys = r[slices[k]] * c.sigma / math.sqrt(c.weight)
            chans.append(
                {
                    "column": c.label,
                    "signal": c.signal,
                    "samples": int(c.t.size),
                    "sigma": c.sigma,
                    "weight": c.weight,
                    "rms": float(np.sqrt(np.mean(phys**2))),
                    "mean": float(np.mean(phys)),
                }
            )
            k += 1
        scal = []
        for s in rec.scalars:
            res = float(r[slices[k]][0] * s.sigma / math.sqrt(s.weight))
            scal.append(
                {
                    "name": s.label,
                    "measured": s.value,
                    "sigma": s.sigma,
                    "weight": s.weight,
                    "simulated": s.value + res,
                    "residual": res,
                }
            )
            k += 1
        allv = np.concatenate([r[sl] for sl in slices]) if slices else np.zeros(0)
        out.append(
            {
                "record": str(rec.path),
                "kind": rec.kind,
                "channels": chans,
                "scalars": scal,
                "weighted_rms": float(np.sqrt(np.mean(allv**2))) if allv.size else None,
            }
        )
    return out


def write_json(
    out: Path, model: Model, lay: Layout, fit: FitResult, *, loss: str, jobs: int, budget: int, command: str
) -> Path:
    params = []
    for i, p in enumerate(fit.params):
        ident = fit.se[i] is not None
        params.append(
            {
                "key": p.path,
                "source": p.source,
                "start": p.start,
                "lower": p.lo,
                "upper": p.hi,
                "fitted": float(fit.x[i]) if ident else None,
                "value_at_end": float(fit.x[i]),
                "standard_error": fit.se[i],
                "ci95": list(ci) if (ci := fit.ci[i]) is not None else None,
                "relative_standard_error": (fit.se[i] / abs(fit.x[i])) if ident and fit.x[i] != 0 else None,
                "bound_hit": fit.bound_hit[i],
                "identifiable": ident,
            }
        )
    data = {
        "hilbench_version": __version__,
        "command": command,
        "scenario": str(model.scenario_path),
        "config": str(model.config_path),
        "model": model.kind,
        "converged": fit.converged,
        "reason": fit.reason,
        "method": "scipy.optimize.least_squares trf",
        "loss": loss,
        "finite_difference": "forward, relative step per the model kind (hilbench.calibrate.fit)",
        "simulations": fit.simulations,
        "budget_simulations": budget,
        "jobs": jobs,
        "wall_time_s": fit.wall_s,
        "residuals": int(fit.r.size),
        "degrees_of_freedom": fit.dof,
        "residual_scale_s2": fit.s2,
        "cost_start": 0.5 * float(fit.r0 @ fit.r0),
        "cost_end": 0.5 * float(fit.r @ fit.r),
        "parameters": params,
        "records_start": record_stats(fit, lay, fit.r0),
        "records": record_stats(fit, lay, fit.r),
        "correlation": {"parameters": [p.path for p in fit.params], "matrix": fit.corr},
        "covariance": None
        if fit.cov is None
        else [[None if not math.isfinite(v) else float(v) for v in row] for row in fit.cov],
        "singular_values_log": fit.singular_values,
        "condition_number": fit.condition_number,
        "jacobian_at_optimum": fit.jacobian_at_optimum,
        "not_identifiable": fit.not_identifiable,
    }
    path = out / CALIBRATION_JSON
    write_summary_json(path, data)
    return path


def write_yaml(out: Path, model: Model, fit: FitResult) -> list[Path]:
    ident = [fit.se[i] is not None for i in range(len(fit.params))]
    cfg = [(p.key, float(x)) for p, x, ok in zip(fit.params, fit.x, ident) if ok and not p.in_scenario]
    sc = [(p.key, float(x)) for p, x, ok in zip(fit.params, fit.x, ident) if ok and p.in_scenario]
    left = [p.path for p, ok in zip(fit.params, ident) if not ok]
    status = "converged" if fit.converged else f"NOT converged ({fit.reason})"
    header = f"hilbench calibrate: fitted values only ({status}); see calibration.json\n" + (
        f"not identifiable, left at their start values: {', '.join(left)}\n" if left else ""
    )
    from hilbench.config.loader import load_yaml

    cfg_data, _ = load_yaml(model.config_path)
    paths = [
        write_override(
            out / CALIBRATED_YAML,
            _rel(model.config_path, out),
            override_tree(cfg_data, cfg, str(model.config_path)),
            header=header,
        )
    ]
    if sc:
        sc_data, _ = load_yaml(model.scenario_path)
        tree = override_tree(sc_data, sc, str(model.scenario_path))
        paths.append(
            write_override(
                out / CALIBRATED_SCENARIO,
                _rel(model.scenario_path, out),
                {"config": CALIBRATED_YAML, **tree},
                header=header,
            )
        )
    return paths


def _rel(target: Path, folder: Path) -> Path:
    try:
        return Path(os.path.relpath(Path(target).absolute(), Path(folder).absolute()))
    except ValueError:
        return Path(target).absolute()


def load_calibration(path: Path) -> dict[str, Any]:
    from hilbench.errors import ConfigError

    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"{path}: file not found (expected the calibration.json of hilbench calibrate)") from None
    except (OSError, ValueError) as e:
        raise ConfigError(f"{path}: cannot read as JSON ({e})") from None
    if not isinstance(data, dict) or "parameters" not in data or "covariance" not in data:
        raise ConfigError(f"{path}: expected the calibration.json of hilbench calibrate (parameters, covariance)")
    return data
