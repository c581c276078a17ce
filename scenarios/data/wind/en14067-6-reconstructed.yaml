# Wind model and assessment settings (data.md §5, method.md §2-3).
name: en14067-6-reconstructed
provenance:
  source: >-
    Reconstruction of the EN 14067-6:2018 "Chinese hat" gust from the
    Bierbooms-Cheng most likely extreme gust; the standard's own formula and
    constants could not be checked. Replace with the standard's values.
  status: reconstructed
model: chinese-hat
peak_factor: 3.0              # A
turbulence_intensity: 0.10    # I_u
decay_constant: 5.0           # C
frequency_hz: 0.10            # n-bar
start_fraction: 0.01          # profile starts within 1 % of the mean wind
tail_s: 2.0                   # run on after the gust centre passed the rear
wind_points: 1                # points along the car the wind is averaged over
air_density_kg_m3: 1.225
default_cant_m: 0.150
unloading_limit: 0.90
filter:
  cutoff_hz: 2.0              # second-order Butterworth, zero phase; null = none
  order: 2
