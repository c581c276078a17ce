# An example binding of a vehicle FMU with load inputs (the shape a multibody tool hands over): crosswind
# computes the five car-body loads from the coefficient table and the gust and feeds them in.  The variable
# names are examples: write your FMU's own.
name: loads-example
inputs:
  kind: loads
  F_y: carbody_force_y
  F_z: carbody_force_z
  M_x: carbody_moment_x
  M_y: carbody_moment_y
  M_z: carbody_moment_z
  coefficients: ../coefficients/hs-generic-leading-car.yaml
  height_m: 0.0
outputs:
  per: bogie
  bogies:
    - windward: [bogie_front_windward_load]
      leeward: [bogie_front_leeward_load]
    - windward: [bogie_rear_windward_load]
      leeward: [bogie_rear_leeward_load]
fixed:
  speed_kmh: 300
  anc_ms2: 0
car_body_length_m: 26.0
