# Section file merged by configs/default.yaml (see README "Configuration").
# EP brake unit (physics.md §2): sourced values only; every [G] value of this section is
# under `ep_brake:` in placeholders.yaml.  Pressures absolute Pa, temperatures K.
ep_brake:
  supply:
    volume_m3: 0.100            # m3    [S1] bench supply reservoirs 3 × 100 L
    units_sharing: 2            # -     [S1] 3 reservoirs for the 6 EP units (one per car)
  brake_cylinder:
    mode: bench                 #       [S1] the bench's analog brake cylinders are rigid volumes
    count: 2                    # -     [S1] 12 analog BCs for 6 EP units
    volume_m3: 0.002            # m3    [S1] 2 L each
  laminar_pressure_ratio: 0.999 # -     [S3] ISO 6358 laminar regularisation β_lam 0.995–0.999
  substeps: 2                   # -     numerics: at least 2 pneumatic sub-steps per 1 ms step
                                #       (linearly-implicit; V2 within 0.5 kPa of 20 sub-steps;
                                #       raised automatically when V1 fills in < 10 sub-steps)
