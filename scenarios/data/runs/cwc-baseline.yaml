# CWC assessment of the embedded baseline against the illustrative targets.
# Paths are relative to this file.
name: cwc-baseline
vehicle: ../vehicles/hs-baseline.yaml
coefficients: ../coefficients/hs-generic-leading-car.yaml   # optional: overrides the vehicle's own table
wind: ../wind/en14067-6-reconstructed.yaml
grid: ../grids/en14067-6-non-tilting.yaml
targets: ../targets/tsi-hs-illustrative.yaml
search:
  tolerance_ms: 0.05         # on the gust peak
  bracket_top_ms: 80.0       # no root below this: "below the limit at the bracket top"
outputs:
  directory: out/cwc-baseline   # relative to the working directory; --out overrides
  report: true                  # LaTeX/PDF report beside the CSV
