"""The optimisers' evaluation records: one frozen dataclass per kind of log line or iteration.

Each record is what one line of a JSON-lines log holds (``to_json`` writes
exactly the keys and order the logs have always had, ``from_json`` reads such
a line back), so logs written before the records existed resume unchanged.
This is the one module of ``optimise/`` that ``reports/`` may read: reports
are built from these records, never from string-keyed dicts.

Units: ``y`` are responses max ΔQ/Q0 (dimensionless), ``J`` the objectives
built from them, ``wall_s`` seconds, ``frequency_hz`` the car-body vertical
frequency, ``x_unit`` points of the unit cube of the design space.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

__all__ = ["BOEntry", "GPHyper", "Iteration", "ResponseRecord", "Stage2Entry", "Stage2Iteration", "Trajectory",
           "floats", "optional_floats"]


def floats(values) -> tuple[float, ...]:
    return tuple(float(v) for v in values)


def optional_floats(values) -> tuple[float | None, ...]:
    """Floats with None kept (a failed simulation's response is logged as null)."""
    return tuple(None if v is None else float(v) for v in values)


def _list(values) -> list | None:
    return None if values is None else list(values)


@dataclass(frozen=True)
class GPHyper:
    """The GP hyperparameters a batch of proposals was made with, and how many data they were fitted on."""

    params: tuple[float, ...]
    n: int

    def to_json(self) -> dict:
        return {"params": list(self.params), "n": self.n}

    @classmethod
    def from_json(cls, d: Mapping) -> GPHyper:
        return cls(floats(d["params"]), int(d["n"]))


# keys of a stage-1 evaluation beyond the loop's own, in the order they are logged
_STAGE1_KEYS = ("y", "statuses", "x", "frequency_hz", "wall_s")
_BO_KEYS = ("index", "batch", "source", "x_unit", "J", "status", "gp") + _STAGE1_KEYS


@dataclass(frozen=True)
class BOEntry:
    """One evaluation of the Bayesian optimisation (stage 1, or any objective on the unit cube).

    ``J`` is None for a failed evaluation (``status`` "failed"); ``gp`` is the
    record of the hyperparameters that proposed it (absent in the initial
    design).  The stage-1 fields are None for other objectives, whose own
    fields are kept in ``extra``.
    """

    index: int
    batch: int
    source: str  # initial | ei | lcb
    x_unit: tuple[float, ...]
    J: float | None
    status: str  # ok | failed
    y: tuple[float | None, ...] | None = None  # responses at the calibration points
    statuses: tuple[str, ...] | None = None
    x: Mapping[str, float] | None = None  # the design point in physical values, by variable name
    frequency_hz: float | None = None
    wall_s: float | None = None
    extra: Mapping[str, object] = field(default_factory=lambda: MappingProxyType({}))
    gp: GPHyper | None = None

    @property
    def ok(self) -> bool:
        return self.status == "ok" and self.J is not None

    def to_json(self) -> dict:
        out = {"index": self.index, "batch": self.batch, "source": self.source, "x_unit": list(self.x_unit),
               "J": self.J, "status": self.status}
        for key in _STAGE1_KEYS:
            value = getattr(self, key)
            if value is not None:
                out[key] = dict(value) if key == "x" else (_list(value) if isinstance(value, tuple) else value)
        out.update(self.extra)
        if self.gp is not None:
            out["gp"] = self.gp.to_json()
        return out

    @classmethod
    def from_json(cls, d: Mapping) -> BOEntry:
        return cls(int(d["index"]), int(d["batch"]), str(d["source"]), floats(d["x_unit"]),
                   None if d.get("J") is None else float(d["J"]), str(d["status"]),
                   None if d.get("y") is None else optional_floats(d["y"]),
                   None if d.get("statuses") is None else tuple(d["statuses"]),
                   None if d.get("x") is None else MappingProxyType({k: float(v) for k, v in d["x"].items()}),
                   None if d.get("frequency_hz") is None else float(d["frequency_hz"]),
                   None if d.get("wall_s") is None else float(d["wall_s"]),
                   MappingProxyType({k: v for k, v in d.items() if k not in _BO_KEYS}),
                   None if d.get("gp") is None else GPHyper.from_json(d["gp"]))


@dataclass(frozen=True)
class Stage2Entry:
    """One simulated knot-factor point of stage 2: the initial design, or one verify iteration's NLP optimum.

    ``J`` = Σ (y_k − limit)² and ``violation`` (the largest shortfall below the
    limit) are None for a failed point.  The NLP fields are set on ``source``
    "nlp" entries only.
    """

    index: int
    source: str  # initial | nlp
    x_unit: tuple[float, ...]
    factors: tuple[float, ...]  # the knot factors (physical values of x_unit)
    y: tuple[float | None, ...]
    statuses: tuple[str, ...]
    status: str
    J: float | None
    violation: float | None
    wall_s: float
    iteration: int | None = None
    predicted: tuple[float, ...] | None = None  # GP means at the optimum
    spread: tuple[float, ...] | None = None  # GP standard deviations there
    nlp_status: str | None = None  # Ipopt's return status
    nlp_objective: float | None = None  # the predicted Σ (mean − limit)²
    tighten: tuple[float, ...] | None = None  # constraint offsets the NLP was solved with
    radius: float | None = None  # its trust region in the unit cube
    gp_hyper: tuple[tuple[float, ...], ...] | None = None  # per calibration point
    tighten_next: tuple[float, ...] | None = None  # the offsets the next iteration uses

    _NLP = ("iteration", "predicted", "spread", "nlp_status", "nlp_objective", "tighten", "radius", "gp_hyper",
            "tighten_next")

    def to_json(self) -> dict:
        out = {"index": self.index, "source": self.source, "x_unit": list(self.x_unit), "factors": list(self.factors),
               "y": list(self.y), "statuses": list(self.statuses), "status": self.status, "J": self.J,
               "violation": self.violation, "wall_s": self.wall_s}
        if self.iteration is not None:
            for key in self._NLP:
                value = getattr(self, key)
                out[key] = [list(h) for h in value] if key == "gp_hyper" else (
                    list(value) if isinstance(value, tuple) else value)
        return out

    @classmethod
    def from_json(cls, d: Mapping) -> Stage2Entry:
        nlp = {}
        if d.get("iteration") is not None:
            nlp = {"iteration": int(d["iteration"]), "predicted": floats(d["predicted"]),
                   "spread": floats(d["spread"]), "nlp_status": str(d["nlp_status"]),
                   "nlp_objective": float(d["nlp_objective"]), "tighten": floats(d["tighten"]),
                   "radius": float(d["radius"]), "gp_hyper": tuple(floats(h) for h in d["gp_hyper"]),
                   "tighten_next": None if d.get("tighten_next") is None else floats(d["tighten_next"])}
        return cls(int(d["index"]), str(d["source"]), floats(d["x_unit"]), floats(d["factors"]),
                   optional_floats(d["y"]), tuple(d["statuses"]), str(d["status"]),
                   None if d.get("J") is None else float(d["J"]),
                   None if d.get("violation") is None else float(d["violation"]), float(d["wall_s"]), **nlp)


@dataclass(frozen=True)
class Stage2Iteration:
    """One verify iteration of stage 2 as the summary and the report show it."""

    iteration: int
    J: float | None  # simulated Σ (y_k − limit)²
    violation: float | None  # worst simulated shortfall
    nlp: str  # Ipopt's return status
    predicted_J: float | None  # the GPs' prediction of J

    def to_json(self) -> dict:
        return {"iteration": self.iteration, "J": self.J, "violation": self.violation, "nlp": self.nlp,
                "predicted_J": self.predicted_J}

    @classmethod
    def from_json(cls, d: Mapping) -> Stage2Iteration:
        return cls(int(d["iteration"]), d.get("J"), d.get("violation"), str(d["nlp"]), d.get("predicted_J"))

    @classmethod
    def of(cls, e: Stage2Entry) -> Stage2Iteration:
        return cls(e.iteration, e.J, e.violation, e.nlp_status, e.nlp_objective)


@dataclass(frozen=True)
class ResponseRecord:
    """One response set of the gradient calibration: y at every calibration point, and its Jacobian (16 × d)
    when one was asked for (``kind`` "jacobian-exact" or "jacobian-fd"; "value" without)."""

    index: int
    kind: str
    x_unit: tuple[float, ...]
    y: tuple[float, ...]
    statuses: tuple[str, ...]
    J: float  # Σ (y_k − limit)²
    jacobian: tuple[tuple[float, ...], ...] | None
    wall_s: float
    simulations: int

    def to_json(self) -> dict:
        return {"index": self.index, "kind": self.kind, "x_unit": list(self.x_unit), "y": list(self.y),
                "statuses": list(self.statuses), "J": self.J,
                "jacobian": None if self.jacobian is None else [list(row) for row in self.jacobian],
                "wall_s": self.wall_s, "simulations": self.simulations}

    @classmethod
    def from_json(cls, d: Mapping) -> ResponseRecord:
        jac = d.get("jacobian")
        return cls(int(d["index"]), str(d["kind"]), floats(d["x_unit"]), floats(d["y"]), tuple(d["statuses"]),
                   float(d["J"]), None if jac is None else tuple(floats(row) for row in jac), float(d["wall_s"]),
                   int(d["simulations"]))


@dataclass(frozen=True)
class Iteration:
    """One SLSQP iterate of the gradient calibration."""

    J: float  # Σ (y_k − limit)² at the iterate
    worst_violation: float  # max(0, limit − min y_k)
    frequency_hz: float

    def to_json(self) -> dict:
        return {"J": self.J, "worst_violation": self.worst_violation, "frequency_hz": self.frequency_hz}

    @classmethod
    def from_json(cls, d: Mapping) -> Iteration:
        return cls(float(d["J"]), float(d["worst_violation"]), float(d.get("frequency_hz", float("nan"))))


@dataclass(frozen=True)
class Trajectory:
    """One Morris trajectory of the screening: its d + 1 points and their responses."""

    index: int
    x_unit: tuple[tuple[float, ...], ...]
    y: tuple[float, ...]
    statuses: tuple[str, ...]

    def to_json(self) -> dict:
        return {"index": self.index, "x_unit": [list(p) for p in self.x_unit], "y": list(self.y),
                "statuses": list(self.statuses)}

    @classmethod
    def from_json(cls, d: Mapping) -> Trajectory:
        return cls(int(d["index"]), tuple(floats(p) for p in d["x_unit"]), floats(d["y"]), tuple(d["statuses"]))


def headline_probability(probabilities) -> float:
    """The probability a table is summarised at: 0.5 when requested (the one the 0.85-1.15 band of
    stochastic-wind.md §5 is about), else the first requested."""
    return next((float(p) for p in probabilities if abs(p - 0.5) < 1e-12), float(probabilities[0]))


def column_tag(p: float) -> str:
    """The CSV column prefix of a probabilistic CWC at probability p: 0.5 -> 'cwc_p50', 0.025 -> 'cwc_p2_5'."""
    return f"cwc_p{p * 100:g}".replace(".", "_")
