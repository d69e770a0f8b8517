# SYNTHETIC worked example of `hilbench calibrate` (README "Calibration"): the embedded default
# with four EP parameters moved 30 % away from the values the synthetic record was made with.
extends: ../../default.yaml
ep_brake:
  inlet_valve: {orifice: {diameter_m: 0.00364}}     # +30 % of 0.0028
  tube: {diameter_m: 0.001995}                       # -30 % of 0.00285
  output_chamber: {volume_m3: 1.3e-4}                # +30 % of 1.0e-4
  brake_cylinder: {heat_transfer_w_m2k: 11.2}        # -30 % of 16
