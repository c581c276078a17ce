"""One operating point, one gust: max windward unloading (multibody or quasi-static), optional time series."""

from __future__ import annotations

import csv
import dataclasses
import io
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from crosswind.reports.figures import gust_response
from crosswind.symbolic import quasistatic
from crosswind.symbolic.parameters import OperatingPoint
from crosswind.symbolic.simulate import GustResult

from ..inputs import Scenario
from ..outputs.outdir import atomic_write_text, owns_output

MODELS = ("mbd", "quasi-static")
BACKENDS = ("compiled", "vm")
#: the time-series CSV's columns (one row per output sample)
SERIES_COLUMNS = ("t_s", "wind_ms", "dq_q0_front", "dq_q0_rear", "dq_q0_front_raw", "dq_q0_rear_raw",
                  *(f"Q_{i}{s}_n" for i in range(1, 5) for s in "ab"))


@dataclass(frozen=True)
class SimulationRun:
    """The assessed gust response at one operating point (status 'no-equilibrium': the vehicle overturns)."""

    vehicle: str
    speed_kmh: float
    wind_angle_deg: float
    anc_ms2: float
    cant_mm: float
    gust_peak_ms: float
    mean_wind_ms: float
    model: str
    backend: str
    limit: float
    status: str
    max_dq_q0: float | None
    bogie: int | None  # 1 front, 2 rear
    t_max_s: float | None
    vehicle_average_dq_q0: float | None = None  # quasi-static model only
    reason: str = ""
    provenance: dict = field(default_factory=dict)
    files: dict = field(default_factory=dict)  # kind -> path of what was written
    history: GustResult | None = field(default=None, repr=False, compare=False)

    @property
    def assessed(self) -> bool:
        """A result a user can act on: a maximum, or overturning under the mean wind."""
        return self.status in ("ok", "no-equilibrium")

    def to_json(self) -> dict:
        return {"speed_kmh": self.speed_kmh, "wind_angle_deg": self.wind_angle_deg, "anc_ms2": self.anc_ms2,
                "cant_mm": self.cant_mm, "gust_peak_ms": self.gust_peak_ms, "mean_wind_ms": self.mean_wind_ms,
                "model": self.model, "limit": self.limit, "vehicle": self.vehicle, "provenance": self.provenance,
                "max_dq_q0": self.max_dq_q0, "bogie": self.bogie, "t_max_s": self.t_max_s, "status": self.status,
                "backend": self.backend, "reason": self.reason,
                "vehicle_average_dq_q0": self.vehicle_average_dq_q0,
                "files": {k: str(v) for k, v in self.files.items()}}

    def rows(self) -> list[dict]:
        """The time series as the CSV holds it (values rounded as written); empty without a history."""
        if self.history is None or self.history.status != "ok":
            return []
        return [{c: float(v) for c, v in zip(SERIES_COLUMNS, row)} for row in _series_text(self.history)]

    def plot(self, path: Path) -> Path:
        """Wind seen by the car and ΔQ/Q0 per bogie against time, as a PNG."""
        if self.history is None or self.history.status != "ok":
            raise ValueError(f"no time series to plot (status {self.status})")
        h = self.history
        return gust_response(h.t_s, h.wind_ms, h.dq_q0, self.limit, Path(path), self.title(), h.dq_q0_raw)

    def title(self) -> str:
        return (f"{self.speed_kmh:g} km/h, wind {self.wind_angle_deg:g}°, a_nc {self.anc_ms2:g} m/s², "
                f"gust {self.gust_peak_ms:g} m/s")


def _series_text(h: GustResult) -> list[list[str]]:
    rows = np.vstack([h.t_s, h.wind_ms, h.dq_q0, h.dq_q0_raw, h.wheel_loads_n]).T
    return [[f"{v:.6g}" for v in row] for row in rows]


def write_series(run: SimulationRun, out_dir: Path) -> dict[str, Path]:
    """time_series.csv and time_series.png of a simulation with a history."""
    buffer = io.StringIO(newline="")
    w = csv.writer(buffer)
    w.writerow(SERIES_COLUMNS)
    w.writerows(_series_text(run.history))
    csv_path = atomic_write_text(Path(out_dir) / "time_series.csv", buffer.getvalue())
    return {"csv": csv_path, "png": run.plot(Path(out_dir) / "time_series.png")}


@owns_output()
def simulate(scenario: Scenario, op: OperatingPoint, gust_peak_ms: float, model: str = "mbd",
             backend: str = "compiled", out_dir: Path | None = None) -> SimulationRun:
    """Assess one gust; with ``out_dir`` the time series is written there (multibody model only)."""
    limit = scenario.env.unloading_limit
    # km/h and mm as the user gave them (SI inside: the round trip through m/s leaves 1e-14 of noise)
    common = {"vehicle": scenario.vehicle.name, "speed_kmh": round(op.speed_kmh, 9),
              "wind_angle_deg": op.wind_angle_deg, "anc_ms2": op.anc_ms2, "cant_mm": round(op.cant_m * 1000.0, 9), "gust_peak_ms": gust_peak_ms,
              "mean_wind_ms": scenario.wind.mean_wind_ms(gust_peak_ms), "model": model, "limit": limit,
              "provenance": scenario.provenance()}
    if model == "quasi-static":
        qs = quasistatic.unloading(scenario.vehicle, scenario.env, op, gust_peak_ms)
        return SimulationRun(**common, backend="python", status="ok", max_dq_q0=qs.max_dq_q0,
                             bogie=1 if qs.front >= qs.rear else 2, t_max_s=None, vehicle_average_dq_q0=qs.vehicle)
    h = scenario.simulator(backend).simulate(op, gust_peak_ms)
    common["mean_wind_ms"] = h.mean_wind_ms
    run = SimulationRun(**common, backend=h.backend, status=str(h.status), max_dq_q0=h.max_dq_q0, bogie=h.bogie,
                        t_max_s=h.t_max_s, reason=h.reason, history=h)
    if out_dir is not None and run.status == "ok":
        run = dataclasses.replace(run, files=write_series(run, out_dir))
    return run
