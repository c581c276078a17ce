"""The vehicle's CWC surface over speed × wind angle × a_nc (line-risk.md §2), and its interpolation.

The nodes are ordinary CWC points, computed by the existing root search
(``symbolic.cwc_table``) through whatever executor the caller passes.  The
surface is linear in speed and wind angle and linear between the computed
a_nc values.  Node outcomes other than a CWC are mapped as follows:

* ``below the limit at the bracket top``: the CWC lies above the bracket
  top; the bracket top is used (a lower bound of the CWC, so conservative);
* ``exceeds the limit without wind``: CWC 0 (every passage exceeds);
* ``beyond the coefficient table`` and failed searches: NaN, not assessed.
  A sector whose interpolation touches such a node is counted as not
  assessed: a non-conservative gap, never a zero risk.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import pickle
from dataclasses import dataclass

import numpy as np
from crosswind.symbolic.cwc_table import CwcJob, CwcPoint
from crosswind.symbolic.fmi import FmuVehicle
from crosswind.symbolic.grid import GridPoint
from crosswind.symbolic.parameters import MIN_SPEED_KMH, Provenance
from crosswind.symbolic.status import CwcStatus

#: wind angles of the surface [deg]; outside this range a gust cannot overturn at a finite speed (no CWC)
ANGLE_MIN_DEG, ANGLE_MAX_DEG, ANGLE_STEP_DEG = 10.0, 170.0, 10.0
#: largest speed step between surface nodes [km/h]
MAX_SPEED_STEP_KMH = 20.0
#: the mark surface nodes carry in the results file
SURFACE_MARK = "S"
_ANONYMOUS = Provenance("", "assumed")


class NoTargets:
    """The target set of a surface: there is none (the results file's rcwc column stays empty)."""

    name = "none"

    def target(self, point: GridPoint) -> float:
        return math.nan


def surface_axes(floor_kmh: float, top_kmh: float, ancs_ms2) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(speeds [km/h], wind angles [deg], a_nc values [m/s²]) of the surface a line needs.

    Speeds run from the restriction floor to the highest line speed in equal
    steps of at most MAX_SPEED_STEP_KMH; a_nc holds 0 and every value given.
    """
    if floor_kmh < MIN_SPEED_KMH - 1e-9:
        raise ValueError(f"surface floor {floor_kmh:g} km/h is below the model's range ({MIN_SPEED_KMH:.0f} km/h)")
    top_kmh = max(top_kmh, floor_kmh)
    steps = max(1, math.ceil((top_kmh - floor_kmh) / MAX_SPEED_STEP_KMH - 1e-9)) if top_kmh > floor_kmh else 0
    speeds = np.round(np.linspace(floor_kmh, top_kmh, steps + 1), 6)
    angles = np.arange(ANGLE_MIN_DEG, ANGLE_MAX_DEG + 0.5 * ANGLE_STEP_DEG, ANGLE_STEP_DEG)
    ancs = np.array(sorted({0.0, *(round(float(a), 6) for a in ancs_ms2)}))
    return speeds, angles, ancs


def surface_nodes(speeds_kmh, angles_deg, ancs_ms2) -> list[GridPoint]:
    """The nodes as grid points, condition (a_nc, angle) by condition, speeds increasing."""
    return [GridPoint(float(a), float(b), float(s), SURFACE_MARK) for a in ancs_ms2 for b in angles_deg
            for s in speeds_kmh]


def content_key(job: CwcJob, cant_m: float, version: str = "") -> str:
    """Key of a surface: the vehicle's and wind model's *values* (not their names), settings, cant, code version."""
    v = job.vehicle
    if isinstance(v, FmuVehicle):  # an FMU's content: its bytes and how it is bound and driven
        vehicle = v.content()
    else:
        aero = dataclasses.replace(v.aerodynamics, name="", provenance=_ANONYMOUS)
        vehicle = dataclasses.replace(v, name="", provenance=_ANONYMOUS, calibration_factors={}, aerodynamics=aero)
    wind = dataclasses.replace(job.wind, name="", provenance=_ANONYMOUS)
    anonymous = dataclasses.replace(job, vehicle=vehicle, wind=wind)
    return hashlib.sha256(pickle.dumps(("cwc-surface", anonymous, round(float(cant_m), 9), version))).hexdigest()


def node_value(point: CwcPoint, bracket_top_ms: float) -> float:
    """The CWC a node contributes to the surface [m/s] (NaN: not assessed)."""
    if point.status == CwcStatus.OK and point.cwc_ms is not None:
        return float(point.cwc_ms)
    if point.status == CwcStatus.BELOW_AT_TOP:
        return float(bracket_top_ms)
    if point.status == CwcStatus.EXCEEDS_WITHOUT_WIND:
        return 0.0
    return math.nan


@dataclass(frozen=True)
class CwcSurface:
    """CWC [m/s] on nodes (a_nc, speed, angle) for one cant; NaN where not assessed."""

    speeds_kmh: np.ndarray  # (S,)
    angles_deg: np.ndarray  # (B,)
    ancs_ms2: np.ndarray  # (A,), 0 first
    cwc_ms: np.ndarray  # (A, S, B)
    status: np.ndarray  # (A, S, B) of str
    cant_m: float = 0.15
    bracket_top_ms: float = 80.0

    @classmethod
    def from_points(cls, points, speeds_kmh, angles_deg, ancs_ms2, cant_m: float, bracket_top_ms: float) -> CwcSurface:
        by_key = {p.key: p for p in points}
        shape = (len(ancs_ms2), len(speeds_kmh), len(angles_deg))
        cwc = np.full(shape, np.nan)
        status = np.full(shape, str(CwcStatus.FAILED), dtype=object)
        for i, a in enumerate(ancs_ms2):
            for j, s in enumerate(speeds_kmh):
                for k, b in enumerate(angles_deg):
                    p = by_key.get((float(a), float(b), float(s)))
                    if p is not None:
                        cwc[i, j, k] = node_value(p, bracket_top_ms)
                        status[i, j, k] = str(p.status)
        return cls(np.asarray(speeds_kmh, float), np.asarray(angles_deg, float), np.asarray(ancs_ms2, float), cwc,
                   status, cant_m, bracket_top_ms)

    def not_assessed(self) -> list[tuple[float, float, float, str]]:
        """(a_nc, speed, angle, status) of every node without a usable CWC."""
        idx = np.argwhere(np.isnan(self.cwc_ms))
        return [(float(self.ancs_ms2[i]), float(self.speeds_kmh[j]), float(self.angles_deg[k]), str(self.status[i, j, k]))
                for i, j, k in idx]

    def interpolate(self, speed_kmh, angle_deg, anc_ms2) -> tuple[np.ndarray, np.ndarray]:
        """(CWC [m/s], assessed) at any broadcastable arrays of points.

        Outside 10°-170° there is no CWC (inf, assessed); a point whose
        interpolation touches a not-assessed node gets NaN and assessed False.
        """
        value = np.zeros(np.broadcast(speed_kmh, angle_deg, anc_ms2).shape)
        touched_nan = np.zeros(value.shape, dtype=bool)
        for a_index, s_index, b_index, w in self.corners(speed_kmh, angle_deg, anc_ms2):
            node = self.cwc_ms[a_index, s_index, b_index]
            bad = np.isnan(node)
            value += np.where(w > 0, w * np.where(bad, 0.0, node), 0.0)
            touched_nan |= (w > 0) & bad
        angle = np.broadcast_to(np.asarray(angle_deg, float), value.shape)
        outside = (angle < ANGLE_MIN_DEG - 1e-9) | (angle > ANGLE_MAX_DEG + 1e-9)
        value = np.where(outside, np.inf, np.where(touched_nan, np.nan, value))
        return value, outside | ~touched_nan

    def corners(self, speed_kmh, angle_deg, anc_ms2):
        """The 8 corners of each point's interpolation: (a_nc index, speed index, angle index, weight) arrays.

        The interpolated CWC is Σ weight·node: linear in the node values whatever the clipping to the axes'
        ends (the clipping moves the weights, never makes them depend on the nodes).
        """
        speed, angle, anc = np.broadcast_arrays(np.asarray(speed_kmh, float), np.asarray(angle_deg, float),
                                                np.asarray(anc_ms2, float))
        for a_index, a_weight in _bracket(self.ancs_ms2, anc):
            for s_index, s_weight in _bracket(self.speeds_kmh, speed):
                for b_index, b_weight in _bracket(self.angles_deg, angle):
                    yield a_index, s_index, b_index, a_weight * s_weight * b_weight


def _bracket(axis: np.ndarray, x: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """[(lower index, weight), (upper index, weight)] of linear interpolation on ``axis`` (clipped to its ends)."""
    n = len(axis)
    if n == 1:
        return [(np.zeros(x.shape, dtype=int), np.ones(x.shape))]
    xc = np.clip(x, axis[0], axis[-1])
    i = np.clip(np.searchsorted(axis, xc, side="right") - 1, 0, n - 2)
    w = (xc - axis[i]) / (axis[i + 1] - axis[i])
    return [(i, 1.0 - w), (i + 1, w)]
