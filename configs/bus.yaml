# Section file merged by configs/default.yaml (see README "Configuration").
