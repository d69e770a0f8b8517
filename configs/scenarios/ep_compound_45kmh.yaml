# Electropneumatic compound (blended) service brake from 45 km/h, AW0, level dry track.
# Service level: the one at which the trailer's cylinder settles near 320 kPa(g) once the
# electric brake has faded ([S1]); at speed the motor cars' electric brake carries part of
# the trailer's demand (the reference trailer sat near 160 kPa).  Nothing is tuned to this
# scenario's stopping distance: it is a prediction of the calibrated model.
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
    - {time_s: 0.0, mode: service, demand_m_s2: 0.76}   # trailer settles at ≈ 320 kPa(g) after the fade
