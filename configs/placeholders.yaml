# Every [G] (guessed) parameter of hilbench, in one place, with its unit and source tag.
# [G] values are engineering estimates to calibrate (physics.md §4, §8.6); [C] marks a
# value that was calibrated in this project (see README "Calibration").
# Sections are merged into configs/default.yaml together with the sourced values.

ep_brake:
  # Bench EP unit (2 × 2 L rigid BCs).  [C] = calibrated here against the PWM valve test
  # of physics.md §2.3 (`hilbench valve-test configs/scenarios/pwm_valve_test.yaml`).
  # Start: physics.md §2.3 values for one 2 L BC (A_in 2.0, A_t 2.5, A_ex 2.5 mm, C_d 0.8,
  # V1 0.1 L, p_s 900 kPa abs) with areas ×2 for 4 L.  Order (physics.md §8.5):
  #  1. inlet Ø sets the per-pulse V2 step (~90 kPa), tube Ø sets the V1 plateau (~600 kPa(g)),
  #     which is the inlet/tube flow balance (inlet subsonic at r ≈ 0.78 with b = 0.5);
  #  2. the BC wall h·A sets the hold sag (8–12 kPa / 1.2 s): compression heating in V2 does
  #     most of it, V1 cooling barely matters.
  # Result: V1 588 kPa(g) at 0.2 s with V2 37 kPa(g); steps 92/87/85/82 kPa, then smaller
  # near supply; sag 8.4–12.2 kPa; 12 pulses to 95 % of supply.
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
    heat_transfer_w_m2k: 16.0     # W/(m2·K)   [C] h ≈ 20 (physics.md §2.2) → 16 for the 8–12 kPa sag
    piston:                       #            used only with brake_cylinder.mode: vehicle (§2.4)
      dead_volume_m3: 0.0005      # m3         [G]
      piston_area_m2: 0.0324      # m2         [G] 8" (203 mm) BC
      return_spring_preload_n: 1000.0 # N      [G] threshold ≈ 31 kPa (20–50 kPa)
      return_spring_stiffness_n_m: 20000.0 # N/m [G]
      slack_stroke_m: 0.010       # m          [G] 5–15 mm
  dump_valve:                     #            WSP dump valve at the cylinder(s): vents V2 straight to
                                  #            atmosphere while WSP dumps (metro dump valves vent a cylinder
                                  #            in 0.2–0.3 s [M], issue 10)
    orifice:
      diameter_m: 0.010           # m          [G] sized so the 4 vehicle cylinders (3.3 L) fall from
                                  #            330 to below 37 kPa(g) (zero force) in ≈ 0.25 s
      discharge_coefficient: 0.8  # -          [G]
      critical_pressure_ratio: 0.5 # -         [G]
    dead_time_s: 0.010            # s          [G] as the EP solenoids
    ramp_time_constant_s: 0.005   # s          [G]
  ambient_temperature_k: 293.15   # K          [G] bench room; also the wall temperature
  fail_safe:                      # the unit with its BCU silent: magnets de-energised → relay valve
                                  # fills the BC with the load-weighed emergency pressure (physics/ep_failsafe.py)
    pressure_aw0_kpa_g: 300.0     # kPa(g)     [G] variable-load valve output, empty car (≈ the BCU's AW0 emergency target)
    pressure_aw3_kpa_g: 450.0     # kPa(g)     [G] crush load (BC max, emergency AW3 400–450, physics.md §4)
    dead_time_s: 0.15             # s          [G] magnet drop-out + relay valve response
    time_constant_s: 0.40         # s          [G] relay valve fill; ~1 s to 90 % like an emergency application

