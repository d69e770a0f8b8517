"""Regenerate the [C] values of the brake-force chain and the blending from the field stops.

Reading of the reference field stops (physics.md §5.1, [S1]): both commanded at full service
B7 [G], load AW0 [G].

* Pure air, 43 km/h (configs/scenarios/pure_air_43kmh.yaml): the trailer cylinder pressure
  recorded (≈ 300 kPa(g)) is what the BCU commanded from its sheet; the stopping distance
  (111 m, v0²/2s = 0.64 m/s²) is what the train delivered.  Fitted together, bounded least
  squares (scipy.optimize.least_squares, trust-region reflective):
    - control.bcu_sheet.car_types.*.rigging.lever_ratio_efficiency  (sheet i_r·η_r) → 300 kPa(g)
    - train.car_types.*.brake.friction_level                        (plant μ_s level) → 111 m
  The two are separable: the commanded pressure depends on the sheet alone, the distance on
  the commanded pressure times the plant's gain.  Distance and v0²/2s are one datum.
* Blended, 45 km/h (configs/scenarios/ep_compound_45kmh.yaml): only the recorded trailer
  pressure at speed (≈ 160 kPa(g)) is used, to fit control.blending.trailer_cover_fraction.
  The blended stop's distance and deceleration are never fitted: they are printed as the
  model's prediction.

Usage: ``.venv/bin/python scripts/calibrate_field_stop.py [--write]``; ``--write`` puts the
fitted values into configs/placeholders.yaml (the lines tagged [C]).  Takes a few minutes
(each evaluation is one closed-loop stop).
"""

from __future__ import annotations

import argparse
import dataclasses
import re
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hilbench.sim.closed_loop import ClosedLoopRun  # noqa: E402 (after the sys.path insert)
from hilbench.sim.scenario import load_scenario  # noqa: E402 (after the sys.path insert)
from hilbench.sim.summary import summarize  # noqa: E402 (after the sys.path insert)
from hilbench.system import SystemParams, load_system  # noqa: E402 (after the sys.path insert)

SCEN = ROOT / "configs" / "scenarios"
PLACEHOLDERS = ROOT / "configs" / "placeholders.yaml"

FIELD_DISTANCE_M = 111.0  # [S1] pure air, 43 km/h
FIELD_TRAILER_KPA_G = 300.0  # [S1] pure air, trailer BC
FIELD_BLENDED_AT_SPEED_KPA_G = 160.0  # [S1] blended, trailer BC while the electric brake acts


def with_values(
    system: SystemParams, *, sheet_ie: float | None = None, mu_level: float | None = None, cover: float | None = None
) -> SystemParams:
    """``system`` with the sheet's i_r·η_r, the plant's μ level and the trailer cover replaced
    (every car type alike)."""
    control, train = system.control, system.train
    if sheet_ie is not None:
        sheet = control.bcu_sheet
        cars = {
            k: dataclasses.replace(c, rigging=dataclasses.replace(c.rigging, lever_ratio_efficiency=sheet_ie))
            for k, c in sheet.car_types.items()
        }
        control = dataclasses.replace(control, bcu_sheet=dataclasses.replace(sheet, car_types=cars))
    if cover is not None:
        control = dataclasses.replace(
            control, blending=dataclasses.replace(control.blending, trailer_cover_fraction=cover)
        )
    if mu_level is not None:
        cars_t = {
            k: dataclasses.replace(c, brake=dataclasses.replace(c.brake, friction_level=mu_level))
            for k, c in train.car_types.items()
        }
        train = dataclasses.replace(train, car_types=cars_t)
    return dataclasses.replace(system, control=control, train=train)


def trailer_kpa_g(rec, t0: float, mask_fn) -> float:  # type: ignore[no-untyped-def]
    """Median trailer BC pressure (bogies 3, 4) in kPa(g) over the rows ``mask_fn`` selects."""
    t = rec.column("time_s")
    bc = 0.5 * (rec.column("bc_pressure_kpa_3") + rec.column("bc_pressure_kpa_4"))
    return float(np.median(bc[mask_fn(t - t0, rec)]))


def run(scenario_name: str, system: SystemParams):  # type: ignore[no-untyped-def]
    sc = load_scenario(SCEN / f"{scenario_name}.yaml")
    r = ClosedLoopRun(sc, system)
    r.run()
    rec = r.recording()
    return rec, summarize(rec), sc.brake_initiation_time_s


def pure_air(system: SystemParams) -> tuple[float, float, float]:
    """(trailer plateau kPa(g), distance m, v0²/2s m/s²) of the pure-air stop.  Plateau: from
    4 s after initiation to 1 s before the stop (the window of the calibration check)."""
    rec, s, t0 = run("pure_air_43kmh", system)
    t_stop = s["stopping_time_s"]
    plateau = trailer_kpa_g(rec, t0, lambda t, _: (t >= 4.0) & (t <= t_stop - 1.0))
    return plateau, s["stopping_distance_m"], s["mean_deceleration_m_s2"]


