"""Line risk from fragility curves integrated over the Weibull climates (stochastic-wind.md §3), physics-free.

Per direction, section and sector the probability per passage is

    p_s = f_s · ∫ P_ℓ(U) f_ū(ū) dū,   U = exposure · barrier · ū   (the local mean wind)

with P_ℓ the section's fragility: a record covers T·V metres of track, so a
section of length ℓ has P_ℓ(U) = 1 − (1 − P(U))^(ℓ/(T·V)) given the wind
(the records independent given U; one wind state per passage, as in the
gust-factor method).  Integrated by parts against the Weibull survival
S(U) = exp(−(U/(c·A))^k):  ∫ P_ℓ f dū = ∫₀¹ S(U(q)) dq_ℓ,  U(q) the
curve's quantile function.  A step fragility at û/G gives exactly the
gust-factor formula f_s·exp(−(û/(c·G·A))^k).

Full curves exist only at a reduced node set (a tensor sub-grid of the CWC
surface's axes).  Each is stored as quantile ratios ρ(q) = U_q / (û/G): the
mean wind at which P = q over the deterministic CWC's mean wind.  Any other
point gets ρ(q) interpolated (linear in speed, β_w and a_nc, probability by
probability: the ratio at p = 0.5 and the fitted spread carried together)
and its own û from the surface: U_q = ρ(q) · û / G.  This is the
approximation the report names.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .assess import PassageTotals, SectorConditions, sector_conditions
from .inputs import SectionArrays, WindClimate, climate_arrays
from .surface import CwcSurface, _bracket

#: Gumbel reduced variates of the tabulated probabilities: q = 1 − exp(−e^{−z}), from 1 − 1e-14 down to 2e-16
Z_GRID = np.linspace(-3.5, 36.0, 396)
#: the tabulated probabilities of exceedance, increasing (z decreasing)
PROBABILITIES = -np.expm1(-np.exp(-Z_GRID[::-1]))
#: normalised mean winds U/(û/G) over which a curve is inverted
X_MAX = 4.0
X_POINTS = 4001


def low_tail_exceedance(location_at, scale_at, limit: float, lowest_ms: float):
    """P(U) = P(M > limit | U) of a Gumbel curve, M ~ Gumbel(μ(U), σ(U)), continued below its data.

    Down to ``lowest_ms`` (the lowest simulated level) the curve is the
    fit's.  Below it the fit's log-scale trend, exponential in U and fitted
    over a narrow range, is not continued: the scale falls in proportion to
    U (the turbulence σ_u = I_u·U scales the response's fluctuation) from its
    value at the lowest level, and the location stays linear.  So P → 0 as
    U → 0 whatever the sign of the fitted scale slope.
    """
    def p_exceed(mean_wind_ms):
        u = np.asarray(mean_wind_ms, float)
        below = np.minimum(u, lowest_ms) / lowest_ms
        scale = np.where(u < lowest_ms, scale_at(lowest_ms) * np.maximum(below, 1e-300), scale_at(u))
        with np.errstate(over="ignore", divide="ignore"):
            z = np.clip((limit - location_at(u)) / scale, -30.0, 700.0)
        return -np.expm1(-np.exp(-z))

    return p_exceed


def quantile_ratios(p_exceed, reference_wind_ms: float, probabilities: np.ndarray = PROBABILITIES) -> np.ndarray:
    """ρ(q) = U_q / reference: the inverse of the curve ``p_exceed(U)`` (made non-decreasing) at each q.

    Below the curve's value at U = 0 the ratio is 0; above its value at
    X_MAX·reference it is X_MAX (there the Weibull survival is nil anyway).
    """
    x = np.linspace(0.0, X_MAX, X_POINTS)
    p = np.maximum.accumulate(np.clip(np.asarray(p_exceed(x * reference_wind_ms), float), 0.0, 1.0))
    positive = p > 0
    if not positive.any():
        return np.full(len(probabilities), X_MAX)
    # in log q, where the tail lives; a flat stretch of p takes its first x (np.interp needs distinct points)
    logp, first = np.unique(np.log(p[positive]), return_index=True)
    xs = x[positive][first]
    out = np.interp(np.log(probabilities), logp, xs, left=0.0, right=X_MAX)
    return np.where(np.log(probabilities) < logp[0], 0.0 if p[0] > 0 else xs[0], out)


def at_probability(ratios: np.ndarray, probabilities: np.ndarray, p: float) -> np.ndarray:
    """ρ at probability ``p`` (linear in log q between the tabulated probabilities), over the last axis."""
    j = int(np.clip(np.searchsorted(probabilities, p) - 1, 0, len(probabilities) - 2))
    w = (math.log(p) - math.log(probabilities[j])) / (math.log(probabilities[j + 1]) - math.log(probabilities[j]))
    return (1.0 - w) * ratios[..., j] + w * ratios[..., j + 1]


def record_scaled(p_record, records) -> np.ndarray:
    """1 − (1 − P)^n: at least one exceedance over ``records`` (ℓ/(T·V), any positive real) independent records."""
    p, n = np.asarray(p_record, float), np.asarray(records, float)
    with np.errstate(divide="ignore"):
        return -np.expm1(n * np.log1p(-np.minimum(p, 1.0)))


def weibull_survival(wind_ms, scale_ms, shape_k) -> np.ndarray:
    """P(ū·c > U) = exp(−(U/(c·A))^k); a scale of 0 (no wind there) gives 0 for every U > 0."""
    u, scale = np.asarray(wind_ms, float), np.asarray(scale_ms, float)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        ratio = np.where(scale > 0, u / scale, np.where(u > 0, np.inf, 0.0))
        surv = np.exp(-(ratio ** np.asarray(shape_k, float)))
    return np.where(np.isnan(surv), 0.0, surv)


def weibull_integral(wind_ms: np.ndarray, probabilities: np.ndarray, scale_ms, shape_k, records=1.0,
                     below_ms=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(∫ S(U) dP_ℓ, the part of it from U below ``below_ms``, the P at which half of it is reached).

    ``wind_ms`` (..., Q): the quantiles U_q of the curve at ``probabilities``
    (increasing); ``scale_ms`` (...): the Weibull scale of the *local* mean
    wind (c·A), ``shape_k`` (...) its shape; ``records`` (...): ℓ/(T·V).
    Trapezoid in q; the mass outside the table (q < 2e-16, q > 1 − 1e-14)
    is put at its ends.
    """
    u = np.asarray(wind_ms, float)
    surv = weibull_survival(u, np.asarray(scale_ms, float)[..., None], np.asarray(shape_k, float)[..., None])
    q = record_scaled(np.broadcast_to(probabilities, u.shape), np.asarray(records, float)[..., None])
    parts = 0.5 * (surv[..., 1:] + surv[..., :-1]) * np.diff(q, axis=-1)
    total = parts.sum(axis=-1) + q[..., 0] * surv[..., 0] + (1.0 - q[..., -1]) * surv[..., -1]
    if below_ms is None:
        low = np.zeros(total.shape)
    else:
        mid = 0.5 * (u[..., 1:] + u[..., :-1])
        low = (parts * (mid < np.asarray(below_ms, float)[..., None])).sum(axis=-1) + q[..., 0] * surv[..., 0]
    cum = np.cumsum(parts, axis=-1)
    half = np.argmax(cum >= 0.5 * cum[..., -1:], axis=-1)
    p_half = np.take_along_axis(np.broadcast_to(probabilities, u.shape)[..., 1:], half[..., None], axis=-1)[..., 0]
    return total, low, np.where(total > 0, p_half, np.nan)


# -- the reduced node set --------------------------------------------------------------------------------------

def _spread(values: np.ndarray, count: int, keep: float | None = None) -> np.ndarray:
    """``count`` of the sorted ``values``, evenly spread, both ends kept (and the value nearest ``keep``)."""
    values = np.unique(values)
    if count >= len(values):
        return values
    if count == 1 and keep is not None:
        return values[[int(np.argmin(np.abs(values - keep)))]]
    idx = set(np.round(np.linspace(0, len(values) - 1, count)).astype(int).tolist())
    if keep is not None and count >= 3:
        near = int(np.argmin(np.abs(values - keep)))
        if near not in idx:
            idx.discard(min(idx - {0, len(values) - 1}, key=lambda i: abs(i - near)))
            idx.add(near)
    return values[sorted(idx)]


def reduced_axes(surface: CwcSurface, speeds_kmh, ancs_ms2, max_nodes: int = 40
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(a_nc, speeds, wind angles) of the reduced node set: a tensor sub-grid of the surface's axes.

    a_nc: 0 and the largest the line uses; speeds: the surface speeds
    nearest the lowest and highest line speed; wind angles: as many as the
    budget leaves, evenly spread over the angles whose deterministic CWC is
    a CWC at every chosen a_nc and speed (β_w = 90° kept).
    """
    anc_axis = surface.ancs_ms2
    used = [a for a in np.asarray(ancs_ms2, float) if a > 0]
    ancs = np.unique([0.0] + ([float(anc_axis[np.argmin(np.abs(anc_axis - max(used)))])] if used else []))
    spd = surface.speeds_kmh
    speeds = np.unique([spd[np.argmin(np.abs(spd - v))] for v in (min(speeds_kmh), max(speeds_kmh))])
    ia = [int(np.flatnonzero(anc_axis == a)[0]) for a in ancs]
    isp = [int(np.flatnonzero(spd == s)[0]) for s in speeds]
    ok = (surface.status[np.ix_(ia, isp)] == "ok").all(axis=(0, 1)) & np.isfinite(surface.cwc_ms[np.ix_(ia, isp)]).all(
        axis=(0, 1))
    angles = surface.angles_deg[ok] if ok.any() else surface.angles_deg
    count = max(1, max_nodes // (len(ancs) * len(speeds)))
    return ancs, speeds, _spread(angles, count, keep=90.0)


@dataclass(frozen=True)
class NodeCurves:
    """Fragility curves at the reduced node set of one cant as quantile ratios ρ(q) = U_q / (û/G).

    ``ratios`` (A, S, B, Q), NaN where a node has no curve; ``lowest_ratio``
    (A, S, B): the lowest simulated level over û/G (below it the fit is
    extrapolated).
    """

    ancs_ms2: np.ndarray
    speeds_kmh: np.ndarray
    angles_deg: np.ndarray
    ratios: np.ndarray
    lowest_ratio: np.ndarray
    probabilities: np.ndarray = field(default_factory=lambda: PROBABILITIES)

    @property
    def nodes(self) -> int:
        return int(np.prod(self.ratios.shape[:3]))

    @property
    def with_curves(self) -> int:
        return int(np.isfinite(self.ratios[..., 0]).sum())

    def interpolate(self, speed_kmh, angle_deg, anc_ms2) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(ρ (..., Q), lowest ratio (...), covered (...)) at any broadcastable points.

        Linear in each axis (clipped at the ends), over the nodes that have a
        curve (weights renormalised); where none of the neighbours has one,
        ρ = 1 at every q (a step at û/G: the gust-factor result) and covered False.
        """
        speed, angle, anc = np.broadcast_arrays(np.asarray(speed_kmh, float), np.asarray(angle_deg, float),
                                                np.asarray(anc_ms2, float))
        value = np.zeros(speed.shape + (self.ratios.shape[-1],))
        low = np.zeros(speed.shape)
        weight = np.zeros(speed.shape)
        have = np.isfinite(self.ratios[..., 0])
        for ia, wa in _bracket(self.ancs_ms2, anc):
            for isp, ws in _bracket(self.speeds_kmh, speed):
                for ib, wb in _bracket(self.angles_deg, angle):
                    w = np.where(have[ia, isp, ib], wa * ws * wb, 0.0)
                    value += w[..., None] * np.nan_to_num(self.ratios[ia, isp, ib])
                    low += w * np.nan_to_num(self.lowest_ratio[ia, isp, ib])
                    weight += w
        covered = weight > 1e-12
        safe = np.where(covered, weight, 1.0)
        value = np.where(covered[..., None], value / safe[..., None], 1.0)
        return value, np.where(covered, low / safe, 0.0), covered


# -- the line ---------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class FragilityRisk(PassageTotals):
    """Per direction (axis 0) and section (axis 1), from the fragility curves (arrays as ``LineRisk``'s)."""

    p_per_passage: np.ndarray
    exceedances_per_year: np.ndarray
    p_one_record: np.ndarray  # the same without the record-length scaling (ℓ = T·V)
    p_median_step: np.ndarray  # a step at each curve's median: the shift of the median alone
    extrapolated_share: np.ndarray  # share of p from mean winds below the lowest simulated level
    half_p: np.ndarray  # worst sector: half of its integral comes from where the record's P is below this
    worst_sector_deg: np.ndarray
    worst_wind_angle_deg: np.ndarray
    median_ratio: np.ndarray  # worst sector: U_50·G/û (probabilistic over deterministic CWC)
    records: np.ndarray  # (n,) ℓ/(T·V)
    uncovered_sectors: np.ndarray  # sectors with wind whose curve fell back to the step at û/G
    unassessed_sectors: np.ndarray



def node_ratios(nodes: dict[float, NodeCurves], cant_m: np.ndarray, cond: SectorConditions):
    """ρ (2, n, 12, Q), lowest ratio and covered flags from the node curves of each section's cant."""
    keys = np.array(list(nodes), dtype=float)
    group = np.where(np.isin(cant_m, keys), cant_m, keys[0])[None, :, None]
    q = len(next(iter(nodes.values())).probabilities)
    ratios = np.ones(cond.wind_angle_deg.shape + (q,))
    low = np.zeros(cond.wind_angle_deg.shape)
    covered = np.zeros(cond.wind_angle_deg.shape, dtype=bool)
    for cant, curves in nodes.items():
        mask = np.broadcast_to(group == cant, low.shape)
        if mask.any():
            r, lo, cov = curves.interpolate(cond.speed_kmh, cond.wind_angle_deg, cond.anc_ms2)
            ratios = np.where(mask[..., None], r, ratios)
            low, covered = np.where(mask, lo, low), np.where(mask, cov, covered)
    return ratios, low, covered


def assess_line_fragility(sections: SectionArrays, surfaces: dict[float, CwcSurface], climates: list[WindClimate],
                          nodes: dict[float, NodeCurves], gust_factor: float, record_s: float) -> FragilityRisk:
    """The line's risk from the node curves carried to every section's conditions (module docstring).

    ``gust_factor``: the wind model's G = û/U of the deterministic CWC (it
    only normalises: at a node ρ·û/G is the curve's own U_q); ``record_s``: T.
    """
    freq, scale_a, shape_k, _ = climate_arrays(climates)
    ci = sections.climate
    cond = sector_conditions(sections, surfaces)
    ratios, low, covered = node_ratios(nodes, sections.cant_m, cond)
    probabilities = next(iter(nodes.values())).probabilities
    cwc = cond.cwc_ms
    usable = cond.assessed & np.isfinite(cwc)  # inf: no CWC (probability 0); NaN: not assessed
    u_det = np.where(usable, np.nan_to_num(cwc, posinf=0.0), 0.0) / gust_factor
    wind = ratios * u_det[..., None]
    local = np.broadcast_to((sections.exposure * sections.barrier)[None, :, None] * scale_a[ci][None, :, :],
                            cwc.shape)
    shape = np.broadcast_to(shape_k[ci][None, :, :], local.shape)
    f = np.where(usable, freq[ci][None, :, :], 0.0)
    records = (sections.to_km - sections.from_km) * 1000.0 / (record_s * sections.speed_kmh / 3.6)
    rec = np.broadcast_to(records[None, :, None], local.shape)
    total, below, half = weibull_integral(wind, probabilities, local, shape, rec, low * u_det)
    one, _, _ = weibull_integral(wind, probabilities, local, shape)
    median = at_probability(ratios, probabilities, 0.5)
    median_step = weibull_survival(median * u_det, local, shape)
    p_s = f * total
    p = p_s.sum(axis=2)
    worst = np.argmax(p_s, axis=2)[..., None]

    def pick(a):
        return np.take_along_axis(np.broadcast_to(a, local.shape), worst, axis=2)[..., 0]

    with np.errstate(invalid="ignore", divide="ignore"):
        share = np.where(p > 0, (f * below).sum(axis=2) / p, 0.0)
    return FragilityRisk(p, p * sections.trains_per_year[None, :], (f * one).sum(axis=2), (f * median_step).sum(axis=2),
                         share, pick(half), pick(cond.theta_deg), pick(cond.wind_angle_deg), pick(median), records,
                         ((~covered) & (f > 0)).sum(axis=2), ((~cond.assessed) & (freq[ci][None] > 0)).sum(axis=2))


#: a fragility and a gust-factor result further apart than this are listed with a reason
LISTED_FACTOR = 10.0


def difference_factors(p_gust, p_fragility, p_one_record, p_median_step) -> dict[str, np.ndarray]:
    """The ratio fragility / gust factor split into three factors whose product it is.

    ``median``: a step at the curve's median instead of at û/G (the ratio of
    probabilistic to deterministic CWC alone); ``spread``: the curve's width
    around its median (its low tail); ``record``: ℓ/(T·V) records per section.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        return {"median": np.asarray(p_median_step) / np.asarray(p_gust),
                "spread": np.asarray(p_one_record) / np.asarray(p_median_step),
                "record": np.asarray(p_fragility) / np.asarray(p_one_record)}


def difference_reason(p_gust: float, p_fragility: float, p_one_record: float, p_median_step: float,
                      extrapolated_share: float, half_p: float, median_ratio: float, records: float) -> str:
    """Why the two results differ, in words: the factor that moves most, the part of the integrand it lives in."""
    if p_gust == 0 and p_fragility == 0:
        return "both zero"
    f = {k: float(v) for k, v in difference_factors(p_gust, p_fragility, p_one_record, p_median_step).items()}
    size = {k: abs(math.log(v)) if v > 0 and math.isfinite(v) else math.inf for k, v in f.items()}
    top = max(size, key=size.get)
    words = {"median": f"the median shift (U50·G/û = {median_ratio:.3g}) gives ×{f['median']:.3g}",
             "spread": f"the curve's spread below its median gives ×{f['spread']:.3g}",
             "record": f"{records:.3g} records per section (L/(T·V), L the section length) give ×{f['record']:.3g}"}
    text = words[top] + f"; half of the integral from winds where P(record) < {half_p:.2g}"
    if extrapolated_share > 0.5:
        text = (f"low-tail extrapolation: {extrapolated_share:.0%} of it from winds below the lowest simulated "
                f"level; " + text)
    return text
