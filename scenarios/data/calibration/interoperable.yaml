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
  batch: 2               # points evaluated together (pending points at the GP mean), keeps both cores busy
  seed: 7
  lambda: 1.0            # weight of the worst-point penalty P1
  theta: 10.0            # weight of the non-conservative penalty P2
  acquisition: ei        # ei | lcb
stage2:
  # factor knots on the stage-1 curves of these coefficients (C_Fx, C_My keep their stage-1 scale);
  # the factor is held below the first and above the last knot
  coefficients: [C_Fy, C_Fz, C_Mx, C_Mz]
  knots_deg: [7.5, 10, 12.5, 15, 17.5, 20, 22.5, 25, 27.5, 30, 32.5]
  half_width: 0.04       # knot box around the stage-1 curves (±4 %): where the GPs are fitted
  knot_step: 0.01        # largest factor change between neighbouring knots: a smooth reshaping, no zig-zag
  initial_points: null   # null: 2·d + 1 (the stage-1 point and a Latin hypercube in the box)
  iterations: 12         # verify iterations: NLP solve, then 16 simulations of its optimum
  kappa: 0.0             # robust constraint: GP mean - kappa·sigma >= 0.9 (0: rely on verify-and-tighten)
  margin: 0.001          # required y_k - 0.9 in the NLP, a hair on the safe side
  tighten: true          # raise a point's constraint by its simulated shortfall
  improvement_tol: 0.02  # progress: a compliant optimum improving the best objective by more than 2 %
  patience: 2            # stop after this many iterations without progress (once compliant)
  seed: 11
