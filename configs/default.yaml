# The embedded default: three-car Mc–T–Mc B-type metro unit, six EP brakes, bench bus.
# Sourced values ([S#]/[M]) live in the section files; every guessed [G] value lives in
# placeholders.yaml, which is merged last.
extends:
  - train_mc_t_mc.yaml
  - ep_brake.yaml
  - control.yaml
  - bus.yaml
  - placeholders.yaml
