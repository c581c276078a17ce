# Calibration of the interoperable reference vehicle (calibration.md, data.md §2).
# Nominal values come from the baseline vehicle of the run (Train 1 of the
# reference fleet); bounds: "relative" = ± that fraction of nominal, "fleet" =
# min-max over the nominal and the other fleet trains' values given here.
name: interoperable
provenance:
  source: >-
    Candidate parameters, fleet values (Trains 2 and 3) and bound rules of the
    reference paper, Table 2; frequency band from its Section 3.
  status: published
run: ../runs/cwc-baseline.yaml
variables:
  C_Fx: {field: aero_scale.C_Fx, relative: 0.40}
  C_Fy: {field: aero_scale.C_Fy, relative: 0.40}
  C_Fz: {field: aero_scale.C_Fz, relative: 0.40}
  C_Mx: {field: aero_scale.C_Mx, relative: 0.40}
  C_My: {field: aero_scale.C_My, relative: 0.40}
  C_Mz: {field: aero_scale.C_Mz, relative: 0.40}
  delta_b: {field: bump_stop.scale, relative: 0.25}
  M_c: {field: car_body.mass_kg, relative: 0.15}
  h_c: {field: car_body.cg_height_m, fleet: [1.7500, 1.6986]}
  I_xc: {field: car_body.roll_inertia_kgm2, fleet: [58783, 70000]}
  I_yc: {field: car_body.pitch_inertia_kgm2, fleet: [1118055, 2621500]}
  I_zc: {field: car_body.yaw_inertia_kgm2, fleet: [1098441, 2621500]}
  M_b: {field: bogie.mass_kg, fleet: [2382, 4844]}
  I_xb: {field: bogie.roll_inertia_kgm2, fleet: [1446, 5942]}
  I_yb: {field: bogie.pitch_inertia_kgm2, fleet: [1449, 2439]}
  I_zb: {field: bogie.yaw_inertia_kgm2, fleet: [3545, 4031]}
  h_b: {field: bogie.cg_height_m, fleet: [0.6500, 0.5763]}
  k_v1: {field: primary.vertical_stiffness_per_bogie_n_m, fleet: [4880000, 4800000]}
  r_v1: {field: primary.vertical_damping_per_bogie_ns_m, fleet: [40000, 40000]}
  k_v2: {field: secondary.vertical_stiffness_per_bogie_n_m, fleet: [2452000, 700000]}
  r_v2: {field: secondary.vertical_damping_per_bogie_ns_m, fleet: [120000, 40000]}
  k_o2: {field: secondary.lateral_stiffness_per_bogie_n_m, fleet: [612000, 200000]}
  r_o2: {field: secondary.lateral_damping_per_bogie_ns_m, fleet: [30000, 30000]}
  r_s: {field: secondary.yaw_damping_per_bogie_ns_m, fleet: [343000, 420000]}
# car-body vertical frequency (1/2pi)·sqrt(K_eq/M_c) must stay inside (no anti-roll bar)
frequency_band_hz: [0.75, 1.40]
screening:
  # representative straight-track condition, driven by its target gust
  anc_ms2: 0.0
  wind_angle_deg: 90
  speed_kmh: 300
  trajectories: 10
  levels: 4
  seed: 1
  fix_smallest: 6        # variables with the smallest mu* are fixed at nominal
  force_fix: [r_v2]      # fixed whatever their mu* (the paper fixed r_v2 too)
stage1:
  budget: 150            # objective evaluations (16 simulations each)
  initial_points: null   # null: 2·d + 1 feasible Latin-hypercube points
  batch: 2               # points evaluated together (constant liar), keeps both cores busy
  seed: 7
  lambda: 1.0            # weight of the worst-point penalty P1
  theta: 10.0            # weight of the non-conservative penalty P2
  acquisition: ei        # ei | lcb
