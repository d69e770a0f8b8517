# Calibration case (physics.md §5, [S1]): pure-air service brake from 43 km/h, AW0, level dry
# track.  The reference train's field stop: 111 m, mean deceleration 0.64 m/s² (v0²/2s), trailer
# brake cylinder at about 300 kPa(g).  The service demand is the level at which the trailer's
# cylinder settles near 300 kPa; the [G] brake-force chain is calibrated so the stop matches.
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
    - {time_s: 0.0, mode: service, service_step: 5}   # B5 = 5/7 × 1.0 m/s²
