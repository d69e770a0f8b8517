# Section file merged by configs/default.yaml (see README "Configuration").
# Three-car B-type metro unit Mc–T–Mc: sourced values ([S#] / [M], physics.md §4, §7).
# Every [G] (guessed) train value is in placeholders.yaml under `train:`.
# Units are in the key names; "[S7 d]" = derived from [S7] figures (noted inline).
train:
  formation: [Mc, T, Mc]            # car 1..3 front to rear
  car_types:
    T:
      motored: false
      body:
        aw0: {mass_kg: 22000.0}                          # [S7] car body AW0 (T)
        aw2: {mass_kg: 35800.0, pitch_inertia_kg_m2: 1.20e+6}   # [S7 d] 22 t + (44.8 − 31) t payload; J [S7]
        aw3: {mass_kg: 41400.0, pitch_inertia_kg_m2: 1.45e+6}   # [S7] body AW3 (T); J [S7]
      bogie:
        frame_mass_kg: 2560.0                # [S7]
        frame_pitch_inertia_kg_m2: 1750.0    # [S7]
        half_wheelbase_m: 1.1                # [M] lb (2.2 m wheelbase)
        wheelset_mass_kg: 1420.0             # [S7]
        wheelset_spin_inertia_kg_m2: 96.0    # [S7]
        wheel_radius_m: 0.42                 # [M] 840 mm new wheel
      geometry:
        bogie_half_distance_m: 6.3           # [M] Lc (12.6 m bogie centres)
        coupler_height_m: 0.72               # [M] Hcp
      primary:
        long_stiffness_n_m: 6.6e+6            # [S7] per axle box (T)
        vert_stiffness_n_m: 1.7e+6            # [S7] per axle box
        vert_damping_n_s_m: 19.6e+3           # [S8] per axle box
        boxes_per_wheelset: 2                # [M]
      secondary:
        air_springs_per_bogie: 2             # [M]
        air_spring_shear_stiffness_n_m: 0.21e+6   # [S7] per air spring
    Mc:
      motored: true
      body:
        aw0: {mass_kg: 22400.0}                          # [S7] car body AW0 (M)
        aw2: {mass_kg: 37400.0, pitch_inertia_kg_m2: 1.20e+6}   # [S7 d] 22.4 t + (48 − 33) t payload; J [S7]
        aw3: {mass_kg: 43100.0, pitch_inertia_kg_m2: 1.45e+6}   # [S7] body AW3 (M); J [S7]
      bogie:
        frame_mass_kg: 3420.0                # [S7]
        frame_pitch_inertia_kg_m2: 1850.0    # [S7]
        half_wheelbase_m: 1.1                # [M]
        wheelset_mass_kg: 1540.0             # [S7]
        wheelset_spin_inertia_kg_m2: 104.0   # [S7]
        wheel_radius_m: 0.42                 # [M]
      geometry:
        bogie_half_distance_m: 6.3           # [M]
        coupler_height_m: 0.72               # [M]
      primary:
        long_stiffness_n_m: 10.6e+6           # [S7] per axle box (M)
        vert_stiffness_n_m: 1.7e+6            # [S7]
        vert_damping_n_s_m: 19.6e+3           # [S8]
        boxes_per_wheelset: 2                # [M]
      secondary:
        air_springs_per_bogie: 2             # [M]
        air_spring_shear_stiffness_n_m: 0.21e+6   # [S7]
      drive:
        gear_ratio: 6.79                     # [S12]
  adhesion:
    dry_scale: 1.0                           # [S11] Curtius–Kniffler as published (dry)
    polach_a: 0.4                            # [M] Polach μ_k = μ0[(1−A)e^(−B v_s) + A]
    polach_b_s_m: 0.4                        # [M] (0.2–0.6 s/m)
