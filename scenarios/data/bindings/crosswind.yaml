# The binding of crosswind's own FMU (crosswind export fmu): the one an FMU with crosswind's names gets
# without a binding file.  Copy it and rename the variables for an FMU of another tool.
name: crosswind
inputs:
  kind: wind
  wind_speed: wind_speed_ms
  wind_angle: wind_angle_rad
outputs:
  per: wheelset
  bogies:
    - windward: [wheel_load_2_n, wheel_load_4_n]
      leeward: [wheel_load_1_n, wheel_load_3_n]
    - windward: [wheel_load_6_n, wheel_load_8_n]
      leeward: [wheel_load_5_n, wheel_load_7_n]
parameters:
  train_speed: op.speed_ms
  anc: op.anc_ms2
  cant: op.cant_m
