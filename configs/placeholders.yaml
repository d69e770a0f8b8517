# Every [G] (guessed) parameter of hilbench, in one place, with its unit and source tag.
# [G] values are engineering estimates to calibrate (physics.md §4, §8.6); [C] marks a
# value that was calibrated in this project (see README "Calibration").
# Sections are merged into configs/default.yaml together with the sourced values.

ep_brake:
  # Bench EP unit (2 × 2 L rigid BCs).  [C] = calibrated here to the PWM valve test of
  # physics.md §2.3 (hilbench valve-test configs/scenarios/pwm_valve_test.yaml): V1 jumps to
  # ~600 kPa(g) within ~0.2 s while V2 is at 30–80 kPa(g); ~90 kPa per 0.4 s pulse; 8–12 kPa
  # sag per 1.2 s hold.  Start values were physics.md §2.3 (A_in 2.0, A_t 2.5, A_ex 2.5 mm,
  # C_d 0.8 for one 2 L BC), scaled for 4 L (areas ×2), then tuned on the test.
  supply:
    mode: recharged               #            [G] the bench reservoir is topped up from the compressor
    initial_pressure_pa: 900000.0 # Pa abs     [G] p_s = 900 kPa(abs), physics.md §2.3
    main_pipe_pressure_pa: 900000.0 # Pa abs   [G] main-reservoir pipe = p_s
    charging_choke:
      diameter_m: 0.003           # m          [G] charging choke + check valve
      discharge_coefficient: 0.8  # -          [G]
      critical_pressure_ratio: 0.5 # -         [G] sharp orifice b 0.3–0.5 (physics.md §2.1)
    wall_area_m2: 1.26            # m2         [G] 100 L cylinder Ø0.4 m × 0.8 m
    heat_transfer_w_m2k: 5.0      # W/(m2·K)   [G] natural convection, large vessel
  inlet_valve:
    orifice:
      diameter_m: 0.0028          # m          [C] from 2.0 mm × √2 (4 L); V1 plateau/step tuned
      discharge_coefficient: 0.8  # -          [G] physics.md §2.3
      critical_pressure_ratio: 0.5 # -         [G]
    dead_time_s: 0.010            # s          [G] 5–20 ms (physics.md §2.3)
    ramp_time_constant_s: 0.005   # s          [G] τ_v 3–10 ms
  exhaust_valve:
    orifice:
      diameter_m: 0.0035          # m          [G] 2.5 mm × √2 for 4 L (not yet compared with a bench release)
      discharge_coefficient: 0.8  # -          [G]
      critical_pressure_ratio: 0.5 # -         [G]
    dead_time_s: 0.010            # s          [G]
    ramp_time_constant_s: 0.005   # s          [G]
  output_chamber:
    volume_m3: 0.0001             # m3         [G] V1 = 0.1 L (physics.md §2.3)
    wall_area_m2: 0.015           # m2         [G] valve-block passages
    heat_transfer_w_m2k: 20.0     # W/(m2·K)   [G]
  tube:
    diameter_m: 0.00285           # m          [C] from 2.5 mm × √2; sets the V1 jump (~600 kPa(g))
    discharge_coefficient: 0.8    # -          [G]
    critical_pressure_ratio: 0.5  # -          [G]
  brake_cylinder:
    wall_area_m2: 0.08            # m2         [C] per 2 L BC (geometric ≈ 0.08–0.09); with h sets the hold sag
    heat_transfer_w_m2k: 18.0     # W/(m2·K)   [C] h ≈ 20 (physics.md §2.2); 8–12 kPa sag per 1.2 s hold
    piston:                       #            used only with brake_cylinder.mode: vehicle (§2.4)
      dead_volume_m3: 0.0005      # m3         [G]
      piston_area_m2: 0.0324      # m2         [G] 8" (203 mm) BC
      return_spring_preload_n: 1000.0 # N      [G] threshold ≈ 31 kPa (20–50 kPa)
      return_spring_stiffness_n_m: 20000.0 # N/m [G]
      slack_stroke_m: 0.010       # m          [G] 5–15 mm
  ambient_temperature_k: 293.15   # K          [G] bench room; also the wall temperature
