"""The line-risk mathematics (line-risk.md §2, §5) on synthetic CWC surfaces: no simulation needed."""

from __future__ import annotations

import math

import numpy as np
import pytest
from crosswind.optimise.risk import CwcSurface, Section, Threshold, WindClimate, assess_line, restricted_speeds
from crosswind.optimise.risk.assess import anc_at_speed, wrap_deg
from crosswind.optimise.risk.inputs import SectionArrays
from crosswind.optimise.risk.surface import surface_axes
from crosswind.symbolic.parameters import Provenance

PROV = Provenance("test", "illustrative")


def surface(cwc=None, floor=120.0, top=300.0, ancs=(0.5,), cant_m=0.15) -> CwcSurface:
    """A smooth synthetic surface: CWC falls with speed, with a_nc and towards β_w = 90°."""
    speeds, angles, anc_axis = surface_axes(floor, top, ancs)
    s, b, a = np.meshgrid(speeds, angles, anc_axis, indexing="ij")
    values = cwc(s, b, a) if cwc else 45.0 - 0.04 * (s - 120.0) - 8.0 * np.sin(np.radians(b)) - 4.0 * a
    values = np.transpose(values, (2, 0, 1)).copy()  # (a_nc, speed, angle)
    status = np.full(values.shape, "ok", dtype=object)
    return CwcSurface(speeds, angles, anc_axis, values, status, cant_m)


def climate(frequency=None, a=6.0, k=2.0, g=1.3) -> WindClimate:
    f = tuple(frequency) if frequency is not None else tuple([1 / 12] * 12)
    return WindClimate("test", f, tuple([a] * 12), tuple([k] * 12), g, "test", PROV)


def only_from(deg: float) -> list[float]:
    return [1.0 if 30 * i == deg else 0.0 for i in range(12)]


def section(**kw) -> Section:
    base = dict(from_km=0.0, to_km=1.0, speed_kmh=300.0, anc_ms2=0.0, curve="straight", bearing_deg=0.0,
                exposure=1.0, climate="c", trains_per_year=10_000.0, cant_m=0.15, barrier=1.0)
    return Section(**(base | kw))


def arrays(*sections: Section) -> SectionArrays:
    return SectionArrays.of(sections, ["c"])


def risk(sections, surf=None, clim=None, **kw):
    return assess_line(arrays(*sections) if isinstance(sections, list) else sections,
                       {0.15: surf or surface()}, [clim or climate()], **kw)


# ---------------------------------------------------------------- closed form
def test_one_section_one_sector_against_the_closed_form_by_hand():
    """Constant CWC 30 m/s; the wind only from the east; a northbound section, exposure 1.2, G 1.3, A 6, k 2.

    By hand: c·A = 1.2 · 1.3 · 6 = 9.36 m/s; (30 / 9.36)² = 10.2729; p = exp(−10.2729) = 3.4558e-5
    in each direction (β_w = 90° both ways), 10 000 trains each way: 0.34558 per year each.
    """
    flat = surface(lambda s, b, a: np.full(s.shape, 30.0))
    r = risk([section(exposure=1.2)], flat, climate(only_from(90)))
    assert r.p_per_passage[:, 0] == pytest.approx([3.4558e-5, 3.4558e-5], rel=1e-4)
    assert r.exceedances_per_year[:, 0] == pytest.approx([0.34558, 0.34558], rel=1e-4)
    assert r.line_annual_exceedances == pytest.approx(0.69116, rel=1e-4)
    assert list(r.worst_sector_deg[:, 0]) == [90.0, 90.0]
    assert list(r.worst_wind_angle_deg[:, 0]) == [90.0, 90.0]
    assert list(r.worst_cwc_ms[:, 0]) == [30.0, 30.0]


def test_the_wind_angle_and_weibull_shape_follow_the_formula():
    """Wind from 30° on a section heading 330°: β_w = 60° up, 120° down; k = 1.5; per-sector CWC from the surface."""
    surf = surface()
    clim = climate(only_from(30), a=5.0, k=1.5, g=1.25)
    r = risk([section(bearing_deg=330.0, speed_kmh=260.0, exposure=0.9)], surf, clim)
    for d, beta in enumerate((60.0, 120.0)):
        cwc = 45.0 - 0.04 * 140.0 - 8.0 * math.sin(math.radians(beta))
        expected = math.exp(-((cwc / (0.9 * 1.25 * 5.0)) ** 1.5))
        assert r.worst_wind_angle_deg[d, 0] == beta
        assert r.p_per_passage[d, 0] == pytest.approx(expected, rel=1e-9)


