# Electropneumatic compound (blended) service brake from 45 km/h, AW0 [G], level dry track,
# commanded at full service B7 [G] (physics.md §5.1).  At speed the motor cars' electric brake
# carries part of the trailer's demand (the reference trailer sat near 160 kPa(g), to which
# control.blending.trailer_cover_fraction is fitted), ≈ 320 kPa(g) once it has faded ([S1]).
# Nothing is tuned to this scenario's stopping distance or deceleration: they are a prediction
# of the calibrated model (README Calibration).
name: ep_compound_45kmh
config: ../vehicle.yaml          # the vehicle's tread-brake cylinders (piston, slack)
initial_speed_kmh: 45
load_case: AW0
gradient_permille: 0
adhesion: dry
time_limit_s: 60
brake_initiation_time_s: 1.0
brake:
  kind: driver_demand
  blending: ep_compound
  steps:
    - {time_s: 0.0, mode: service, service_step: 7}   # B7 = full service [G], as the pure-air stop
