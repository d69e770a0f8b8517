"""The bench PWM valve test as a CAN session (``hilbench run --scenario pwm_valve_test.yaml``).

The PC sends ``PC_TrainCmd`` with Mode ValveTest from ``first_pulse_s`` on and, every 100 ms,
``PC_ValveTest_Bn`` (period, on-time, valve: the inlet for the scenario's ``bogies``, none for
the others, which stay vented); each BCU runs the PWM from its own cycle count (restarted when
it enters the mode), its EP unit fills the 2 × 2 L cylinders, V1 and BC come back in
``BCUn_Status``.  The train stands still (the BCUs refuse a valve test above
``control.valve_test.max_speed_kmh``).  The session stops after the PWM period in which the
lowest tested BC reaches ``stop_fraction_of_supply`` × the configured supply pressure (the
supply reservoir is not on the bus; the offline test compares with its simulated reservoir),
or at ``max_duration_s``.

Timing: the command of cycle k is evaluated at the end of the PC's interval, t = (k+1)·c, and
the BCU answering it runs its EP unit over [k·c, (k+1)·c]; so Mode ValveTest is sent from
t > first_pulse_s + c/2 on, and the first charge starts at first_pulse_s of the BCU's time, as
in ``hilbench valve-test``.  A session row at time t holds the status of the previous cycle:
pressures at t − c (:data:`~hilbench.calibrate.records.SESSION_STATUS_LAG_S`).

The folder is a normal session folder (trace, ``signals.csv`` with ``output_chamber_pressure_kpa_n``,
``bc_pressure_kpa_n``, ``inlet_valve_n``, ``exhaust_valve_n`` as in ``hilbench valve-test``; the
temperatures and the supply are not on the bus), plus ``summary.json`` ``valve_test`` (per tested
bogie: per-pulse V2 step, hold sag, V1 jump, time to 90 % of supply) and the valve-test report
``report.html`` / ``valve_test.png``.
"""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path
from typing import Any

import numpy as np

from hilbench.control.layout import MODE_VALVE_TEST, PWM_VALVE_INLET, PWM_VALVE_NONE
from hilbench.runtime.bench import Bench
from hilbench.runtime.pc import S_BC, S_INLET, PcNode
from hilbench.runtime.session import RunSpec
from hilbench.sim import valve_test as vt
from hilbench.sim.outputs import SUMMARY_JSON, write_summary_json
from hilbench.units import P_ATM_PA

__all__ = ["PLOT_PNG", "REPORT_HTML", "finish_valve_session", "valve_test_spec", "valve_test_summary"]

REPORT_HTML = "report.html"
PLOT_PNG = "valve_test.png"


class ValveTestCommand:
    """Session time → (Mode ValveTest from the first pulse on, demand 0, not blended)."""

    def __init__(self, first_pulse_s: float, cycle_s: float) -> None:
        self.t_on = first_pulse_s + 0.5 * cycle_s

    def __call__(self, t_s: float) -> tuple[float, float, float]:
        return (float(MODE_VALVE_TEST) if t_s > self.t_on else 0.0), 0.0, 0.0


class ValveTestStop:
    """After each complete PWM period of the tested BCUs: stop when the lowest tested BC reached the level.

    Called at the end of cycle k (PC time t = (k+1)·c), when ``pc.status`` holds status k: BC at
    BCU time t and the valves over [t − c, t].  The periods count from the first inlet opening
    seen (the BCU's ``control.command_delay_s`` after the command); after the period end that
    reached the level one more cycle runs, so that its status is in the last row of the signals.
    """

    def __init__(self, sc: vt.ValveTestScenario, supply_kpa: float, cycle_s: float) -> None:
        self.sc = sc
        self.level_kpa = sc.stop_fraction_of_supply * supply_kpa
        self.cycle_s = cycle_s
        self.idx = [b - 1 for b in sc.bogies]
        self.t_charge: float | None = None
        self.next_end = 1
        self.stop_next = False

    def __call__(self, pc: PcNode) -> bool:
        if self.stop_next:
            return True
        t = pc.time_s
        if self.t_charge is None:
            if any(pc.status[i, S_INLET] >= 0.5 for i in self.idx):
                self.t_charge = t - self.cycle_s
            return False
        if t < self.t_charge + self.next_end * self.sc.period_s - 0.5 * self.cycle_s:
            return False
        self.next_end += 1
        self.stop_next = bool(min(pc.status[i, S_BC] for i in self.idx) >= self.level_kpa)
        return False


