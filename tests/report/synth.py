"""Synthetic session folders with closed-form signals and independently known answers.

The stop: coast at v0 until the command at t0, deceleration 0 for a dead time ``ta``,
a linear ramp to ``a_f`` over ``tr``, then constant to standstill.  Speed and distance
are the exact integrals (sampled, not integrated numerically).  BC pressure of bogie b:
0 until t0 + delay_b, linear ramp to p_f_b over ramp_b, plateau with a sinusoidal PWM
ripple of amplitude ``ripple_kpa`` (period 0.08 s, sampled at its peaks); optional
release after standstill as a linear fall over ``fall_s``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

DT = 0.01


@dataclass
class Stop:
    v0: float = 20.0
    t0: float = 1.0
    ta: float = 0.3
    tr: float = 1.2
    a_f: float = 1.0
    t_end: float = 40.0
    delays: tuple[float, ...] = (0.2, 0.25, 0.3, 0.35, 0.4, 0.45)
    ramps: tuple[float, ...] = (1.0, 1.0, 1.1, 1.1, 1.2, 1.2)
    p_final: tuple[float, ...] = (300.0, 300.0, 320.0, 320.0, 300.0, 300.0)
    target_offset: tuple[float, ...] = (3.0, 3.0, -4.0, -4.0, 0.0, 0.0)
    ripple_kpa: float = 4.0
    release_after_stop_s: float | None = None
    fall_s: float = 1.0
    mode: str = "service"
    load_case: str = "AW2"
    scenario: str = "synthetic_stop"
    extra_summary: dict[str, object] = field(default_factory=dict)

    # ---- closed-form answers ------------------------------------------------------------------
    @property
    def t_ramp_end(self) -> float:
        return self.t0 + self.ta + self.tr

    @property
    def v_ramp_end(self) -> float:
        return self.v0 - 0.5 * self.a_f * self.tr

    @property
    def stopping_time(self) -> float:
        return self.ta + self.tr + self.v_ramp_end / self.a_f

    @property
    def stopping_distance(self) -> float:
        return (
            self.v0 * self.ta + self.v0 * self.tr - self.a_f * self.tr**2 / 6.0 + self.v_ramp_end**2 / (2.0 * self.a_f)
        )

    @property
    def t_e(self) -> float:  # t_a + t_b/2 = (ta + 0.1 tr) + 0.4 tr
        return self.ta + 0.5 * self.tr

    @property
    def t_stop(self) -> float:
        return self.t0 + self.stopping_time

    @property
    def t_release(self) -> float | None:
        return None if self.release_after_stop_s is None else self.t_stop + self.release_after_stop_s

    # ---- signals ----------------------------------------------------------------------------
    def kinematics(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        d = np.zeros_like(t)
        v = np.full_like(t, self.v0)
        x = self.v0 * t
        t1, t2, ts = self.t0 + self.ta, self.t_ramp_end, self.t_stop
        x1 = self.v0 * t1
        r = (t > t1) & (t <= t2)
        tau = t[r] - t1
        d[r] = self.a_f * tau / self.tr
        v[r] = self.v0 - 0.5 * self.a_f * tau**2 / self.tr
        x[r] = x1 + self.v0 * tau - self.a_f * tau**3 / (6.0 * self.tr)
        x2 = x1 + self.v0 * self.tr - self.a_f * self.tr**2 / 6.0
        c = (t > t2) & (t <= ts)
        tau = t[c] - t2
        d[c] = self.a_f
        v[c] = self.v_ramp_end - self.a_f * tau
        x[c] = x2 + self.v_ramp_end * tau - 0.5 * self.a_f * tau**2
        s_end = x2 + self.v_ramp_end**2 / (2 * self.a_f)
        after = t > ts
        d[after], v[after], x[after] = 0.0, 0.0, s_end
        return v, x, -d

    def bc(self, t: np.ndarray, b: int) -> np.ndarray:
        start = self.t0 + self.delays[b]
        end = start + self.ramps[b]
        pf = self.p_final[b]
        p = np.zeros_like(t)
        r = (t > start) & (t <= end)
        p[r] = pf * (t[r] - start) / self.ramps[b]
        plateau_end = self.t_release if self.t_release is not None else math.inf
        h = (t > end) & (t <= plateau_end)
        p[h] = pf + self.ripple_kpa * np.sin(2 * np.pi * (t[h] - end) / 0.08)
        if self.t_release is not None:
            p_r = pf + self.ripple_kpa * math.sin(2 * math.pi * (self.t_release - end) / 0.08)
            f = t > self.t_release
            p[f] = np.maximum(0.0, p_r * (1.0 - (t[f] - self.t_release) / self.fall_s))
        return p

    def columns(self) -> dict[str, np.ndarray]:
        t = np.round(np.arange(0.0, self.t_end + DT / 2, DT), 10)
        v, x, a = self.kinematics(t)
        demand = np.where(t >= self.t0 - 1e-9, self.a_f, 0.0)
        if self.t_release is not None:
            demand[t >= self.t_release - 1e-9] = 0.0
        cols: dict[str, np.ndarray] = {"time_s": t, "speed_m_s": v, "distance_m": x, "accel_m_s2": a}
        for b in range(6):
            p = self.bc(t, b)
            cols[f"bc_pressure_kpa_{b + 1}"] = p
            cols[f"output_chamber_pressure_kpa_{b + 1}"] = np.interp(t + 0.05, t, p)
            cols[f"bc_target_kpa_{b + 1}"] = np.where(demand > 0, self.p_final[b] + self.target_offset[b], 0.0)
            cols[f"inlet_valve_{b + 1}"] = (np.diff(p, prepend=0.0) > 1.0).astype(float)
            cols[f"exhaust_valve_{b + 1}"] = (np.diff(p, prepend=0.0) < -1.0).astype(float)
            cols[f"wsp_active_{b + 1}"] = np.zeros_like(t)
        for k in range(3):
            cols[f"ebrake_force_kn_{k + 1}"] = np.zeros_like(t)
            cols[f"ebrake_demand_kn_{k + 1}"] = np.zeros_like(t)
        for i in range(12):
            cols[f"axle_load_kn_{i + 1}"] = 110.0 + (6 - i) * 0.8 * (-a)
            cols[f"wheel_slip_{i + 1}"] = np.zeros_like(t)
        cols["brake_demand_m_s2"] = demand
        return cols

    def summary(self) -> dict[str, object]:
        s: dict[str, object] = {
            "initial_speed_m_s": self.v0,
            "stopping_distance_m": self.stopping_distance,
            "stopping_time_s": self.stopping_time,
            "mean_deceleration_m_s2": self.v0**2 / (2 * self.stopping_distance),
            "equivalent_response_time_s": self.t_e,
            "max_jerk_m_s3": self.a_f / self.tr,
            "brake_initiation_time_s": self.t0,
            "load_case": self.load_case,
            "mode": self.mode,
            "scenario": self.scenario,
            "config_hash": "sha256:" + "ab" * 32,
            "hilbench_version": "0.1.0",
        }
        for b in range(6):
            s[f"bc_delay_time_s_{b + 1}"] = self.delays[b] + 0.1 * self.ramps[b]
            s[f"bc_build_up_time_s_{b + 1}"] = 0.8 * self.ramps[b]
        s.update(self.extra_summary)
        return s


def write_csv(path: Path, cols: dict[str, np.ndarray]) -> None:
    names = list(cols)
    data = np.column_stack([cols[n] for n in names])
    with path.open("w", encoding="utf-8") as f:
        f.write(",".join(names) + "\n")
        np.savetxt(f, data, delimiter=",", fmt="%.9g")


def write_session(d: Path, stop: Stop | None = None, *, timing: dict[str, object] | None = None) -> Stop:
    stop = stop or Stop()
    d.mkdir(parents=True, exist_ok=True)
    write_csv(d / "signals.csv", stop.columns())
    (d / "summary.json").write_text(json.dumps(stop.summary(), indent=1), encoding="utf-8")
    (d / "config.resolved.yaml").write_text("train: {formation: Mc-T-Mc}\n", encoding="utf-8")
    if timing is not None:
        (d / "timing.json").write_text(json.dumps(timing), encoding="utf-8")
    return stop
