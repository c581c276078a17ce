# Quasi-steady aerodynamic coefficients of a generic high-speed leading car (data.md §3).
name: hs-generic-leading-car
provenance:
  source: >-
    Synthetic curves with the shape and magnitude typical of a high-speed
    leading car on single track ballast and rail (STBR). NOT measured data:
    replace with wind-tunnel data of the vehicle assessed.
  status: illustrative
reference_area_m2: 10.0
reference_length_m: 3.0
# Signs: C_Fx + rearward (drag); C_Fy + leeward; C_Fz + upward (lift);
# C_Mx + overturning towards leeward; C_My + nose up; C_Mz + nose leeward.
# Moments about the track-level reference point (top of rail, track centre,
# longitudinal middle of the car body).
beta_deg: [0, 5, 10, 15, 20, 25, 30, 35, 40, 45, 50, 60, 70, 80, 90]
C_Fx: [0.25, 0.26, 0.29, 0.31, 0.34, 0.35, 0.35, 0.34, 0.31, 0.28, 0.24, 0.15, 0.07, 0.03, 0.00]
C_Fy: [0.00, 0.56, 1.31, 2.25, 3.31, 4.44, 5.56, 6.62, 7.56, 8.38, 9.00, 9.88, 10.25, 10.38, 10.38]
C_Fz: [0.00, 0.12, 0.44, 0.94, 1.56, 2.25, 2.94, 3.56, 4.12, 4.56, 4.94, 5.38, 5.56, 5.62, 5.62]
C_Mx: [0.00, 0.31, 0.75, 1.31, 1.94, 2.56, 3.19, 3.75, 4.25, 4.69, 5.06, 5.56, 5.81, 5.88, 5.88]
C_My: [0.00, 0.06, 0.19, 0.38, 0.62, 0.88, 1.12, 1.31, 1.50, 1.62, 1.69, 1.75, 1.69, 1.62, 1.56]
C_Mz: [0.00, 0.38, 0.81, 1.25, 1.62, 1.94, 2.19, 2.38, 2.50, 2.56, 2.56, 2.38, 2.00, 1.62, 1.38]