def valve_test_spec(sc: vt.ValveTestScenario, bench: Bench, *, scenario_file: str = "") -> RunSpec:
    cycle = bench.bus.cycle_s
    for name in ("period_s", "on_time_s", "first_pulse_s"):
        n = getattr(sc, name) / cycle
        if abs(n - round(n)) > 1e-9:
            from hilbench.errors import ConfigError

            raise ConfigError(
                f"{scenario_file or sc.name}: {name}: expected a multiple of the bus cycle "
                f"{cycle:g} s (the BCU times its PWM in cycles), got {getattr(sc, name):g}"
            )
    pwm = tuple(
        (sc.period_s, sc.on_time_s, float(PWM_VALVE_INLET if b in sc.bogies else PWM_VALVE_NONE)) for b in range(1, 7)
    )
    supply_kpa = (bench.ep.supply.initial_pressure_pa - P_ATM_PA) / 1000.0
    return RunSpec(
        name=sc.name,
        initial_speed_m_s=0.0,
        load_case="AW0",
        time_limit_s=sc.first_pulse_s + bench.control.demand.command_delay_s + sc.max_duration_s + 2 * cycle,
        brake_initiation_time_s=sc.first_pulse_s,
        command=ValveTestCommand(sc.first_pulse_s, cycle),
        mode="valve_test",
        valve_test=pwm,
        scenario_file=scenario_file,
        stop_at_standstill=False,
        stop_when=ValveTestStop(sc, supply_kpa, cycle),
    )


def valve_test_summary(
    names: tuple[str, ...], data: np.ndarray, sc: vt.ValveTestScenario, supply_kpa: float, cycle_s: float
) -> dict[str, Any]:
    """Per tested bogie, the figures of ``hilbench valve-test`` from session signals (one row per cycle)."""
    col = {n: data[:, i] for i, n in enumerate(names)}
    t = col["time_s"] - cycle_s  # the pressures of a row are those at the end of the previous cycle
    n_on = int(round(sc.on_time_s / cycle_s))
    n_period = int(round(sc.period_s / cycle_s))
    n_0_2 = min(int(round(0.2 / cycle_s)), n_period)
    out: dict[str, Any] = {
        "bogies": list(sc.bogies),
        "period_s": sc.period_s,
        "on_time_s": sc.on_time_s,
        "first_pulse_s": sc.first_pulse_s,
        "supply_pressure_kpa": supply_kpa,
        "time_base": "BCU time: session time - one bus cycle; time to 90 % from the first inlet opening",
        "per_bogie": {},
    }
    for b in sc.bogies:
        v1, v2, inlet = col[f"output_chamber_pressure_kpa_{b}"], col[f"bc_pressure_kpa_{b}"], col[f"inlet_valve_{b}"]
        on = inlet >= 0.5
        edges = [i - 1 for i in range(1, on.size) if on[i] and not on[i - 1]]
        complete = [i0 for i0 in edges if i0 + n_period < t.size]
        pulses = [vt.pulse_figures(t, v1, v2, i0, n_on, n_period, n_0_2) for i0 in complete]
        t_charge = float(t[edges[0]]) if edges else None
        out["per_bogie"][str(b)] = {
            "first_charge_s": t_charge,
            "n_pulses": len(pulses),
            "final_bc_pressure_kpa": float(v2[-1]) if v2.size else None,
            "time_to_90pct_supply_s": None
            if t_charge is None
            else vt.time_to_fraction_s(t, v2, vt.SUPPLY_FRACTION_REPORTED * supply_kpa, t_charge),
            "pulses": pulses,
        }
    charges = [d["first_charge_s"] for d in out["per_bogie"].values() if d["first_charge_s"] is not None]
    out["first_charge_s"] = min(charges) if charges else None  # BCU time of the first inlet opening
    return out


def finish_valve_session(
    out: Path, names: tuple[str, ...], data: np.ndarray, sc: vt.ValveTestScenario, bench: Bench
) -> dict[str, Any]:
    """Add ``valve_test`` to summary.json, write the valve-test report; returns the summary."""
    path = out / SUMMARY_JSON
    summary: dict[str, Any] = json.loads(path.read_text(encoding="utf-8"))
    supply_kpa = (bench.ep.supply.initial_pressure_pa - P_ATM_PA) / 1000.0
    summary["valve_test"] = valve_test_summary(names, data, sc, supply_kpa, bench.bus.cycle_s)
    summary["mode"] = "valve_test"
    write_summary_json(path, summary)
    png: bytes = _plot(names, data, sc, bench.bus.cycle_s)
    (out / PLOT_PNG).write_bytes(png)
    (out / REPORT_HTML).write_text(_page(summary, png), encoding="utf-8")
    return summary


