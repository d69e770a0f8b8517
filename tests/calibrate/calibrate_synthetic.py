"""Synthetic valve-test records: simulated with known parameter values plus Gaussian noise."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hilbench.calibrate.fitparams import parse_fit
from hilbench.calibrate.model import ValveTestModel
from hilbench.paths import DEFAULT_CONFIG, SCENARIO_DIR

VALVE_TEST = SCENARIO_DIR / "pwm_valve_test.yaml"
RECORD_S = 19.3
"""The default PWM valve test: 12 pulses of 1.6 s from 0.1 s (hilbench valve-test stops at 19.3 s)."""
PRESSURES = ("output_chamber_pressure_kpa_1", "bc_pressure_kpa_1")


def synthetic_record(path: Path, values: dict[str, float], *, noise_fraction: float, seed: int,
                     period_s: float = 0.01) -> dict[str, float]:
    """signals.csv of the valve test with ``values`` set, sampled every ``period_s``, plus noise of σ =
    noise_fraction × the channel's full scale; returns σ per column."""
    m = ValveTestModel(VALVE_TEST, None, [parse_fit(k) for k in values])
    m.set_duration(RECORD_S)
    sim = m.simulate(np.array(list(values.values())))
    t = np.arange(0.0, RECORD_S + 1e-9, period_s)
    rng = np.random.default_rng(seed)
    cols = {"time_s": t}
    sigma = {}
    for n in PRESSURES:
        y = np.interp(t, sim.t, sim.signals[n])
        sigma[n] = noise_fraction * float(np.abs(y).max())
        cols[n] = y + rng.normal(0.0, sigma[n], t.size)
    with open(path, "w", encoding="utf-8") as f:
        f.write(",".join(cols) + "\n")
        np.savetxt(f, np.column_stack(list(cols.values())), fmt="%.6f", delimiter=",")
    return sigma


def config_with(path: Path, tree_yaml: str) -> Path:
    """A config that extends the embedded default with ``tree_yaml`` (YAML text of the ep_brake section)."""
    path.write_text(f"extends: {DEFAULT_CONFIG}\n{tree_yaml}", encoding="utf-8")
    return path