def test_wrap_gives_angles_in_the_half_open_range():
    assert list(wrap_deg(np.array([0.0, 180.0, 190.0, -190.0, 360.0, 540.0]))) == [0.0, 180.0, -170.0, 170.0, 0.0,
                                                                                  180.0]


# ---------------------------------------------------------------- monotone
SECTIONS = [section(bearing_deg=b, curve=c, anc_ms2=a) for b in (0.0, 40.0, 95.0, 200.0)
            for c, a in (("straight", 0.0), ("left", 0.5), ("right", 0.5))]


def _p(**kw) -> np.ndarray:
    sections = [Section(**(s.__dict__ | {k: v for k, v in kw.items() if k in s.__dict__})) for s in SECTIONS]
    return risk(sections, kw.get("surf"), kw.get("clim")).p_per_passage


def test_higher_speed_gives_higher_probability():
    assert np.all(_p(speed_kmh=300.0) > _p(speed_kmh=250.0))
    assert np.all(_p(speed_kmh=250.0) > _p(speed_kmh=200.0))


def test_larger_exposure_or_weibull_scale_gives_higher_probability():
    assert np.all(_p(exposure=1.3) > _p(exposure=1.0))
    assert np.all(_p(clim=climate(a=7.0)) > _p(clim=climate(a=6.0)))


def test_a_barrier_lowers_the_probability_and_can_be_switched_off():
    sheltered = [Section(**(s.__dict__ | {"barrier": 0.7})) for s in SECTIONS]
    assert np.all(risk(sheltered).p_per_passage < risk(SECTIONS).p_per_passage)
    assert np.array_equal(risk(sheltered, barrier=False).p_per_passage, risk(SECTIONS).p_per_passage)


def test_a_vehicle_with_lower_cwcs_gives_higher_probability():
    weaker = surface(lambda s, b, a: 43.0 - 0.04 * (s - 120.0) - 8.0 * np.sin(np.radians(b)) - 4.0 * a)
    assert np.all(_p(surf=weaker) > _p())


def test_exposure_zero_gives_zero_probability():
    r = risk([section(exposure=0.0), section(exposure=0.0, curve="left", anc_ms2=0.5)])
    assert np.array_equal(r.p_per_passage, np.zeros((2, 2)))
    assert r.line_annual_exceedances == 0.0


# ---------------------------------------------------------------- curves and sides
def test_anc_applies_only_when_the_wind_pushes_towards_the_outside_of_the_curve():
    """Northbound, curving right: the outside is west. Wind from the east pushes west (a_nc), from the west not.

    The down train (southbound, curving left) has the same outside in space.
    """
    curve = section(curve="right", anc_ms2=0.5)
    assert list(risk([curve], clim=climate(only_from(90))).worst_anc_ms2[:, 0]) == [0.5, 0.5]
    assert list(risk([curve], clim=climate(only_from(270))).worst_anc_ms2[:, 0]) == [0.0, 0.0]
    left = section(curve="left", anc_ms2=0.5)
    assert list(risk([left], clim=climate(only_from(270))).worst_anc_ms2[:, 0]) == [0.5, 0.5]


def test_outside_10_to_170_degrees_there_is_no_cwc():
    r = risk([section(bearing_deg=0.0)], clim=climate(only_from(0)))  # head wind up, tail wind down
    assert np.array_equal(r.p_per_passage, np.zeros((2, 1)))
    assert np.all(np.isinf(r.worst_cwc_ms))


# ---------------------------------------------------------------- surface
def test_interpolated_cwc_at_every_node_equals_the_node():
    rng = np.random.default_rng(3)
    surf = surface(lambda s, b, a: 25.0 + 20.0 * rng.random(s.shape), ancs=(0.4, 0.9))
    a, s, b = np.meshgrid(surf.ancs_ms2, surf.speeds_kmh, surf.angles_deg, indexing="ij")
    value, assessed = surf.interpolate(s, b, a)
    assert np.array_equal(value, surf.cwc_ms) and assessed.all()


def test_interpolation_is_linear_between_nodes():
    surf = surface(ancs=(0.5,))
    value, _ = surf.interpolate(250.0, 85.0, 0.25)
    corners = [surf.cwc_ms[i, j, k] for i in (0, 1) for j in (6, 7) for k in (7, 8)]
    assert surf.speeds_kmh[6] == 240.0 and surf.angles_deg[7] == 80.0
    assert float(value) == pytest.approx(np.mean(corners), rel=1e-12)