train:
  # Three-car unit Mc–T–Mc; sourced values are in train_mc_t_mc.yaml.  Damping values
  # were chosen for realistic modal damping (stated per line; ζ from the §4 stiffnesses).
  car_types:
    T:
      body:
        aw0: {pitch_inertia_kg_m2: 0.90e+6, cg_height_m: 1.60}  # kg·m2, m [G] J scaled from AW2; Hc 1.5–1.7
        aw1: {mass_kg: 24500.0, pitch_inertia_kg_m2: 0.98e+6, cg_height_m: 1.62}  # kg, kg·m2, m [G] AW0 + ~42 seated × 60 kg
        aw2: {cg_height_m: 1.68}          # m          [G] Hc, payload above floor (1.10 m)
        aw3: {cg_height_m: 1.70}          # m          [G] Hc AW3 1.6–1.8
      bogie:
        frame_cg_height_m: 0.55           # m          [G] Hb 0.55–0.65
      geometry:
        traction_link_height_front_m: 0.20  # m        [G] Hbc 0.1–0.5; ≈8 % AW0 spread as in [S1]
        traction_link_height_rear_m: 0.20   # m        [G]
      primary:
        long_damping_n_s_m: 10.0e+3        # N·s/m      [G] per box; rubber-bush hysteresis, ζ ≈ 7 % (96 rad/s)
      secondary:
        air_spring_vert_stiffness_n_m: 0.35e+6  # N/m   [G] per spring (0.25–0.6); body bounce ≈ 1.3 Hz at AW0
        air_spring_effective_area_m2: 0.16     # m2    [G] per spring; AW0 ≈ 340, AW3 ≈ 630 kPa(g)
        vert_dampers_per_bogie: 2              # 1     [G]
        vert_damping_n_s_m: 20.0e+3             # N·s/m [G] per damper (10–40); body bounce ζ ≈ 23 %
        traction_rod_stiffness_n_m: 8.0e+6      # N/m   [G] 5–10 MN/m
        traction_rod_damping_n_s_m: 40.0e+3     # N·s/m [G] rod bushes; body–bogie longitudinal ζ ≈ 10 %
      brake:                                   # one tread brake unit per wheel; the plant's ACTUAL rigging
        bc_piston_area_m2: 0.0324         # m2         [G] 8" (203 mm) BC = ep_brake piston (checked at load)
        return_spring_force_n: 1200.0     # N          [G] at the working stroke = ep_brake piston preload 1000 N
                                          #              + 20 kN/m × 10 mm slack (checked at load); 37 kPa(g)
        lever_ratio: 1.5                  # 1          [G] i_r, top of 1.0–1.5 (physics.md §4 calibration example)
        lever_efficiency: 0.9             # 1          [G] η_r
        units_per_wheelset: 2             # 1          [G] 1 tread unit per wheel
        friction_speed_kmh: [0.0, 40.0, 80.0, 120.0]  # km/h [G] 40/80 km/h points are [S19]
        friction_coefficient: [0.33, 0.31, 0.29, 0.28]  # 1  [G] composite shoe; 0.31@40, 0.29@80 [S19]
        friction_level: 0.845               # 1          [C] actual μ_s ÷ table: fitted to the pure-air field stop
                                          #              (scripts/calibrate_field_stop.py, README Calibration)
    Mc:
      body:
        aw0: {pitch_inertia_kg_m2: 0.90e+6, cg_height_m: 1.60}  # kg·m2, m [G]
        aw1: {mass_kg: 24900.0, pitch_inertia_kg_m2: 0.98e+6, cg_height_m: 1.62}  # kg, kg·m2, m [G]
        aw2: {cg_height_m: 1.68}          # m          [G]
        aw3: {cg_height_m: 1.70}          # m          [G]
      bogie:
        frame_cg_height_m: 0.55           # m          [G]
      geometry:
        traction_link_height_front_m: 0.20  # m        [G]
        traction_link_height_rear_m: 0.20   # m        [G]
      primary:
        long_damping_n_s_m: 12.0e+3        # N·s/m      [G] per box, ζ ≈ 7 %
      secondary:
        air_spring_vert_stiffness_n_m: 0.35e+6  # N/m   [G]
        air_spring_effective_area_m2: 0.16     # m2    [G]
        vert_dampers_per_bogie: 2              # 1     [G]
        vert_damping_n_s_m: 20.0e+3             # N·s/m [G]
        traction_rod_stiffness_n_m: 8.0e+6      # N/m   [G]
        traction_rod_damping_n_s_m: 40.0e+3     # N·s/m [G]
      brake:                                   # the plant's ACTUAL rigging, as T
        bc_piston_area_m2: 0.0324         # m2         [G]
        return_spring_force_n: 1200.0     # N          [G] working stroke, as T
        lever_ratio: 1.5                  # 1          [G]
        lever_efficiency: 0.9             # 1          [G]
        units_per_wheelset: 2             # 1          [G]
        friction_speed_kmh: [0.0, 40.0, 80.0, 120.0]  # km/h [G] 40/80 km/h points are [S19]
        friction_coefficient: [0.33, 0.31, 0.29, 0.28]  # 1  [G]
        friction_level: 0.845               # 1          [C] same blocks as T (scripts/calibrate_field_stop.py)
      drive:
        rotor_inertia_kg_m2: 2.0          # kg·m2      [G] 1.5–2.5; J_eff = J_w + i_g²·J_rotor
      electric_brake:
        dead_time_s: 0.15                 # s          [G] 0.1–0.2 incl. TCU↔BCU bus cycle
        lag_s: 0.30                       # s          [G] 0.2–0.4
        max_force_n: 70.0e+3               # N          [G] per motor car at the rail (60–90 kN)
        max_power_w: 1.5e+6                # W          [G] per motor car (1.2–1.8 MW)
        fade_start_speed_kmh: 10.0        # km/h       [G] v_f1
        fade_end_speed_kmh: 3.0           # km/h       [G] v_f0
        achieved_per_reported: 1.0        # 1          [G] rail force ÷ the force the TCU reports (gear and
                                          #              estimation losses, "a few %" physics.md §5.1); the
                                          #              field stops cannot identify it
  coupler:
    stiffness_n_m: 10.0e+6                 # N/m        [G] draft gear 5–20 MN/m
    damping_n_s_m: 100.0e+3                # N·s/m      [G] 50–200; coupler mode ζ ≈ 12 %
  resistance:                             # whole unit, R = A + B·v + C·v² (v in m/s); A + B·v at the
                                          # wheelsets (frame reaction), C·v² on the bodies, 1/3 each [G]
    davis_a_n: 2000.0                     # N          [G] ≈ 20 N/t mechanical
    davis_b_n_s_m: 40.0                   # N·s/m      [G]
    davis_c_n_s2_m2: 6.0                  # N·s²/m²    [G] ≈ 2.9 kN at 80 km/h
  adhesion:
    wet_scale: 0.45                       # 1          [G] wet ≈ 0.15 → 0.10 (0 → 80 km/h)

