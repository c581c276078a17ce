# Operating points of the CWC assessment for non-tilting passenger vehicles
# (method.md §5). Marks: C = calibration point, V = validation point; a
# trailing * marks an entry the standard requires for compliance.
name: en14067-6-non-tilting
provenance:
  source: >-
    Reference paper, Table 1 (its adaptation of the EN 14067-6 CWC table for
    non-tilting passenger vehicles, with its calibration/validation split).
    The standard's own table was not consulted.
  status: published
conditions:
  - anc_ms2: 0.0
    wind_angle_deg: 90
    marks: {160: V*, 180: V*, 200: V*, 220: V*, 240: V*, 250: V, 260: C*, 270: V, 280: C*, 290: V,
            300: C*, 310: V, 320: V, 330: V, 340: V, 350: V, 360: V}
  - anc_ms2: 0.0
    wind_angle_deg: 80
    marks: {250: V, 260: V, 270: V, 280: V, 290: V, 300: C*, 310: V, 320: V, 330: V, 340: V, 350: V, 360: V}
  - anc_ms2: 0.0
    wind_angle_deg: 60
    marks: {250: V, 260: V, 270: V, 280: V, 290: V, 300: C*, 310: V, 320: V, 330: V, 340: V, 350: V, 360: V}
  - anc_ms2: 0.0
    wind_angle_deg: 40
    marks: {250: V, 260: V, 270: V, 280: V, 290: V, 300: C*, 310: V, 320: V, 330: V, 340: V, 350: V, 360: V}
  - anc_ms2: 0.5
    wind_angle_deg: 90
    marks: {250: V, 260: C*, 270: V, 280: C*, 290: V, 300: C*, 310: V, 320: V, 330: C, 340: V, 350: C, 360: V}
  - anc_ms2: 1.0
    wind_angle_deg: 90
    marks: {250: V, 260: C*, 270: V, 280: C*, 290: V, 300: C*, 310: V, 320: V, 330: C, 340: V, 350: C, 360: V}
