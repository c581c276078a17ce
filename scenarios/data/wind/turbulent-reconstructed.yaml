# Turbulent wind model and assessment settings (stochastic-wind.md §1, method.md §1-3).
name: turbulent-reconstructed
provenance:
  source: >-
    Turbulent along-wind field of stochastic-wind.md §1: von Karman spectrum,
    Davenport coherence along the track with frozen-turbulence advection,
    spectral representation over a 600 s period. EN 14067-6's informative
    stochastic annex could not be consulted. The peak factor A, turbulence
    intensity I_u and decay constant C are shared with
    en14067-6-reconstructed.yaml (so a mean wind U is the gust peak
    U*(1 + A*I_u) of that file); the length scale L_u (about EN 1991-1-4
    Annex B at 10 m in open country), the along-wind decay constant C_x and
    the numerical settings are assumed. Replace with the standard's values.
  status: assumed
  field_status:
    peak_factor: reconstructed
    turbulence_intensity: reconstructed
    decay_constant: reconstructed
model: turbulent
peak_factor: 3.0              # A, shared with en14067-6-reconstructed.yaml
turbulence_intensity: 0.10    # I_u, shared: sigma_u = I_u * U
decay_constant: 5.0           # C_y (across the wind), the Chinese hat's C
decay_constant_along: 3.0     # C_x (along the wind)
length_scale_m: 60.0          # L_u of the von Karman spectrum
period_s: 600.0               # of the inverse FFT (>= 600 s: the low frequencies)
time_step_s: 0.1              # of the fixed-point series
cutoff_hz: 2.0                # highest frequency generated (the tails are folded into sigma_u)
point_spacing_m: 5.0          # of the points fixed along the track
run_in_s: 5.0                 # from equilibrium under U, not assessed
record_s: 30.0                # assessed record T (T*V is the exposed length)
admittance_length_m: 0.0      # Vickery aerodynamic admittance length; 0 = off
wind_points: 1                # points along the car the wind is averaged over
air_density_kg_m3: 1.225
default_cant_m: 0.150
unloading_limit: 0.90
filter:
  cutoff_hz: 2.0              # second-order Butterworth, zero phase; null = none
  order: 2
