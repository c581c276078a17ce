"""Shared fixtures: the embedded scenario and one compiled simulator per session."""

from __future__ import annotations

import os
import tempfile

import pytest

# keep the test's compiled libraries apart from a user's cache, but share them
# across the session (and across runs on the same machine)
os.environ.setdefault("CROSSWIND_CACHE", os.path.join(tempfile.gettempdir(), "crosswind-test-cache"))

from crosswind.scenarios.inputs import load_scenario  # noqa: E402
from crosswind.symbolic import OperatingPoint  # noqa: E402


@pytest.fixture(scope="session")
def scenario():
    return load_scenario()


@pytest.fixture(scope="session")
def sim(scenario):
    return scenario.simulator()


@pytest.fixture(scope="session")
def linear_scenario():
    """The embedded twin of the baseline with the linearised wheel-rail contact (issue 25)."""
    from crosswind.scenarios.inputs.scenario import DATA

    return load_scenario(DATA / "vehicles" / "hs-baseline-linear.yaml")


@pytest.fixture(scope="session")
def linear_sim(linear_scenario):
    return linear_scenario.simulator()


@pytest.fixture(scope="session")
def op300():
    return OperatingPoint.from_kmh(300, 90)


@pytest.fixture(scope="session")
def calibration():
    from crosswind.scenarios.inputs import load_calibration

    return load_calibration()

