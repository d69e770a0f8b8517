# Every [G] (guessed) parameter of hilbench, in one place, with its unit and source tag.
# [G] values are engineering estimates to calibrate (physics.md §4, §8.6); [C] marks a
# value that was calibrated in this project (see README "Calibration").
# Sections are merged into configs/default.yaml together with the sourced values.
