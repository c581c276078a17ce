"""Records in a turbulent wind: equilibrium under the mean wind U, run-in, assessed record (stochastic-wind.md §1-2).

The Simulator's own ``simulate`` assesses a whole gust history; a turbulent
record needs the operating point's wind angle (the field's coherence and
advection depend on it), one equilibrium shared by every realisation at the
same U, and a maximum over the assessed part only.  This driver uses the
Simulator's public pieces (parameters, equilibrium, integrate) for that.

The wind of the K realisations at one level is built first, as one (K × n)
array on the model's macro-step grid, and then integrated history by
history: a batched entry point (K histories per call) replaces the loop in
``integrate_histories`` without touching the rest.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .assessment import governing, lowpass, unloading
from .parameters import OperatingPoint
from .simulate import BeyondTable, Simulator
from .status import SimulationStatus
from .wind.turbulent import RealisationKey, TurbulentWind, level_key, point_key


@dataclass(frozen=True)
class RecordResult:
    """The assessed maximum of one realisation (bogie-wise ΔQ/Q0, filtered, over the assessed record).

    ``censored``: the record has no maximum because it is beyond the limit
    from the start (no equilibrium under U, or the equilibrium already at or
    above the limit); fragility fits take it as censored above the limit.
    """

    max_dq_q0: float
    bogie: int
    t_max_s: float
    mean_wind_ms: float
    status: SimulationStatus
    censored: bool
    key: RealisationKey
    reason: str = ""
    integrated: bool = False  # the record was simulated (not decided before: no equilibrium, or beyond the limit)


def record_keys(base_seed: int, op: OperatingPoint, mean_wind_ms: float, indices: Sequence[int]) -> list[RealisationKey]:
    """The keys of realisations ``indices`` at this point and level: the only inputs of their randomness."""
    point = point_key(op.speed_ms, op.wind_angle_deg, op.anc_ms2)
    return [RealisationKey(int(base_seed), point, level_key(mean_wind_ms), int(i)) for i in indices]


def record_time_grid_s(wind: TurbulentWind, macro_dt_s: float) -> np.ndarray:
    """Sample times [s] of a record: 0 (equilibrium) to run-in + record, on the macro-step grid."""
    n = int(math.ceil((wind.run_in_s + wind.record_s) / macro_dt_s - 1e-9))
    return np.arange(n + 1) * macro_dt_s


def wind_samples_ms(sim: Simulator, wind: TurbulentWind, op: OperatingPoint, mean_wind_ms: float,
                    keys: Sequence[RealisationKey]) -> np.ndarray:
    """The wind each realisation's car sees on the macro-step grid: rows keys, columns ``record_time_grid_s``."""
    t = record_time_grid_s(wind, sim.model.structure.macro_dt_s)
    car = sim.vehicle.car_body.length_m
    return np.vstack([wind.realisation(mean_wind_ms, op.speed_ms, op.wind_angle_deg, car, k).wind_ms(t, sim.offsets_m)
                      for k in keys])


def integrate_histories(sim: Simulator, op: OperatingPoint, x0: np.ndarray, wheel_loads0_n: np.ndarray,
                        winds_ms: np.ndarray) -> list[np.ndarray]:
    """Wheel loads (8 × samples) of each row of ``winds_ms`` from the state x0: every history in one call of
    the batched compiled march (structure of arrays, issue 18), not one Python call each."""
    march = sim.march_batch(op, np.ascontiguousarray(winds_ms, dtype=float), x0)
    return [march.wheel_loads_n[k] for k in range(len(winds_ms))]


def integrate_one_by_one(sim: Simulator, op: OperatingPoint, x0: np.ndarray, wheel_loads0_n: np.ndarray,
                         winds_ms: np.ndarray) -> list[np.ndarray]:
    """The same through one ``integrate`` call per history (the reference the batched march is tested on)."""
    p = sim.parameters(op)
    return [sim.integrate(p, x0, row, wheel_loads0_n)[0] for row in winds_ms]


