"""Synthetic valve-test records: the PWM valve test simulated with known values plus noise.

For tests of the calibration method, the benchmark and the README's worked example; never a
stand-in for bench data (the files say "synthetic" in their name and header comment).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from hilbench.calibrate.fitparams import parse_fit
from hilbench.calibrate.model import ValveTestModel
from hilbench.paths import DEFAULT_CONFIG, SCENARIO_DIR

__all__ = ["PRESSURES", "RECORD_S", "STARTS_4", "TRUE_4", "VALVE_TEST", "config_with", "synthetic_record"]

VALVE_TEST = SCENARIO_DIR / "pwm_valve_test.yaml"
RECORD_S = 19.3
"""The default PWM valve test: 12 pulses of 1.6 s from 0.1 s (hilbench valve-test stops at 19.3 s)."""
PRESSURES = ("output_chamber_pressure_kpa_1", "bc_pressure_kpa_1")
TRUE_4 = {
    "ep_brake.inlet_valve.orifice.diameter_m": 0.0028,
    "ep_brake.tube.diameter_m": 0.00285,
    "ep_brake.output_chamber.volume_m3": 1.0e-4,
    "ep_brake.brake_cylinder.heat_transfer_w_m2k": 16.0,
}
"""The four parameters of the recovery test and the benchmark, at the embedded default's values."""
STARTS_4 = """ep_brake:
  inlet_valve: {orifice: {diameter_m: 0.00364}}     # +30 %
  tube: {diameter_m: 0.001995}                       # -30 %
  output_chamber: {volume_m3: 1.3e-4}                # +30 %
  brake_cylinder: {heat_transfer_w_m2k: 11.2}        # -30 %
"""
"""Starts 30 % off TRUE_4 (an ep_brake section to merge over the default)."""


def synthetic_record(
    path: Path,
    values: Mapping[str, float],
    *,
    noise_fraction: float,
    seed: int,
    period_s: float = 0.01,
    header: str = "",
) -> dict[str, float]:
    """Write the valve test with ``values`` set as a signals.csv (one row per ``period_s``) with
    Gaussian noise of σ = noise_fraction × the channel's full scale; returns σ per column."""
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
        f.write("".join(f"# {line}\n" for line in header.splitlines()))
        f.write(",".join(cols) + "\n")
        np.savetxt(f, np.column_stack(list(cols.values())), fmt="%.4f", delimiter=",")
    return sigma


def config_with(path: Path, tree_yaml: str, extends: Path = DEFAULT_CONFIG) -> Path:
    """A config that extends ``extends`` with ``tree_yaml`` (YAML text of sections)."""
    path.write_text(f"extends: {extends}\n{tree_yaml}", encoding="utf-8")
    return path
