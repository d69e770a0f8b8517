# Section file merged by configs/default.yaml (see README "Configuration").
# Brake control (BCU) — sourced values only; every [G] value is under control: in
# placeholders.yaml.  Units: pressures kPa (gauge for levels), speeds km/h, SI otherwise.
control:
  demand:
    service_steps: 7              # 1      [S15] master controller B1–B7
    service_decel_max_m_s2: 1.0   # m/s²   [M] GB/T 7928-2003 §6.19, cited by GB 50490 [S13]
    emergency_decel_m_s2: 1.2     # m/s²   [M]/[S14] emergency brake class
    jerk_max_m_s3: 0.75           # m/s³   [S12] typical spec
  wsp:
    safety_timer_s: 7.0           # s      [S11] Open Rails limits continuous dump to 7 s
