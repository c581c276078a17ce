"""Fragility curves on synthetic maxima with known parameters (stochastic-wind.md §2); no simulation.

Tolerances: parameters within about four standard errors of the estimator
(measured over repeated samples), U_p within 0.15 m/s on 1 200 realisations,
bootstrap 95 % intervals covering the true U_p in at least 16 of 20 samples,
the KS verdict at 5 %.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from crosswind.optimise.fragility import (
    FragilityCurve,
    GumbelLinear,
    LevelPlan,
    adaptive_levels,
    fit_fragility,
    fit_gumbel,
    goodness_of_fit,
    percentile_interval,
    wilson_interval,
    wind_at_probability,
)
from crosswind.optimise.probabilistic import plan_for
from crosswind.reports.fragility_figures import fragility_figure

TRUE = GumbelLinear(0.90, 0.040, math.log(0.05), 0.02, 24.0)
LIMIT = 0.9
U50 = wind_at_probability(TRUE, LIMIT, 0.5, 20.0, 28.0)


LEVELS_MS = np.linspace(21.0, 27.0, 6)


def _sample(per_level, seed, model=TRUE):
    u = np.repeat(LEVELS_MS, per_level)
    return u, model.sample(u, np.random.default_rng(seed))


def test_exceedance_probability_of_the_model():
    assert 23.0 < U50 < 24.0
    u = np.array([20.0, U50, 30.0])
    p = TRUE.p_exceed(LIMIT, u)
    assert p[1] == pytest.approx(0.5, abs=1e-9) and p[0] < 0.05 and p[2] > 0.999
    rng = np.random.default_rng(0)
    draws = TRUE.sample(np.full(200_000, 22.0), rng)
    assert np.mean(draws > LIMIT) == pytest.approx(float(TRUE.p_exceed(LIMIT, 22.0)), abs=3e-3)
    assert float(TRUE.p_exceed(LIMIT, 10.0)) > 0  # the low tail is not rounded to zero


def test_location_and_scale_are_recovered():
    u, m = _sample(200, 1)
    fit = fit_gumbel(u, m, np.zeros(len(u), bool), LIMIT, reference_wind_ms=24.0)
    assert fit.location == pytest.approx(TRUE.location, abs=0.008)
    assert fit.location_slope_per_ms == pytest.approx(TRUE.location_slope_per_ms, abs=0.004)
    assert fit.log_scale == pytest.approx(TRUE.log_scale, abs=0.1)
    assert fit.log_scale_slope_per_ms == pytest.approx(TRUE.log_scale_slope_per_ms, abs=0.07)
    assert wind_at_probability(fit, LIMIT, 0.5, 21.0, 27.0) == pytest.approx(U50, abs=0.15)
    assert wind_at_probability(fit, LIMIT, 0.01, 21.0, 27.0) == pytest.approx(
        wind_at_probability(TRUE, LIMIT, 0.01, 15.0, 27.0), abs=0.5)


def test_bootstrap_intervals_cover_the_true_wind():
    covered, widths = 0, []
    for seed in range(20):
        u, m = _sample(30, 100 + seed)
        curve = fit_fragility(u, m, np.zeros(len(u), bool), LIMIT, 1.3, (0.5,), replicates=50, seed=seed)
        c = curve.cwc(0.5)
        covered += c.low_ms <= U50 <= c.high_ms
        widths.append(c.high_ms - c.low_ms)
        assert c.low_ms < c.mean_wind_ms < c.high_ms
        assert c.gust_equivalent_ms == pytest.approx(1.3 * c.mean_wind_ms)
    assert covered >= 16  # 19 of 20 seen
    assert 0.1 < np.median(widths) < 2.0


def test_censored_realisations_enter_above_the_limit():
    u, m = _sample(40, 5)
    censored = u >= 26.5  # a whole level without a maximum (e.g. no equilibrium under U)
    m_cens = np.where(censored, np.nan, m)
    curve = fit_fragility(u, m_cens, censored, LIMIT, 1.3, (0.5, 0.9), replicates=0)
    full = fit_fragility(u, m, np.zeros(len(u), bool), LIMIT, 1.3, (0.5, 0.9), replicates=0)
    assert curve.cwc(0.5).mean_wind_ms == pytest.approx(full.cwc(0.5).mean_wind_ms, abs=0.1)
    assert curve.cwc(0.9).mean_wind_ms == pytest.approx(wind_at_probability(TRUE, LIMIT, 0.9, 20, 28), abs=0.4)
    top = curve.levels[-1]
    assert top.realisations == 40 and top.censored == 40 and top.exceedances == 40 and top.p_exceed == 1.0
    # dropping them instead would bias the curve: the top level would look like the one below it
    kept = ~censored
    dropped = fit_fragility(u[kept], m[kept], censored[kept], LIMIT, 1.3, (0.9,), replicates=0)
    assert sum(lv.realisations for lv in curve.levels) == len(u) > sum(lv.realisations for lv in dropped.levels)


def test_a_fit_without_any_maximum_is_refused():
    u = np.repeat([20.0, 22.0], 5)
    with pytest.raises(ValueError, match="censored"):
        fit_gumbel(u, np.full(10, np.nan), np.ones(10, bool), LIMIT)
    with pytest.raises(ValueError, match="two mean-wind levels"):
        fit_gumbel(np.full(10, 20.0), np.linspace(0.5, 0.8, 10), np.zeros(10, bool), LIMIT)
    mostly = np.r_[np.full(9, np.nan), 0.95]
    fit = fit_gumbel(u, mostly, np.isnan(mostly), LIMIT)  # one maximum, the rest censored: still a fit
    assert np.all(np.isfinite(fit.theta))


def test_wilson_interval():
    lo, hi = wilson_interval(np.array([0, 5, 10]), np.array([10, 10, 10]))
    np.testing.assert_allclose(lo, [0.0, 0.2366, 0.7225], atol=1e-4)
    np.testing.assert_allclose(hi, [0.2775, 0.7634, 1.0], atol=1e-4)


def test_one_global_goodness_of_fit_accepts_the_right_model_and_rejects_a_wrong_one():
    u, m = _sample(300, 2)
    none = np.zeros(len(u), bool)
    fit = fit_gumbel(u, m, none, LIMIT)
    gof = goodness_of_fit(fit, u, m, none, LIMIT, seed=1)
    assert gof.accepted and gof.observations == len(u)
    # reversed Gumbel (a minimum, skewed the other way): every level looks wrong in the same direction
    wrong = 2.0 * TRUE.location_at(u) - m
    bad_fit = fit_gumbel(u, wrong, none, LIMIT)
    bad = goodness_of_fit(bad_fit, u, wrong, none, LIMIT, seed=1)
    assert not bad.accepted and bad.p_value < 1e-3
    # a spread that is quadratic in U: the linear model fails over the levels as a whole
    spread = np.exp(TRUE.log_scale + 0.4 * (u - 24.0) ** 2 - 1.0)
    quad = TRUE.location_at(u) - spread * np.log(-np.log(np.random.default_rng(4).uniform(size=len(u))))
    assert not goodness_of_fit(fit_gumbel(u, quad, none, LIMIT), u, quad, none, LIMIT).accepted


def test_the_curve_object_evaluates_serialises_and_plots(tmp_path):
    u, m = _sample(30, 9)
    curve = fit_fragility(u, m, np.zeros(len(u), bool), LIMIT, 1.3, (0.1, 0.5), replicates=20, seed=3,
                          meta={"speed_kmh": 300.0})
    grid = np.linspace(15.0, 35.0, 7)
    p = curve(grid)
    assert p.shape == (7,) and np.all(np.diff(p) >= 0) and p[0] < 0.05 and p[-1] > 0.99
    assert float(curve(curve.cwc(0.5).mean_wind_ms)) == pytest.approx(0.5, abs=1e-6)
    assert curve.wind_at(0.5) == pytest.approx(curve.cwc(0.5).mean_wind_ms)
    again = FragilityCurve.from_json(curve.to_json())
    assert again == curve
    np.testing.assert_array_equal(again(grid), p)
    with pytest.raises(KeyError):
        curve.cwc(0.9)
    rows = curve.fragility_rows()
    assert len(rows) == 6 and rows[0]["speed_kmh"] == 300.0 and rows[0]["realisations"] == 30
    assert set(rows[0]) == {"anc_ms2", "wind_angle_deg", "speed_kmh", "mean_wind_ms", "realisations", "exceedances",
                            "p_exceed", "p_exceed_low", "p_exceed_high", "p_exceed_fit"}
    columns = curve.cwc_columns()
    assert columns["cwc_p50_mean_ms"] == curve.cwc(0.5).mean_wind_ms and "cwc_p10_gust_equivalent_ms" in columns
    assert len(columns) == 8
    data = curve.plot_data()
    assert len(data["mean_wind_ms"]) == 200 and len(data["p_exceed"]) == 6
    out = fragility_figure([data], ["300 km/h, 90°"], tmp_path / "fragility.pdf")
    assert out.exists() and out.stat().st_size > 1000


def _synthetic_simulator(calls):
    def simulate(mean_wind_ms, n):
        calls.append((mean_wind_ms, n))
        rng = np.random.default_rng(round(mean_wind_ms * 1000))  # keyed by the level, as the real runs are
        m = TRUE.sample(np.full(n, mean_wind_ms), rng)
        return m, np.zeros(n, bool)
    return simulate


@pytest.mark.parametrize("start_ms", [19.0, 24.0, 28.0])
def test_adaptive_levels_bracket_the_crossing_and_spend_the_budget_near_it(start_ms):
    calls = []
    plan = LevelPlan(budget=160, pilot=16, batch=16)
    runs = adaptive_levels(_synthetic_simulator(calls), start_ms, LIMIT, (0.5,), plan)
    winds = [w for w, _ in calls]
    assert len(set(winds)) == len(winds)  # no level simulated twice
    assert sum(n for _, n in calls) == len(runs.maxima) <= plan.budget
    fractions = [np.mean(runs.maxima[runs.mean_wind_ms == w] > LIMIT) for w in winds]
    assert min(fractions) < 0.5 < max(fractions)  # bracketed
    near = np.abs(runs.mean_wind_ms - U50) < 0.06 * start_ms
    assert near.mean() >= 0.5  # the budget is spent near the crossing
    curve = fit_fragility(runs.mean_wind_ms, runs.maxima, runs.censored, LIMIT, 1.3, (0.5,), replicates=0)
    assert curve.cwc(0.5).mean_wind_ms == pytest.approx(U50, abs=0.4)


def test_adaptive_levels_reach_down_the_low_tail_for_line_risk():
    calls = []
    plan = LevelPlan(budget=192, pilot=16, batch=16, low_tail_p=1e-3)
    runs = adaptive_levels(_synthetic_simulator(calls), 24.0, LIMIT, (0.5,), plan)
    low = min(runs.levels)
    assert float(TRUE.p_exceed(LIMIT, low)) < 1e-2
    assert len(set(runs.levels)) == len(runs.levels)


def test_bootstrap_replicates_without_a_crossing_stay_in_the_interval_as_infinite_bounds():
    assert percentile_interval(np.array([1.0, 2.0, 3.0] * 10)) == pytest.approx((1.0, 3.0))
    with_low_tail = np.array([-math.inf] * 10 + list(np.linspace(20.0, 21.0, 90)))
    low, high = percentile_interval(with_low_tail)
    assert low == -math.inf and high == pytest.approx(np.percentile(np.linspace(20.0, 21.0, 90), 97.5), abs=0.05)
    # levels far below the crossing: the fit finds no U_0.5 within reach, nor do its replicates
    u = np.repeat([10.0, 10.5], 20)
    m = np.random.default_rng(4).normal(0.3, 0.02, len(u))
    curve = fit_fragility(u, m, np.zeros(len(u), bool), LIMIT, 1.3, (0.5,), replicates=20, seed=1)
    c = curve.cwc(0.5)
    assert math.isnan(c.mean_wind_ms) and c.high_ms == math.inf  # the crossing lies above: unbounded above


def test_beyond_its_levels_a_curve_holds_its_scale_so_it_rises_to_one_and_never_falls():
    # a scale shrinking fast with U (d < 0): continued exponentially it would make P rise again at low winds
    params = GumbelLinear(0.90, 0.040, math.log(0.05), -0.15, 24.0)
    rng = np.random.default_rng(6)
    u = np.repeat([22.0, 23.0, 24.0, 25.0, 26.0], 40)
    m = params.sample(u, rng)
    curve = fit_fragility(u, m, np.zeros(len(u), bool), LIMIT, 1.3, (0.5,), replicates=20)
    assert curve.params.scale_range_ms == (22.0, 26.0)
    assert curve.increasing()
    winds = np.linspace(0.5, 80.0, 400)
    p = curve(winds)
    assert np.all(np.diff(p) >= -1e-12) and p[0] < 1e-4 and p[-1] > 1 - 1e-9
    assert FragilityCurve.from_json(curve.to_json()) == curve  # the range survives JSON (a list there)
    with pytest.raises(ValueError, match="strictly between 0 and 1"):
        curve.wind_at(1.0)


def test_large_budgets_go_to_bigger_batches_not_to_far_levels():
    assert plan_for(160).batch == 16 and plan_for(159).batch == 16  # the tested default is unchanged
    assert plan_for(1600).batch == 160
    calls = []
    runs = adaptive_levels(_synthetic_simulator(calls), 24.0, LIMIT, (0.5,), plan_for(1600))
    winds = np.unique(runs.mean_wind_ms)
    assert len(winds) <= 14 and winds.max() - winds.min() < 0.5 * 24.0  # near the crossing, not 7-43 m/s
    assert len(runs.maxima) >= 1600 - 160
