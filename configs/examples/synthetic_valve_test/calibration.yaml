# SYNTHETIC worked example of `hilbench calibrate` (README "Calibration"):
#   hilbench calibrate --calibration configs/examples/synthetic_valve_test/calibration.yaml \
#     --out runs/cal-example --jobs 2
# synthetic_signals.csv is the PWM valve test simulated with inlet Ø 2.8 mm, tube Ø 2.85 mm,
# V1 0.1 L, BC h 16 W/(m²K) plus 1 % full-scale noise (scripts/make-calibration-example);
# the fit starts 30 % away (starts.yaml).  It tests the method, not the plant.
scenario: ../../scenarios/pwm_valve_test.yaml
config: starts.yaml
loss: linear
fits:
  - ep_brake.inlet_valve.orifice.diameter_m
  - ep_brake.tube.diameter_m
  - ep_brake.output_chamber.volume_m3
  - ep_brake.brake_cylinder.heat_transfer_w_m2k
records:
  - file: synthetic_signals.csv
    columns: [output_chamber_pressure_kpa_1, bc_pressure_kpa_1]
    window_s: [0.0, 19.3]
