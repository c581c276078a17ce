# The binding of crosswind's own Co-Simulation FMU with load inputs (crosswind export fmu --kind co-simulation
# --inputs loads): crosswind computes the car-body loads from the coefficient table and the gust and feeds them
# in; the shape of FMU a multibody tool hands over.  Copy it and rename the variables for another tool's FMU.
name: crosswind-loads
inputs:
  kind: loads
  F_y: aero_force_y_n
  F_z: aero_force_z_n
  M_x: aero_moment_x_nm
  M_y: aero_moment_y_nm
  M_z: aero_moment_z_nm
  coefficients: ../coefficients/hs-generic-leading-car.yaml
  height_m: 0.0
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
