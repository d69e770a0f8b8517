# The virtual prototype of the vehicle: the default configuration with the EP units feeding
# the vehicle's tread-brake cylinders (piston, return spring, slack stroke: physics.md §2.4)
# instead of the bench's rigid 2 × 2 L analog cylinders.  One tread brake unit per wheel, so
# four cylinders per bogie (train.car_types.*.brake.units_per_wheelset = 2).  The field-stop
# calibration (configs/scenarios/pure_air_43kmh.yaml) and the train scenarios run on this.
extends: default.yaml
ep_brake:
  brake_cylinder:
    mode: vehicle
    count: 4                      # -     one cylinder per tread brake unit, 4 per bogie
    wall_area_m2: 0.05            # m2    [G] per cylinder: 8" bore × ~0.1 m + covers
control:                          # the BCU's settings for these cylinders ([G] defaults: placeholders.yaml)
  valves:
    slack_fill_s: 0.15            # s     [G] inlet time that takes up the slack stroke (4 × 0.0324 m² × 10 mm)
  blending:
    prefill_margin_kpa: 0.0       # kPa   [G] the sheet's return spring is at the working stroke: pre-filling
                                  #             to its zero-force pressure (37 kPa(g)) already takes up the slack
