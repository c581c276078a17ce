# Wind climate of the example line (line-risk.md §1, §4): ILLUSTRATIVE.
# A temperate, westerly-dominated climate of the reference mean wind (10 min,
# 10 m, open terrain): per sector the wind comes *from*, its frequency and
# the Weibull scale A [m/s] and shape k. Invented to have a plausible shape;
# NOT measured data. Replace with the climate of the line assessed.
# No gust_factor: G = 1 + A_g·I_u of the wind model (reconstructed).
name: example-westerly
provenance:
  source: >-
    Invented for the example: the shape of a westerly-dominated temperate
    climate (strongest and most frequent winds from the south-west to west);
    not station data.
  status: illustrative
sectors:
  - {from_deg: 0,   frequency: 0.060, weibull_a_ms: 3.9, weibull_k: 1.9}
  - {from_deg: 30,  frequency: 0.055, weibull_a_ms: 3.7, weibull_k: 1.9}
  - {from_deg: 60,  frequency: 0.070, weibull_a_ms: 4.1, weibull_k: 2.0}
  - {from_deg: 90,  frequency: 0.065, weibull_a_ms: 3.8, weibull_k: 2.0}
  - {from_deg: 120, frequency: 0.055, weibull_a_ms: 3.6, weibull_k: 2.0}
  - {from_deg: 150, frequency: 0.060, weibull_a_ms: 3.9, weibull_k: 2.0}
  - {from_deg: 180, frequency: 0.080, weibull_a_ms: 4.6, weibull_k: 2.0}
  - {from_deg: 210, frequency: 0.120, weibull_a_ms: 5.4, weibull_k: 2.1}
  - {from_deg: 240, frequency: 0.145, weibull_a_ms: 6.0, weibull_k: 2.1}
  - {from_deg: 270, frequency: 0.125, weibull_a_ms: 5.6, weibull_k: 2.0}
  - {from_deg: 300, frequency: 0.090, weibull_a_ms: 4.8, weibull_k: 1.9}
  - {from_deg: 330, frequency: 0.075, weibull_a_ms: 4.2, weibull_k: 1.9}
