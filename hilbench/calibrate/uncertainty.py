"""``hilbench sim SCENARIO --config DIR/calibrated.yaml --uncertainty DIR/calibration.json``.

The fitted covariance of a calibration propagated to a scenario's summary metrics by
sampling: N parameter vectors drawn from the normal distribution N(fitted, covariance) of
the identifiable parameters (clipped to their fit bounds), one simulation each with the
scenario's config (``--config``) and the drawn values; per metric the median and the 2.5 /
97.5 % quantiles of the runs (a 95 % band; Monte Carlo, so the band's own error shrinks as
1/√N).  Parameters the calibration could not identify are not sampled (their spread is
unknown, say so).  Writes ``DIR/uncertainty.json``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from hilbench.calibrate.fitparams import parse_fit
from hilbench.calibrate.model import open_model
from hilbench.calibrate.outputs import load_calibration
from hilbench.errors import ConfigError
from hilbench.sim.outputs import write_summary_json

__all__ = ["METRICS", "UNCERTAINTY_JSON", "propagate"]

UNCERTAINTY_JSON = "uncertainty.json"
METRICS = (
    "stopping_distance_m",
    "stopping_time_s",
    "mean_deceleration_m_s2",
    "equivalent_response_time_s",
    "max_jerk_m_s3",
    *(f"bc_delay_time_s_{b}" for b in range(1, 7)),
    *(f"bc_build_up_time_s_{b}" for b in range(1, 7)),
    "time_to_90pct_supply_s",
    "final_bc_pressure_kpa",
)


def propagate(
    scenario: Path, config: Path | None, calibration: Path, out: Path, *, samples: int = 40, seed: int = 0
) -> dict[str, Any]:
    """:raises ConfigError: unreadable calibration.json, nothing identifiable, bad scenario/config."""
    if samples < 2:
        raise ConfigError(f"--samples: expected an integer >= 2, got {samples}")
    cal = load_calibration(calibration)
    params = cal["parameters"]
    cov = cal["covariance"]
    idx = [i for i, p in enumerate(params) if p.get("identifiable") and p.get("fitted") is not None]
    if not idx or cov is None:
        raise ConfigError(f"{calibration}: parameters: expected at least one identified parameter with a covariance")
    keys = [params[i]["key"] for i in idx]
    mean = np.array([params[i]["fitted"] for i in idx], float)
    c = np.array([[cov[i][j] for j in idx] for i in idx], float)
    lo = np.array([params[i]["lower"] for i in idx], float)
    hi = np.array([params[i]["upper"] for i in idx], float)
    model = open_model(Path(scenario), config, [parse_fit(k) for k in keys], Path(out) / ".uncertainty")
    rng = np.random.default_rng(seed)
    draws = np.clip(rng.multivariate_normal(mean, c, size=samples, method="eigh"), lo, hi)
    runs: list[dict[str, Any]] = []
    try:
        for x in draws:
            runs.append(model.simulate(x).summary)
    finally:
        import shutil

        shutil.rmtree(Path(out) / ".uncertainty", ignore_errors=True)
    bands = {}
    for m in METRICS:
        vals: list[float] = [float(v) for v in (r.get(m) for r in runs) if v is not None and math.isfinite(float(v))]
        if len(vals) < 2:
            continue
        q = np.quantile(vals, [0.025, 0.5, 0.975])
        bands[m] = {
            "median": float(q[1]),
            "band95": [float(q[0]), float(q[2])],
            "runs": len(vals),
            "std": float(np.std(vals, ddof=1)),
        }
    left = [p["key"] for p in params if not p.get("identifiable")]
    data = {
        "scenario": str(scenario),
        "config": None if config is None else str(config),
        "calibration": str(calibration),
        "samples": samples,
        "seed": seed,
        "sampled_parameters": keys,
        "not_sampled_not_identifiable": left,
        "method": "Monte Carlo from N(fitted, covariance), clipped to the fit bounds; 2.5/50/97.5 % quantiles",
        "metrics": bands,
    }
    Path(out).mkdir(parents=True, exist_ok=True)
    write_summary_json(Path(out) / UNCERTAINTY_JSON, data)
    return data
