"""Bench PWM valve test of one EP brake unit, no train motion (issue 3, physics.md §2.3).

A PWM on the inlet valve (period, on-time) from a vented cylinder until the cylinder nears
the supply pressure.  Writes the session files of CONTRACTS.md §5 (``signals.csv`` with 1 row
per ``sample_period_s``, ``summary.json`` with the per-pulse V2 step, hold sag, V1 jump and
the time to 90 % of supply, ``config.resolved.yaml``) and a PNG plot of V1 and V2, so the
response can be compared with bench data.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hilbench import __version__
from hilbench.config.loader import build, load_config_file, load_yaml, param
from hilbench.config.resolved import ResolvedConfig, resolve_config
from hilbench.errors import ConfigError, HilbenchError
from hilbench.jit import njit
from hilbench.physics import pneumatics as pn
from hilbench.physics.pneumatic_params import EpBrakeParams
from hilbench.sim.outputs import write_session
from hilbench.units import P_ATM_PA

__all__ = [
    "ValveTestScenario",
    "ValveTestResult",
    "load_valve_test_scenario",
    "run_valve_test",
    "write_outputs",
    "pulse_figures",
    "time_to_fraction_s",
    "is_valve_test_file",
    "ep_params_of",
    "COLUMNS",
]

logger = logging.getLogger(__name__)

SUPPLY_FRACTION_REPORTED = 0.9
"""``time_to_90pct_supply_s``: V2 reaches this fraction of the supply gauge pressure."""


@dataclass(frozen=True, slots=True, kw_only=True)
class ValveTestScenario:
    """``configs/scenarios/pwm_valve_test.yaml``; ``config`` is relative to the scenario file."""

    name: str
    config: str = "../default.yaml"
    period_s: float = param(unit="s", gt=0.0)
    on_time_s: float = param(unit="s", gt=0.0, doc="inlet open (charging) per period")
    first_pulse_s: float = param(0.1, unit="s", ge=0.0)
    stop_fraction_of_supply: float = param(
        0.95, unit="-", gt=0.0, lt=1.0, doc="stop after the period in which V2 reaches this × supply (gauge)"
    )
    max_duration_s: float = param(unit="s", gt=0.0)
    step_s: float = param(0.001, unit="s", gt=0.0, le=0.01)
    sample_period_s: float = param(0.01, unit="s", gt=0.0)
    bogies: tuple[int, ...] = param(
        (1,), unit="-", ge=1, le=6, doc="hilbench run: the bogies whose BCU runs the PWM (the others stay vented)"
    )

    def __post_init__(self) -> None:
        if self.on_time_s >= self.period_s:
            raise ValueError(f"on_time_s: expected less than period_s {self.period_s:g}, got {self.on_time_s:g}")
        for name in ("period_s", "on_time_s", "first_pulse_s", "sample_period_s"):
            n = getattr(self, name) / self.step_s
            if abs(n - round(n)) > 1e-9:
                raise ValueError(f"{name}: expected a multiple of step_s {self.step_s:g}, got {getattr(self, name):g}")
        if not self.bogies or len(set(self.bogies)) != len(self.bogies):
            raise ValueError(f"bogies: expected distinct bogie numbers 1..6, got {list(self.bogies)}")


@dataclass(frozen=True, slots=True, kw_only=True)
class ValveTestResult:
    """Per-step (``step_s``) recording and the derived summary."""

    columns: tuple[str, ...]
    data: np.ndarray
    summary: dict[str, Any]
    sample_every: int


COLUMNS = (
    "time_s",
    "output_chamber_pressure_kpa_1",
    "bc_pressure_kpa_1",
    "inlet_valve_1",
    "exhaust_valve_1",
    "output_chamber_temperature_k_1",
    "bc_temperature_k_1",
    "supply_pressure_kpa_1",
    "supply_temperature_k_1",
    "inlet_valve_opening_1",
    "exhaust_valve_opening_1",
)
_T, _V1, _V2, _CIN, _CEX, _T1, _T2, _PS, _TS, _OIN, _OEX = range(len(COLUMNS))


def is_valve_test_file(path: str | Path) -> bool:
    """A valve-test scenario (``period_s``/``on_time_s``, no ``brake:``) rather than a ``sim`` one."""
    from hilbench.config.loader import load_yaml

    data, _ = load_yaml(Path(path))
    return "brake" not in data and "on_time_s" in data


def load_valve_test_scenario(
    path: str | Path, config: str | Path | None = None
) -> tuple[ValveTestScenario, EpBrakeParams, ResolvedConfig]:
    """Scenario, the unit parameters of its config (or of ``config``) and the resolved config.

    :raises ConfigError: bad scenario or configuration (one line with file and key).
    """
    path = Path(path)
    data, _ = load_yaml(path)
    if "brake" in data or "initial_speed_kmh" in data:
        kind = data["brake"].get("kind", "?") if isinstance(data.get("brake"), dict) else "?"
        raise ConfigError(
            f"{path}: expected a valve-test scenario (period_s, on_time_s, max_duration_s; e.g. "
            f"scenarios/pwm_valve_test.yaml), got a train scenario (brake.kind {kind}) for "
            "hilbench sim/run"
        )
    sc = load_config_file(ValveTestScenario, path)
    resolved = resolve_config((Path(config) if config is not None else path.parent / sc.config).resolve())
    return sc, ep_params_of(resolved), resolved


def ep_params_of(resolved: ResolvedConfig, data: dict[str, Any] | None = None) -> EpBrakeParams:
    """The ``ep_brake`` section of a resolved config (or of ``data``, its modified copy)."""
    data = resolved.data if data is None else data
    if "ep_brake" not in data:
        raise resolved.origins.error("ep_brake", "missing section (expected a mapping for EpBrakeParams)")
    return build(EpBrakeParams, data["ep_brake"], "ep_brake", resolved.origins)


@njit(cache=True)
def _segment(x: np.ndarray, p: np.ndarray, cmd_in: float, n_steps: int, dt_s: float, out: np.ndarray, row: int) -> None:
    """Hold the inlet command for n_steps steps, one output row per step from ``row``."""
    ic = np.full(1, cmd_in)
    ec = np.zeros(1)
    u = pn.X_UNIT0
    r = pn.ep_reservoir_base(1)
    for k in range(n_steps):
        pn.ep_step(x, p, 1, ic, ec, dt_s)
        o = out[row + k]
        o[_T] = x[pn.X_TIME_S]
        o[_V1] = (x[u + pn.U_P1] - P_ATM_PA) / 1000.0
        o[_V2] = (x[u + pn.U_P2] - P_ATM_PA) / 1000.0
        o[_CIN] = cmd_in
        o[_CEX] = 0.0
        o[_T1] = x[u + pn.U_T1]
        o[_T2] = x[u + pn.U_T2]
        o[_PS] = (x[r + pn.R_P] - P_ATM_PA) / 1000.0
        o[_TS] = x[r + pn.R_T]
        o[_OIN] = x[u + pn.U_IN_OPEN]
        o[_OEX] = x[u + pn.U_EX_OPEN]


def _steps(t_s: float, step_s: float) -> int:
    return int(round(t_s / step_s))


def run_valve_test(sc: ValveTestScenario, params: EpBrakeParams, *, duration_s: float | None = None) -> ValveTestResult:
    """Run the PWM test on one unit fed by its share of a supply reservoir.

    ``duration_s``: run the pulse train for exactly this long instead of stopping after the
    period in which V2 reaches ``stop_fraction_of_supply`` (a fixed time base, as a fit
    against a record needs).
    """
    p = pn.pack_ep(params, 1, 1)
    x = pn.ep_initial_state(p, 1)
    dt = sc.step_s
    n_max = _steps(sc.max_duration_s if duration_s is None else duration_s, dt)
    data = np.zeros((n_max + 1, len(COLUMNS)))
    data[0] = (
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        x[pn.X_UNIT0 + pn.U_T1],
        x[pn.X_UNIT0 + pn.U_T2],
        (x[pn.ep_reservoir_base(1) + pn.R_P] - P_ATM_PA) / 1000.0,
        x[pn.ep_reservoir_base(1) + pn.R_T],
        0.0,
        0.0,
    )
    n_on, n_period = _steps(sc.on_time_s, dt), _steps(sc.period_s, dt)

    def run(cmd: float, n: int, row: int) -> int:
        n = min(n, n_max + 1 - row)
        if n > 0:
            _segment(x, p, cmd, n, dt, data, row)
        return row + max(n, 0)

    row = run(0.0, _steps(sc.first_pulse_s, dt), 1)
    starts: list[int] = []
    reached = False
    while row <= n_max and not reached:
        starts.append(row - 1)  # the row at the command edge
        row = run(0.0, n_period - n_on, run(1.0, n_on, row))
        reached = duration_s is None and bool(data[row - 1, _V2] >= sc.stop_fraction_of_supply * data[row - 1, _PS])
    data = data[:row]
    if not reached and duration_s is None:
        logger.warning(
            "valve test %s: V2 did not reach %.0f %% of supply within %g s",
            sc.name,
            100 * sc.stop_fraction_of_supply,
            sc.max_duration_s,
        )
    complete = [i0 for i0 in starts if i0 + n_period < row]
    summary = _summary(sc, params, data, complete, n_on, n_period, reached)
    return ValveTestResult(columns=COLUMNS, data=data, summary=summary, sample_every=_steps(sc.sample_period_s, dt))


def pulse_figures(
    t: np.ndarray,
    v1: np.ndarray,
    v2: np.ndarray,
    i0: int,
    n_on: int,
    n_period: int,
    n_0_2: int,
    t2: np.ndarray | None = None,
) -> dict[str, float]:
    """Figures of the period starting at row i0 (inlet command edge) of uniformly sampled
    V1/V2 (kPa(g)); ``n_on``, ``n_period``, ``n_0_2`` in rows.  ``t2``: BC temperature (K),
    when the record has it."""
    sl = slice(i0, i0 + n_period + 1)
    ts, s1, s2 = t[sl], v1[sl], v2[sl]
    hold = s2[n_on:]
    j1 = int(np.argmax(s1[: n_on + 1]))
    v1_0, v1_pk = s1[0], s1[j1]
    k90 = int(np.argmax(s1[: j1 + 1] >= v1_0 + 0.9 * (v1_pk - v1_0)))
    j2 = int(np.argmax(hold))
    out = {
        "start_s": float(ts[0]),
        "v2_start_kpa": float(s2[0]),
        "v2_end_kpa": float(s2[-1]),
        "v2_step_kpa": float(s2[-1] - s2[0]),
        "v2_peak_kpa": float(hold[j2]),
        "hold_decay_kpa": float(hold[j2] - s2[-1]),
        "v1_peak_kpa": float(v1_pk),
        "v1_jump_kpa": float(v1_pk - v1_0),
        "v1_rise_time_s": float(ts[k90] - ts[0]),
        "v2_at_v1_rise_kpa": float(s2[k90]),
        "v1_at_0_2_s_kpa": float(s1[n_0_2]),
        "v2_at_0_2_s_kpa": float(s2[n_0_2]),
    }
    if t2 is not None:
        out["bc_temperature_peak_k"] = float(t2[sl].max())
    return out


def time_to_fraction_s(t: np.ndarray, v2: np.ndarray, level_kpa: float, t0_s: float) -> float | None:
    """First time (from t0_s) V2 reaches ``level_kpa``; None if never."""
    above = np.nonzero(v2 >= level_kpa)[0]
    return float(t[above[0]] - t0_s) if above.size else None


def _summary(
    sc: ValveTestScenario,
    params: EpBrakeParams,
    data: np.ndarray,
    starts: list[int],
    n_on: int,
    n_period: int,
    reached: bool,
) -> dict[str, Any]:
    supply_kpa = (params.supply.initial_pressure_pa - P_ATM_PA) / 1000.0
    n_0_2 = min(_steps(0.2, sc.step_s), n_period)
    t, v1, v2 = data[:, _T], data[:, _V1], data[:, _V2]
    pulses = [pulse_figures(t, v1, v2, i0, n_on, n_period, n_0_2, data[:, _T2]) for i0 in starts]
    t0 = sc.first_pulse_s
    return {
        "scenario": sc.name,
        "mode": "valve_test",
        "hilbench_version": __version__,
        "brake_cylinder_mode": params.brake_cylinder.mode,
        "supply_mode": params.supply.mode,
        "supply_pressure_kpa": supply_kpa,
        "period_s": sc.period_s,
        "on_time_s": sc.on_time_s,
        "first_pulse_s": t0,
        "n_pulses": len(pulses),
        "reached_stop_fraction": reached,
        "final_bc_pressure_kpa": float(data[-1, _V2]),
        "time_to_90pct_supply_s": time_to_fraction_s(t, v2, SUPPLY_FRACTION_REPORTED * supply_kpa, t0),
        "pulses": pulses,
    }


def write_outputs(
    result: ValveTestResult, out_dir: str | Path, resolved: ResolvedConfig, plot: bool = True
) -> list[Path]:
    """signals.csv, summary.json, config.resolved.yaml (CONTRACTS.md §5) and valve_test.png.

    :raises HilbenchError: the folder or a file cannot be written.
    """
    summary = dict(result.summary, config_hash=resolved.sha256)
    paths = write_session(
        out_dir,
        names=result.columns,
        data=result.data[:: result.sample_every],
        summary=summary,
        resolved_config=resolved.text,
    )
    if plot:
        png = Path(out_dir) / "valve_test.png"
        try:
            paths.append(_plot(result, png))
        except OSError as e:
            raise HilbenchError(f"{png}: cannot write the plot ({e.strerror})") from e
    return paths


def _plot(result: ValveTestResult, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    d = result.data
    fig, ax = plt.subplots(figsize=(11, 5.5), constrained_layout=True)
    ax.fill_between(d[:, _T], 0, d[:, _CIN] * d[:, _PS].max(), step="post", color="0.9", label="inlet valve command")
    ax.plot(d[:, _T], d[:, _V1], lw=1.0, label="V1 output chamber (sensor)")
    ax.plot(d[:, _T], d[:, _V2], lw=1.4, label="V2 brake cylinder")
    ax.plot(d[:, _T], d[:, _PS], lw=0.8, ls="--", color="0.4", label="supply reservoir")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("pressure [kPa(g)]")
    ax.set_title(
        f"PWM valve test {result.summary['scenario']}: period {result.summary['period_s']:g} s, "
        f"charge {result.summary['on_time_s']:g} s"
    )
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