def _check_table(sim: Simulator, op: OperatingPoint, winds_ms: np.ndarray) -> None:
    p = sim.parameters(op)
    beta_max = max(float(sim.model.functions["aero"](w, p)[1]) for w in (float(winds_ms.max()), float(winds_ms.min())))
    table = sim.vehicle.model_coefficients()
    if beta_max > table.beta_deg[-1] + 1e-9:
        raise BeyondTable(f"yaw angle {beta_max:.1f} deg exceeds the coefficient table '{table.name}' "
                          f"(up to {table.beta_deg[-1]:g} deg) in a turbulent record")


def assess(sim: Simulator, wheel_loads_n: np.ndarray, t_s: np.ndarray, assessed_from_s: float
           ) -> tuple[float, int, float] | None:
    """(max ΔQ/Q0, bogie, time) over t ≥ ``assessed_from_s`` of the filtered signal; None when non-finite."""
    raw = unloading(wheel_loads_n, sim.q0_n)
    if raw.shape[1] < len(t_s) or not np.all(np.isfinite(raw)):
        return None
    filtered = lowpass(raw, 1.0 / sim.model.structure.macro_dt_s, sim.env.filter_hz, sim.env.filter_order)
    keep = t_s >= assessed_from_s - 1e-9
    return governing(filtered[:, keep], t_s[keep])


def run_records(sim: Simulator, op: OperatingPoint, mean_wind_ms: float, keys: Sequence[RealisationKey],
                wind: TurbulentWind | None = None) -> list[RecordResult]:
    """One record per key at mean wind U, all from the one equilibrium under U.

    ``wind`` defaults to the simulator's wind model (which must then be turbulent).
    """
    wind = wind or sim.wind
    if not isinstance(wind, TurbulentWind):
        raise TypeError(f"run_records needs a turbulent wind model, got {type(wind).__name__}")
    eq = sim.equilibrium(op, mean_wind_ms)
    limit = sim.env.unloading_limit

    def same(status, censored, reason="", value=math.nan):
        return [RecordResult(value, 0, math.nan, mean_wind_ms, status, censored, k, reason) for k in keys]

    if eq.status == SimulationStatus.NO_EQUILIBRIUM:
        return same(eq.status, True, "no equilibrium under the mean wind")
    if eq.status != SimulationStatus.OK:
        return same(eq.status, False, f"no static equilibrium found under {mean_wind_ms:.2f} m/s ({eq.method})")
    steady = float(unloading(eq.wheel_loads_n[:, None], sim.q0_n).max())
    if steady >= limit:
        return same(SimulationStatus.OK, True, f"beyond the limit at equilibrium (ΔQ/Q0 {steady:.3f})")
    winds = wind_samples_ms(sim, wind, op, mean_wind_ms, keys)
    _check_table(sim, op, winds)
    t = record_time_grid_s(wind, sim.model.structure.macro_dt_s)
    out = []
    for key, wheel in zip(keys, integrate_histories(sim, op, eq.state, eq.wheel_loads_n, winds)):
        found = assess(sim, wheel, t, wind.run_in_s)
        if found is None:
            out.append(RecordResult(math.nan, 0, math.nan, mean_wind_ms, SimulationStatus.FAILED, False, key,
                                    "the integration blew up (non-finite wheel loads)", integrated=True))
        else:
            out.append(RecordResult(found[0], found[1], found[2], mean_wind_ms, SimulationStatus.OK, False, key,
                                    integrated=True))
    return out


def level_maxima(results: Sequence[RecordResult]) -> tuple[np.ndarray, np.ndarray, int]:
    """(maxima, censored flags, failures) of one level's records for a fragility fit; failures left out."""
    kept = [r for r in results if r.status != SimulationStatus.FAILED or r.censored]
    maxima = np.array([r.max_dq_q0 for r in kept], dtype=float)
    censored = np.array([r.censored for r in kept], dtype=bool)
    return maxima, censored, len(results) - len(kept)