control:
  # Brake-control logic (hilbench/control); physics.md §3.  Sourced values: control.yaml.
  cycle_s: 0.01                   # s      [G] controller cycle 10–20 ms (§3.7)
  demand:
    command_delay_s: 0.30         # s      [G] train-line transmission + BCU input decoding of the service
                                  #          command (0.2–0.5 s [G], middle); not fitted (the field stop cannot
                                  #          separate it from the friction level); emergency is not delayed
  load:
    rotating_mass_factor_trailer: 0.07  # 1 [G] 1+ρ ≈ 1.06–1.08 (§3.2)
    rotating_mass_factor_motor: 0.12    # 1 [G] 1+ρ ≈ 1.10–1.15 (§3.2)
    filter_s: 1.0                 # s      [G] air-spring signal filter (body pitch while braking)
    implausible_margin_kpa: 100.0 # kPa    [G] load signal outside AW0−m..AW3+m is a fault
    fallback_load: AW3            #        [G] mass assumed on a faulty load signal (safe stop)
  blending:
    design_adhesion: 0.16         # 1      [G] design braking adhesion 0.15–0.18 (§4)
    trailer_cover_fraction: 0.538 # 1      [G][C] fitted to the blended field stop's trailer ≈ 160 kPa(g) at
                                  #          speed (scripts/calibrate_field_stop.py); the stop itself is not fitted
    fade_start_kmh: 10.0          # km/h   [G] v_f1, as the electric brake's fade (§3.4)
    fade_end_kmh: 3.0             # km/h   [G] v_f0
    prefill_lead_time_s: 0.75     # s      [G] pre-fill 0.5–1 s before the fade (§3.4)
    prefill_margin_kpa: 0.0       # kPa    [G] pre-fill to the return-spring pressure (zero force)
    ebrake_dead_time_s: 0.15      # s      [G] TCU response the blending models: as train electric_brake (§1.6)
    ebrake_lag_s: 0.30            # s      [G] TCU first-order lag 0.2–0.4 (§1.6), as train electric_brake
    build_up_lag_s: 0.30          # s      [G] blended total rises like the TCU's own lag (jerk margin)
    air_response_time_s: 0.10     # s      [G] air predicts the electric force this far ahead (BC lag on a ramp)
    rate_filter_s: 0.05           # s      [G] filter of dW/dt for the request's lead (5 cycles)
  pressure:
    bc_max_kpa_g: 450.0           # kPa(g) [G] BC max, emergency AW3 400–450 (§4)
  valves:
    lap_band_kpa: 4.0             # kPa    [G] ε_h < ε (§3.7)
    error_band_kpa: 8.0           # kPa    [G] ε 5–10 (§3.7)
    pwm_period_s: 0.1             # s      [G] PWM period 50–200 ms (§3.7)
    min_pulse_s: 0.02             # s      [G] > valve dead time (ep_brake 10 ms)
    max_pulse_s: 1.5              # s      [G] V1 re-read at least this often while filling
    settle_s: 0.08                # s      [G] V1↔BC equalisation after closing (V1 0.1 L, 2.85 mm tube)
    settle_rate_kpa_s: 100.0      # kPa/s  [G] V1 settled once it moves slower (hold sag ≈ 10 kPa/s)
    settle_max_s: 0.4             # s      [G] longest wait for V1 to settle
    pulse_gain: 0.8               # 1      [G] approach the target from one side
    fill_rate_kpa_s: 220.0        # kPa/s  [G] bench: ~90 kPa per 0.4 s inlet pulse (ep_brake calibration)
    vent_rate_kpa_s: 150.0        # kPa/s  [G] bench: tube-limited vent ≈ 110–150 kPa/s at 100–250 kPa(g)
    valve_lag_s: 0.004            # s      [G] opening ramp (ep_brake τ 5 ms); dead time delays open and close alike
    rate_adapt_gain: 0.5          # 1      [G]
    release_band_kpa: 3.0         # kPa    [G]
    release_tail_s: 1.0           # s      [G] keep venting after V1 reads vented (V1 lags the BC)
    slack_fill_s: 0.0             # s      [G] rigid bench cylinders: no slack stroke (vehicle.yaml sets its own)
  wsp:
    speed_diff_abs_kmh: 2.5       # km/h   [G] Δv > 2–3 km/h + 5–10 % v_ref (§3.8)
    speed_diff_rel: 0.075         # 1      [G]
    slip_max: 0.12                # 1      [G] slip > 10–15 %
    wheel_decel_max_m_s2: 3.0     # m/s²   [G] 2.5–4
    reaccel_m_s2: 0.75            # m/s²   [G] re-acceleration > 0.5–1
    reapply_speed_diff_kmh: 1.5   # km/h   [G] Δv < 1–2 km/h
    reapply_pulse_s: 0.05         # s      [G] ≈ 10 kPa per pulse on the bench unit
    reapply_period_s: 0.2         # s      [G] ≈ 50 kPa/s re-application
    min_speed_kmh: 4.0            # km/h   [G] WSP inactive below 3–5 km/h
    ref_decel_limit_m_s2: 1.8     # m/s²   [G] 1.5 × a_emergency (§3.8)
    ref_accel_limit_m_s2: 1.5     # m/s²   [G]
    decel_filter_s: 0.02          # s      [G]
  fallback:
    stale_hold_s: 0.3             # s      [G] keep the last command for 0.3 s (30 cycles)
    stale_action: emergency       #        [G] then emergency
    latch_emergency: true         #        [G] until a valid release command
  valve_test:
    max_speed_kmh: 3.0            # km/h   [G] valve tests only at standstill
  bcu_sheet:
    # What the BCUs BELIEVE about the vehicle: design values of a parameter sheet, not the plant
    # (physics.md §5.1).  `hilbench check` prints per bogie plant gain ÷ sheet gain.
    ebrake_rail_per_reported: 1.0 # 1      [G] the TCU reports rail force (design)
    air_credit_fraction: 0.7      # 1      [G] low end of the blocks' μ band ÷ nominal: the emergency
                                  #          hand-over counts only this share of the sheet's air force
    car_types:
      T:
        motored: false
        mass_aw0_kg: 31000.0      # kg     [S7] trailer car mass AW0 (the plant's parts sum to 32.8 t)
        mass_aw3_kg: 50400.0      # kg     [S7] trailer car mass AW3
        air_spring_aw0_kpa_g: 340.0 # kPa(g) [G] load-weighing point AW0 (22 t body on 4 × 0.16 m²)
        air_spring_aw3_kpa_g: 630.0 # kPa(g) [G] load-weighing point AW3 (41.4 t body)
        rigging:
          piston_area_m2: 0.0324  # m2     [G] 8" (203 mm) BC, design
          return_spring_n: 1200.0 # N      [G] at the working stroke (design spring 1000 N + 20 kN/m × 10 mm)
          lever_ratio_efficiency: 1.505 # 1 [C] i_r·η_r: fitted so the BCU commands the recorded 300 kPa(g)
                                  #          on the trailer at B7, AW0 (scripts/calibrate_field_stop.py)
          shoe_mu: 0.31           # 1      [S19] nominal composite-block μ at 40 km/h
          shoe_mu_speed_kmh: 40.0 # km/h   [S19]
          shoe_mu_slope_per_kmh: -0.0005 # 1/(km/h) [S19] 0.31 @ 40 → 0.29 @ 80 km/h
          brake_radius_m: 0.42    # m      [M] tread brake: Rbr = Rw, 840 mm new wheel
          wheel_radius_m: 0.42    # m      [M]
          units_per_wheelset: 2   # 1      [G] one tread brake unit per wheel
      Mc:
        motored: true
        mass_aw0_kg: 33000.0      # kg     [S7] motor car mass AW0 (the plant's parts sum to 35.4 t)
        mass_aw3_kg: 53900.0      # kg     [S7] motor car mass AW3
        air_spring_aw0_kpa_g: 340.0 # kPa(g) [G] (22.4 t body on 4 × 0.16 m²)
        air_spring_aw3_kpa_g: 660.0 # kPa(g) [G] (43.1 t body)
        rigging:
          piston_area_m2: 0.0324  # m2     [G]
          return_spring_n: 1200.0 # N      [G]
          lever_ratio_efficiency: 1.505 # 1 [C] same rigging as T
          shoe_mu: 0.31           # 1      [S19]
          shoe_mu_speed_kmh: 40.0 # km/h   [S19]
          shoe_mu_slope_per_kmh: -0.0005 # 1/(km/h) [S19]
          brake_radius_m: 0.42    # m      [M]
          wheel_radius_m: 0.42    # m      [M]
          units_per_wheelset: 2   # 1      [G]
