# Target Reference CWCs (rcwc_ms): gust peak wind speeds [m/s] on the grid (data.md §4).
name: tsi-hs-illustrative
provenance:
  source: >-
    Generated from a quasi-static roll balance of a generic 47-t-body
    high-speed vehicle with the illustrative coefficients and a 1.18 dynamic
    factor. Shape and order of magnitude of regulatory reference curves, but
    NOT the values of the TSI or of EN 14067-6: replace this file with the
    regulation's table for any real assessment.
  status: illustrative
curves:
  - anc_ms2: 0.0
    wind_angle_deg: 90
    rcwc_ms: {160: 41.3, 180: 39.3, 200: 37.6, 220: 36.0, 240: 34.8, 250: 34.2, 260: 33.7, 270: 33.2, 280: 32.7,
              290: 32.2, 300: 31.7, 310: 31.3, 320: 30.9, 330: 30.5, 340: 30.2, 350: 29.9, 360: 29.5}
  - anc_ms2: 0.0
    wind_angle_deg: 80
    rcwc_ms: {250: 33.6, 260: 33.1, 270: 32.7, 280: 32.2, 290: 31.8, 300: 31.4, 310: 31.0, 320: 30.7, 330: 30.3,
              340: 30.0, 350: 29.7, 360: 29.5}
  - anc_ms2: 0.0
    wind_angle_deg: 60
    rcwc_ms: {250: 35.9, 260: 35.5, 270: 35.1, 280: 34.8, 290: 34.4, 300: 34.1, 310: 33.8, 320: 33.5, 330: 33.2,
              340: 32.8, 350: 32.5, 360: 32.2}
  - anc_ms2: 0.0
    wind_angle_deg: 40
    rcwc_ms: {250: 45.3, 260: 44.9, 270: 44.5, 280: 44.1, 290: 43.7, 300: 43.3, 310: 42.9, 320: 42.5, 330: 42.2,
              340: 41.9, 350: 41.6, 360: 41.3}
  - anc_ms2: 0.5
    wind_angle_deg: 90
    rcwc_ms: {250: 31.7, 260: 31.2, 270: 30.7, 280: 30.2, 290: 29.8, 300: 29.4, 310: 29.0, 320: 28.6, 330: 28.3,
              340: 28.0, 350: 27.7, 360: 27.4}
  - anc_ms2: 1.0
    wind_angle_deg: 90
    rcwc_ms: {250: 29.0, 260: 28.6, 270: 28.1, 280: 27.7, 290: 27.3, 300: 27.0, 310: 26.6, 320: 26.3, 330: 26.0,
              340: 25.8, 350: 25.5, 360: 25.1}
