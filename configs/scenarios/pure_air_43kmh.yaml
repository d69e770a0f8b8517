# Calibration case (physics.md §5.1, [S1]): pure-air service brake from 43 km/h, AW0 [G], level
# dry track, commanded at full service B7 [G].  The reference train's field stop: 111 m, mean
# deceleration 0.64 m/s² (v0²/2s) — what the train delivered; trailer brake cylinder ≈ 300 kPa(g)
# — what the BCU commanded from its sheet.  scripts/calibrate_field_stop.py fits the sheet's
# i_r·η_r to the pressure and the plant's shoe-μ level to the distance (README Calibration).
name: pure_air_43kmh
config: ../vehicle.yaml          # the vehicle's tread-brake cylinders (piston, slack)
initial_speed_kmh: 43
load_case: AW0
gradient_permille: 0
adhesion: dry
time_limit_s: 60
brake_initiation_time_s: 1.0
brake:
  kind: driver_demand
  blending: pure_air
  steps:
    - {time_s: 0.0, mode: service, service_step: 7}   # B7 = full service, 1.0 m/s² [G]