def test_a_node_not_assessed_is_a_gap_not_a_zero_risk():
    surf = surface()
    cwc = surf.cwc_ms.copy()
    cwc[0, :, 8] = np.nan  # β_w 90° on straight track
    gappy = CwcSurface(surf.speeds_kmh, surf.angles_deg, surf.ancs_ms2, cwc, surf.status, 0.15)
    r = risk([section()], gappy, climate(only_from(90)))
    assert np.array_equal(r.p_per_passage, np.zeros((2, 1)))
    assert list(r.unassessed_sectors[:, 0]) == [1, 1]
    assert len(gappy.not_assessed()) == len(surf.speeds_kmh)


# ---------------------------------------------------------------- restrictions
def test_restricted_speed_is_the_highest_10_kmh_step_meeting_the_threshold():
    sections = arrays(section(exposure=1.3), section(exposure=0.6), section(exposure=1.2, curve="left", anc_ms2=0.5))
    clim = [climate()]
    surfaces = {0.15: surface()}
    base = assess_line(sections, surfaces, clim)
    threshold = Threshold(1e-6)
    speeds, gaps = restricted_speeds(sections, surfaces, clim, threshold, 120.0, base)
    assert base.p_per_passage[0, 0] > 1e-6 and base.p_per_passage[0, 1] < 1e-6
    assert np.isnan(speeds[:, 1]).all()  # already meets it
    for d, i in ((0, 0), (1, 0), (0, 2)):
        v = speeds[d, i]
        assert 120.0 <= v < 300.0 and v % 10 == 0
        at = [assess_line(sections.replace(speed_kmh=np.full(3, x), anc_ms2=anc_at_speed(
            sections.anc_ms2, sections.cant_accel_ms2, np.full(3, x), sections.speed_kmh)), surfaces, clim
        ).p_per_passage[d, i] for x in (v, v + 10.0)]
        assert at[0] <= 1e-6 < at[1]
    assert not gaps.any()


def test_a_restriction_that_the_floor_cannot_meet_is_minus_infinity():
    sections = arrays(section(exposure=3.0))
    speeds, _ = restricted_speeds(sections, {0.15: surface()}, [climate()], Threshold(1e-12), 200.0)
    assert np.all(speeds == -np.inf)


def test_anc_falls_with_the_square_of_speed_in_the_same_curve():
    anc = anc_at_speed(np.array([0.6, 0.0]), np.array([0.981, 0.981]), np.array([250.0, 250.0]),
                       np.array([300.0, 300.0]))
    assert anc[0] == pytest.approx((0.6 + 0.981) * (250 / 300) ** 2 - 0.981) and anc[1] == 0.0


# ---------------------------------------------------------------- scale
def test_ten_thousand_sections_are_one_vectorised_evaluation(monkeypatch):
    """The interpolation runs once per surface whatever the number of sections, and agrees section by section."""
    rng = np.random.default_rng(11)
    n = 10_000
    curves = rng.choice(["left", "right", "straight"], n)
    many = [section(from_km=i * 0.05, to_km=(i + 1) * 0.05, speed_kmh=float(rng.choice([200, 250, 300])),
                    curve=str(c), anc_ms2=0.0 if c == "straight" else 0.5, bearing_deg=float(rng.uniform(0, 360)),
                    exposure=float(rng.uniform(0.5, 1.6))) for i, c in enumerate(curves)]
    calls = {"n": 0}
    original = CwcSurface.interpolate

    def counting(self, *args):
        calls["n"] += 1
        return original(self, *args)

    monkeypatch.setattr(CwcSurface, "interpolate", counting)
    r = risk(many)
    assert calls["n"] == 1 and r.p_per_passage.shape == (2, n)
    for i in rng.choice(n, 5, replace=False):
        one = risk([many[i]])
        assert np.allclose(one.p_per_passage[:, 0], r.p_per_passage[:, i], rtol=1e-12, atol=0)


def test_a_threshold_per_year_uses_the_expected_exceedances_of_each_direction():
    sections = arrays(section(exposure=1.3, trains_per_year=50_000.0))
    surfaces, clim = {0.15: surface()}, [climate()]
    base = assess_line(sections, surfaces, clim)
    per_year = float(base.exceedances_per_year.max())
    speeds, _ = restricted_speeds(sections, surfaces, clim, Threshold(per_year / 10, "year"), 120.0, base)
    assert np.all(np.isfinite(speeds)) and np.all(speeds < 300.0)
    loose, _ = restricted_speeds(sections, surfaces, clim, Threshold(per_year * 2, "year"), 120.0, base)
    assert np.isnan(loose).all()

