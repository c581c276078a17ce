# Baseline high-speed leading vehicle (data.md §1).
name: hs-baseline
provenance:
  source: >-
    Inertial and suspension values: nominal train ("Train 1") of the reference
    paper, Table 2 (vehicle length: its Table 4). Geometry and contact values
    the paper does not give: typical high-speed values chosen for crosswind.
  status: published
  field_status:
    bogie.centre_spacing_m: assumed
    bogie.wheelbase_m: assumed
    wheelset: assumed
    primary.lateral_stiffness_per_axle_box_n_m: assumed
    primary.longitudinal_stiffness_per_axle_box_n_m: assumed
    primary.half_spacing_m: assumed
    primary.height_above_axle_m: assumed
    secondary.longitudinal_stiffness_per_spring_n_m: assumed
    secondary.half_spacing_m: assumed
    secondary.height_m: assumed
    secondary.lateral_damper_height_m: assumed
    secondary.yaw_damper_half_spacing_m: assumed
    secondary.yaw_damper_height_m: assumed
    bump_stop: assumed
    contact: assumed
aerodynamics: ../coefficients/hs-generic-leading-car.yaml
car_body:
  mass_kg: 54840
  cg_height_m: 1.500
  roll_inertia_kgm2: 65200
  pitch_inertia_kgm2: 1170000
  yaw_inertia_kgm2: 1160000
  length_m: 20.48
bogie:
  mass_kg: 3150
  cg_height_m: 0.650
  roll_inertia_kgm2: 2420
  pitch_inertia_kgm2: 5168
  yaw_inertia_kgm2: 7293
  centre_spacing_m: 11.5
  wheelbase_m: 3.0
wheelset:
  mass_kg: 1800
  roll_inertia_kgm2: 1100
  yaw_inertia_kgm2: 1100
  rolling_radius_m: 0.46
  contact_half_distance_m: 0.75
primary:
  vertical_stiffness_per_bogie_n_m: 9680000
  vertical_damping_per_bogie_ns_m: 58860
  lateral_stiffness_per_axle_box_n_m: 5.0e6
  longitudinal_stiffness_per_axle_box_n_m: 15.0e6
  half_spacing_m: 1.0
  height_above_axle_m: 0.0   # assumed: axle-box springs act at axle height
secondary:
  vertical_stiffness_per_bogie_n_m: 1790000
  vertical_damping_per_bogie_ns_m: 119500
  lateral_stiffness_per_bogie_n_m: 466000
  lateral_damping_per_bogie_ns_m: 40221
  longitudinal_stiffness_per_spring_n_m: 0.2e6
  half_spacing_m: 1.0
  height_m: 0.95
  lateral_damper_height_m: 0.90
  yaw_damping_per_bogie_ns_m: 343000
  yaw_damper_half_spacing_m: 1.35
  yaw_damper_height_m: 0.95
  anti_roll_stiffness_per_bogie_nm_rad: 0.0   # published: the baseline has none
bump_stop:
  clearance_m: 0.030
  height_m: 0.90     # assumed: at the lateral damper's height
  deflection_m: [0.000, 0.005, 0.010, 0.015, 0.020, 0.025, 0.030]
  force_n: [0, 2000, 6000, 15000, 35000, 80000, 200000]
  scale: 1.0
contact:
  # the wheel-rail geometry: the S1002 wheel on the 60E1 rail canted 1:40 (gauge 1435 mm, back-to-back
  # 1360 mm), computed by crosswind's contact pre-processor (`crosswind contact`); the conicity, contact-angle
  # and flange-clearance values below are then not used (the geometry gives them; the flange stiffness is used
  # from the geometric clearance on). hs-baseline-linear.yaml is this vehicle with the linearised contact.
  wheel: s1002   # an embedded profile's name (scenarios/data/profiles/), or a file relative to this one
  rail: uic60    # the 60E1 (UIC60) rail (a name YAML cannot read as a number, as it reads 60e1: 600)
  friction_coefficient: 0.30
  conicity: 0.15
  contact_angle_rad: 0.025
  # assumed: epsilon = d(contact angle)/d(y/b0), an equivalent linear value for a
  # profile whose angle rises from 0.025 rad to ~1 rad over the flange clearance.
  # Near-centre values (5-10) leave the wind-loaded equilibrium without enough
  # lateral restoring force: the front bogie then oscillates (an unstable ~2 Hz
  # lateral mode); 30 keeps every equilibrium of the CWC table stable.
  contact_angle_parameter: 30.0
  flange_clearance_m: 0.007
  flange_stiffness_n_m: 40.0e6
  kalker:   # Hertz–Kalker estimate at the nominal wheel load
    f11_n: 12.0e6
    f22_n: 11.0e6
    f23_nm: 28.0e3
    f33_nm2: 85.0
    reference_load_n: 83800
