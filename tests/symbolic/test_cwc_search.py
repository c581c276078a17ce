"""The CWC root search on cases with known answers."""

from __future__ import annotations

import math

import pytest
from crosswind.symbolic.cwc import critical_gust
from crosswind.symbolic.status import CwcStatus

BELOW_AT_TOP, EXCEEDS_WITHOUT_WIND, FAILED = CwcStatus.BELOW_AT_TOP, CwcStatus.EXCEEDS_WITHOUT_WIND, CwcStatus.FAILED


def _quadratic(c):
    """Quasi-static roll balance: ΔQ/Q0 = c·û², so the critical gust is sqrt(limit / c)."""
    return lambda u: (c * u * u, 1)


@pytest.mark.parametrize("c,guess,budget", [(0.9 / 31.7**2, 25.0, 5), (0.9 / 31.7**2, 45.0, 5),
                                            (0.9 / 45.0**2, 30.0, 6), (0.9 / 20.0**2, 60.0, 8)])
def test_closed_form_root(c, guess, budget):
    result = critical_gust(_quadratic(c), 0.9, guess, tol_ms=0.05)
    assert result.status == "ok"
    assert abs(result.cwc_ms - math.sqrt(0.9 / c)) < 0.05
    assert result.simulations <= budget


def test_kinked_response_stays_bracketed():
    """A bump-stop-like kink: slope triples past 30 m/s."""
    def response(u):
        y = 0.02 * u if u < 30 else 0.6 + 0.06 * (u - 30)
        return y, 2

    result = critical_gust(response, 0.9, 40.0)
    assert abs(result.cwc_ms - 35.0) < 0.05 and result.bogie == 2


def test_no_equilibrium_counts_as_beyond_the_limit():
    """Above 33 m/s the vehicle overturns under the mean wind (value 1.0)."""
    def response(u):
        return (1.0, 0) if u > 33 else (0.9 * (u / 32.0) ** 2, 1)

    result = critical_gust(response, 0.9, 40.0)
    assert result.status == "ok" and abs(result.cwc_ms - 32.0) < 0.05


def test_bracket_failures_are_results():
    always_over = critical_gust(lambda u: (0.95 + 0.001 * u, 1), 0.9, 30.0)
    assert always_over.status == EXCEEDS_WITHOUT_WIND and always_over.cwc_ms is None
    never_reached = critical_gust(lambda u: (0.001 * u, 1), 0.9, 30.0, top_ms=80.0)
    assert never_reached.status == BELOW_AT_TOP and never_reached.cwc_ms is None
    failed = critical_gust(lambda u: (math.nan, 0), 0.9, 30.0)
    assert failed.status == FAILED and failed.cwc_ms is None