def blended(system: SystemParams) -> tuple[float, float, float, float]:
    """(trailer kPa(g) at 15–35 km/h, after the fade 0.3–2.5 km/h, distance m, v0²/2s m/s²)."""
    rec, s, t0 = run("ep_compound_45kmh", system)
    v = rec.column("speed_m_s") * 3.6
    at_speed = trailer_kpa_g(rec, t0, lambda t, _: (t >= 4.0) & (v > 15.0) & (v < 35.0))
    faded = trailer_kpa_g(rec, t0, lambda t, _: (t >= 4.0) & (v < 2.5) & (v > 0.3))
    return at_speed, faded, s["stopping_distance_m"], s["mean_deceleration_m_s2"]


def fit_pure_air(system: SystemParams) -> tuple[float, float, object]:
    def residuals(x: np.ndarray) -> np.ndarray:
        plateau, dist, _ = pure_air(with_values(system, sheet_ie=x[0], mu_level=x[1]))
        print(
            f"  i_r·η_r(sheet) = {x[0]:.4f}, μ level = {x[1]:.4f}: trailer {plateau:.1f} kPa(g), {dist:.2f} m",
            flush=True,
        )
        return np.array(
            [(plateau - FIELD_TRAILER_KPA_G) / FIELD_TRAILER_KPA_G, (dist - FIELD_DISTANCE_M) / FIELD_DISTANCE_M]
        )

    x0 = np.array(
        [
            system.control.bcu_sheet.car_types["T"].rigging.lever_ratio_efficiency,
            system.train.car_types["T"].brake.friction_level,
        ]
    )
    # a relative step of 1 %: the plateau median moves in valve-pulse steps of ~1 kPa
    res = least_squares(
        residuals, x0, bounds=([1.0, 0.5], [2.5, 1.3]), method="trf", diff_step=0.01, xtol=1e-4, ftol=1e-4, max_nfev=30
    )
    return float(res.x[0]), float(res.x[1]), res


def fit_cover(system: SystemParams) -> tuple[float, object]:
    def residuals(x: np.ndarray) -> np.ndarray:
        at_speed, *_ = blended(with_values(system, cover=x[0]))
        print(f"  trailer_cover_fraction = {x[0]:.4f}: trailer at speed {at_speed:.1f} kPa(g)", flush=True)
        return np.array([(at_speed - FIELD_BLENDED_AT_SPEED_KPA_G) / FIELD_BLENDED_AT_SPEED_KPA_G])

    x0 = np.array([system.control.blending.trailer_cover_fraction])
    res = least_squares(
        residuals, x0, bounds=([0.0], [1.0]), method="trf", diff_step=0.02, xtol=1e-3, ftol=1e-3, max_nfev=15
    )
    return float(res.x[0]), res


def write(sheet_ie: float, mu_level: float, cover: float) -> None:
    text = PLACEHOLDERS.read_text(encoding="utf-8")
    subs = [
        (r"(lever_ratio_efficiency: )[0-9.]+", f"{sheet_ie:.3f}"),
        (r"(friction_level: )[0-9.]+", f"{mu_level:.3f}"),
        (r"(trailer_cover_fraction: )[0-9.]+", f"{cover:.3f}"),
    ]
    for pattern, value in subs:
        text, n = re.subn(pattern, lambda m, v=value: m.group(1) + v, text)
        if n == 0:
            raise SystemExit(f"{PLACEHOLDERS}: no line matches {pattern!r}")
    PLACEHOLDERS.write_text(text, encoding="utf-8")
    print(f"wrote {PLACEHOLDERS}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--write", action="store_true", help="write the fitted values into configs/placeholders.yaml")
    args = ap.parse_args()
    system = load_system(ROOT / "configs" / "vehicle.yaml")
    print("pure-air field stop: sheet i_r·η_r → 300 kPa(g), plant μ level → 111 m")
    sheet_ie, mu_level, res = fit_pure_air(system)
    system = with_values(system, sheet_ie=sheet_ie, mu_level=mu_level)
    plateau, dist, decel = pure_air(system)
    print(
        f"fitted: sheet i_r·η_r = {sheet_ie:.3f}, plant μ level = {mu_level:.3f} "
        f"({res.nfev} evaluations, {res.message})"
    )
    print(f"calibration check: trailer {plateau:.1f} kPa(g) (300), {dist:.1f} m (111), {decel:.3f} m/s² (0.64)")
    print("blended field stop: control.blending.trailer_cover_fraction → 160 kPa(g) at speed")
    cover, res_c = fit_cover(system)
    system = with_values(system, cover=cover)
    at_speed, faded, b_dist, b_decel = blended(system)
    print(f"fitted: trailer_cover_fraction = {cover:.3f} ({res_c.nfev} evaluations)")
    print(
        f"blended stop, PREDICTION (not fitted): {b_dist:.1f} m, {b_decel:.3f} m/s² (v0²/2s); "
        f"trailer {at_speed:.0f} kPa(g) at speed (fitted), {faded:.0f} kPa(g) after the fade (record ≈ 320)"
    )
    if args.write:
        write(sheet_ie, mu_level, cover)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
