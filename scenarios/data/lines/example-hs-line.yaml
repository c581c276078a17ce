# Example high-speed line (line-risk.md §4): ILLUSTRATIVE, not a real line.
# 60 km: a 200 km/h approach, 300 km/h open line with exposed viaducts and
# embankments, curves both ways, one viaduct with a wind barrier, a 220 km/h
# approach at the far end; one wind climate.
#
# Fields per section (chainage of the "up" direction): from_km, to_km,
# speed_kmh, anc_ms2 (uncompensated lateral acceleration at line speed),
# curve (left/right/straight, as the "up" train sees it), optional cant_mm
# (default: the wind file's), bearing_deg (heading of "up", clockwise from
# north; "down" runs at bearing + 180°), exposure (local gust speed-up over
# the climate's reference wind), optional barrier (sheltering factor in
# (0, 1]), climate, trains_per_year (each direction).
#
# The CWC surface this line needs: speeds 120-300 km/h in 20 km/h steps (10),
# wind angles 10-170° (17), a_nc 0, 0.5, 0.6, 0.8 (4): 680 nodes, about a
# minute on two cores, computed once per vehicle and reused afterwards.
name: example-hs-line
provenance:
  source: >-
    Invented for the example: a plausible layout, speeds, exposures and
    traffic of a high-speed line; no real line's data.
  status: illustrative
restriction_floor_kmh: 120      # lowest speed a restriction goes down to
threshold:
  per_passage: 1.0e-7           # illustrative acceptance level, not a regulatory value
climates:
  westerly: ../climates/example-westerly.yaml
sections:
  - {from_km: 0.0,  to_km: 4.0,  speed_kmh: 200, anc_ms2: 0.0, curve: straight, bearing_deg: 20, exposure: 0.9,  climate: westerly, trains_per_year: 22000}
  - {from_km: 4.0,  to_km: 6.0,  speed_kmh: 240, anc_ms2: 0.5, curve: right,    bearing_deg: 30, exposure: 1.0,  climate: westerly, trains_per_year: 22000}
  - {from_km: 6.0,  to_km: 14.0, speed_kmh: 300, anc_ms2: 0.0, curve: straight, bearing_deg: 45, exposure: 1.0,  climate: westerly, trains_per_year: 22000}
  - {from_km: 14.0, to_km: 16.5, speed_kmh: 300, anc_ms2: 0.0, curve: straight, bearing_deg: 45, exposure: 1.45, climate: westerly, trains_per_year: 22000}  # river viaduct
  - {from_km: 16.5, to_km: 22.0, speed_kmh: 300, anc_ms2: 0.6, curve: left,     bearing_deg: 25, exposure: 1.1,  climate: westerly, trains_per_year: 22000}
  - {from_km: 22.0, to_km: 30.0, speed_kmh: 300, anc_ms2: 0.0, curve: straight, bearing_deg: 10, exposure: 1.0,  climate: westerly, trains_per_year: 22000}
  - {from_km: 30.0, to_km: 33.0, speed_kmh: 300, anc_ms2: 0.0, curve: straight, bearing_deg: 10, exposure: 1.3,  climate: westerly, trains_per_year: 22000}  # embankment
  - {from_km: 33.0, to_km: 37.0, speed_kmh: 300, anc_ms2: 0.8, curve: right,    bearing_deg: 40, exposure: 1.25, climate: westerly, trains_per_year: 22000}  # embankment in a curve
  - {from_km: 37.0, to_km: 42.0, speed_kmh: 300, anc_ms2: 0.0, curve: straight, bearing_deg: 65, exposure: 1.0,  climate: westerly, trains_per_year: 22000}
  - {from_km: 42.0, to_km: 44.5, speed_kmh: 300, anc_ms2: 0.0, curve: straight, bearing_deg: 65, exposure: 1.6,  barrier: 0.65, climate: westerly, trains_per_year: 22000}  # high viaduct, wind barrier
  - {from_km: 44.5, to_km: 52.0, speed_kmh: 300, anc_ms2: 0.0, curve: straight, bearing_deg: 75, exposure: 0.8,  climate: westerly, trains_per_year: 22000}  # cutting
  - {from_km: 52.0, to_km: 55.0, speed_kmh: 280, anc_ms2: 0.5, curve: left,     bearing_deg: 55, exposure: 1.35, climate: westerly, trains_per_year: 22000}  # embankment in a curve
  - {from_km: 55.0, to_km: 60.0, speed_kmh: 220, anc_ms2: 0.0, curve: straight, bearing_deg: 40, exposure: 0.9,  climate: westerly, trains_per_year: 22000}