def _plot(names: tuple[str, ...], data: np.ndarray, sc: vt.ValveTestScenario, cycle_s: float) -> bytes:
    from matplotlib.figure import Figure

    from hilbench.report.plots import png_bytes

    col = {n: data[:, i] for i, n in enumerate(names)}
    t = col["time_s"] - cycle_s
    fig = Figure(figsize=(11, 5.5), constrained_layout=True)
    ax = fig.subplots()
    for b in sc.bogies:
        ax.plot(t, col[f"output_chamber_pressure_kpa_{b}"], lw=0.9, label=f"V1 output chamber, bogie {b}")
        ax.plot(t, col[f"bc_pressure_kpa_{b}"], lw=1.4, label=f"V2 brake cylinder, bogie {b}")
    b0 = sc.bogies[0]
    top = float(np.nanmax(col[f"output_chamber_pressure_kpa_{b0}"])) if t.size else 1.0
    ax.fill_between(t, 0, col[f"inlet_valve_{b0}"] * top, step="pre", color="0.9", label="inlet valve (status)")
    ax.set_xlabel("BCU time [s]")
    ax.set_ylabel("pressure [kPa(g)]")
    ax.set_title(
        f"PWM valve test over CAN {sc.name}: period {sc.period_s:g} s, charge {sc.on_time_s:g} s, "
        f"bogies {', '.join(map(str, sc.bogies))}"
    )
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    return png_bytes(fig)


def _page(summary: dict[str, Any], png: bytes) -> str:
    from hilbench.report.html import CSS

    e = html.escape
    vt_s = summary["valve_test"]
    parts = [
        f"<h1>Valve test over CAN — {e(str(summary.get('scenario')))}</h1>",
        f"<div class='banner {'pass' if summary.get('verdict') == 'pass' else 'fail'}'>"
        f"session {e(str(summary.get('verdict')))}; complete: {e(str(summary.get('complete')))}</div>",
        "<table>"
        + "".join(
            f"<tr><th>{e(k)}</th><td>{e(str(v))}</td></tr>"
            for k, v in [
                ("session", summary.get("session")),
                ("bus", f"{summary['bus']['interface']}:{summary['bus']['channel']}"),
                ("emulated BCUs", ", ".join(summary["bus"]["emulated"]) or "none"),
                (
                    "PWM",
                    f"period {vt_s['period_s']:g} s, charge {vt_s['on_time_s']:g} s, first pulse "
                    f"{vt_s['first_pulse_s']:g} s",
                ),
                ("supply (config)", f"{vt_s['supply_pressure_kpa']:.1f} kPa(g)"),
                ("time base", vt_s["time_base"]),
                ("config hash", summary.get("config_hash")),
            ]
        )
        + "</table>",
        f"<figure><img alt='V1 and V2' src='data:image/png;base64,{base64.b64encode(png).decode()}'>"
        "<figcaption>V1 and V2 per tested bogie from BCUn_Status, inlet valve state</figcaption></figure>",
    ]
    for b, d in vt_s["per_bogie"].items():
        t90 = d["time_to_90pct_supply_s"]
        parts.append(
            f"<h2>Bogie {e(b)}: {d['n_pulses']} pulses, final BC {d['final_bc_pressure_kpa']:.1f} kPa(g), "
            f"90 % of supply after {'n/a' if t90 is None else f'{t90:.2f} s'}</h2>"
        )
        parts.append(
            "<table><tr><th>pulse</th><th>start s</th><th>V2 start kPa</th><th>V2 step kPa</th>"
            "<th>hold sag kPa</th><th>V1 peak kPa</th><th>V1 jump kPa</th><th>V1 at 0.2 s kPa</th></tr>"
            + "".join(
                f"<tr><td>{i + 1}</td>"
                + "".join(
                    f"<td class=num>{p[k]:.{n}f}</td>"
                    for k, n in (
                        ("start_s", 2),
                        ("v2_start_kpa", 1),
                        ("v2_step_kpa", 1),
                        ("hold_decay_kpa", 1),
                        ("v1_peak_kpa", 1),
                        ("v1_jump_kpa", 1),
                        ("v1_at_0_2_s_kpa", 1),
                    )
                )
                + "</tr>"
                for i, p in enumerate(d["pulses"])
            )
            + "</table>"
        )
    return (
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>Valve test</title><style>{CSS}</style>"
        f"</head><body>{''.join(parts)}</body></html>\n"
    )
