"""Train parameters: the default config loads, unphysical values are refused with their key path,
and the packed model starts in static equilibrium (loads, load-weighing signal)."""

from __future__ import annotations

import numpy as np
import pytest
from train_support import car_masses, default_params, pack, static_axle_load

from hilbench.config.loader import load_section
from hilbench.errors import ConfigError
from hilbench.paths import DEFAULT_CONFIG
from hilbench.physics import train as tr
from hilbench.physics.train_params import Track, TrainParams
from hilbench.units import G_M_S2, P_ATM_PA


def test_default_formation_and_car_types():
    params = default_params()
    assert params.formation == ("Mc", "T", "Mc")
    assert [params.car(k).motored for k in range(3)] == [True, False, True]
    for k in range(3):
        masses = [getattr(params.car(k).body, c).mass_kg for c in ("aw0", "aw1", "aw2", "aw3")]
        assert masses == sorted(masses)
        # max axle load 14 t at AW3 (physics.md §4, [S10])
        assert static_axle_load(params.car(k), "AW3") / G_M_S2 <= 14_100.0


def override(tmp_path, yaml_text):
    f = tmp_path / "cfg.yaml"
    f.write_text(f"extends: {DEFAULT_CONFIG}\ntrain:\n{yaml_text}")
    return f


@pytest.mark.parametrize(
    "yaml_text, message",
    [
        (
            "  car_types:\n    T:\n      body:\n        aw0: {mass_kg: -1000.0}\n",
            "train.car_types.T.body.aw0.mass_kg: expected a value > 0 kg, got -1000.0",
        ),
        (
            "  car_types:\n    Mc:\n      bogie: {half_wheelbase_m: 0.0}\n",
            "train.car_types.Mc.bogie.half_wheelbase_m: expected a value > 0 m, got 0.0",
        ),
        (
            "  car_types:\n    T:\n      geometry: {bogie_half_distance_m: 1.0}\n",
            "train.car_types.T: geometry.bogie_half_distance_m: expected > bogie.half_wheelbase_m (1.1 m), got 1",
        ),
        (
            "  car_types:\n    T:\n      body:\n        aw3: {mass_kg: 20000.0}\n",
            "train.car_types.T.body: aw3.mass_kg: expected >= aw2.mass_kg (35800 kg), got 20000",
        ),
        (
            "  car_types:\n    Mc:\n      electric_brake: {fade_end_speed_kmh: 12.0}\n",
            "train.car_types.Mc.electric_brake: fade_end_speed_kmh: expected <= fade_start_speed_kmh (10), got 12",
        ),
        (
            "  car_types:\n    Mc:\n      brake: {friction_coefficient: [0.3, 0.3]}\n",
            "train.car_types.Mc.brake: friction_coefficient: expected 4 values (one per friction_speed_kmh), got 2",
        ),
        ("  formation: [Mc, X, Mc]\n", "train: formation[1]: unknown car type 'X' (expected one of: T, Mc)"),
        ("  formation: [Mc, T]\n", "train: formation: expected 3 car types (front to rear), got 2"),
        (
            "  coupler: {stiffness_n_m: 1.0e+7, damping_n_s_m: -5.0}\n",
            "train.coupler.damping_n_s_m: expected a value >= 0 N·s/m, got -5.0",
        ),
        (
            "  car_types:\n    T:\n      motored: true\n",
            "train.car_types.T: motored: a motored car type needs 'drive' and 'electric_brake'",
        ),
        ("  adhesion: {wet_scale: 0.4, colour: red}\n", "train.adhesion.colour: unknown key"),
    ],
)
def test_unphysical_values_are_refused_with_the_key_path(tmp_path, yaml_text, message):
    f = override(tmp_path, yaml_text)
    with pytest.raises(ConfigError) as e:
        load_section(TrainParams, f, "train")
    assert str(e.value).startswith(f"{f}: {message}")


def test_packed_model_starts_in_static_equilibrium():
    params = default_params()
    for load_case in ("AW0", "AW3"):
        p = pack(params, load_case)
        x = tr.train_initial_state(p, 10.0)
        y = np.zeros(tr.N_Y)
        tr.train_step(x, p, np.full(6, P_ATM_PA), np.zeros(3), 1e-6, y)
        total = 0.0
        for k in range(3):
            car = params.car(k)
            mc, mb, mw = car_masses(car, load_case)
            m_car = mc + 2 * mb + 4 * mw
            total += m_car
            assert y[tr.Y_CAR_MASS0 + k] == pytest.approx(m_car)
            n_springs = 2 * car.secondary.air_springs_per_bogie
            p_as = P_ATM_PA + mc * G_M_S2 / (n_springs * car.secondary.air_spring_effective_area_m2)
            assert y[tr.Y_AIR_SPRING_P0 + k] == pytest.approx(p_as, rel=1e-9)
            assert tr.static_air_spring_pressure_pa(car, load_case) == pytest.approx(p_as, rel=1e-12)
            assert tr.car_mass_kg(car, load_case) == pytest.approx(m_car, rel=1e-12)
            for a in range(4 * k, 4 * k + 4):
                assert y[tr.Y_AXLE_LOAD0 + a] == pytest.approx(static_axle_load(car, load_case), rel=1e-9)
        assert np.sum(y[tr.Y_AXLE_LOAD0 : tr.Y_AXLE_LOAD0 + 12]) == pytest.approx(total * G_M_S2, rel=1e-12)


def test_state_length_and_dead_time_buffer():
    params = default_params()
    p = tr.pack_train(params, "AW0", Track(), step_s=0.001)
    eb = params.car(0).electric_brake
    assert int(p[tr.P_RING_CAP]) == round(eb.dead_time_s / 0.001) + 1
    assert tr.train_initial_state(p, 0.0).shape == (int(p[tr.P_N_X]),)
    with pytest.raises(ValueError, match="load_case"):
        tr.pack_train(params, "AW9", Track())
