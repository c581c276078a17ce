"""Named, unit-carrying model variables (Modelica/FMI style).

Every parameter, state, input and output of the vehicle model is a
``Variable`` with a name, a unit, a causality and a description, so the model
can be listed, documented, and handed to ``casadi.DaeBuilder`` or an FMU
exporter without guessing what a vector entry means.

Units come from the quantity table (``symbolic.quantities``) for every
quantity it describes; other names (states, outputs) carry their unit as a
suffix (``mass_kg``, ``vertical_stiffness_per_bogie_n_m``), and a test keeps
the table's units and the suffixes in agreement.  Dimensionless quantities
are listed by name; a name that neither ends in a known unit nor is a known
dimensionless quantity is an error, so a typo such as ``mass_kgs`` cannot
slip through as unit "1".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .quantities import QUANTITIES

# longest suffix first, so "_nm_rad" wins over "_rad"
UNIT_SUFFIXES = (
    ("_kg_m3", "kg/m3"),
    ("_nm_rad", "N.m/rad"),
    ("_kgm2", "kg.m2"),
    ("_ns_m", "N.s/m"),
    ("_n_m", "N/m"),
    ("_nm2", "N.m2"),
    ("_ms2", "m/s2"),
    ("_1_m", "1/m"),
    ("_m2", "m2"),
    ("_rad", "rad"),
    ("_deg", "deg"),
    ("_kmh", "km/h"),
    ("_hz", "Hz"),
    ("_kg", "kg"),
    ("_nm", "N.m"),
    ("_ms", "m/s"),
    ("_mm", "mm"),
    ("_m", "m"),
    ("_n", "N"),
    ("_s", "s"),
)

#: leaf names of quantities without a unit
DIMENSIONLESS = frozenset({
    "friction_coefficient", "conicity", "contact_angle_parameter", "scale",
    "C_Fx", "C_Fy", "C_Fz", "C_Mx", "C_My", "C_Mz",
    "dq_q0", "max_dq_q0", "unloading_limit", "peak_factor", "turbulence_intensity", "decay_constant",
    "start_fraction", "order", "exposure", "barrier", "gust_factor",
})


class UnknownUnit(ValueError):
    """A variable name that carries no known unit suffix and is not a known dimensionless quantity."""


def unit_of(name: str) -> str:
    """Unit of a quantity of the table; else from a name's suffix (``mass_kg`` -> ``kg``), '1' for the listed
    dimensionless quantities."""
    known = QUANTITIES.get(name.split("[", 1)[0])
    if known is not None:
        return known.unit
    leaf = name.rsplit(".", 1)[-1].split("[", 1)[0]
    if leaf in DIMENSIONLESS:
        return "1"
    for suffix, unit in UNIT_SUFFIXES:
        if leaf.endswith(suffix):
            return unit
    raise UnknownUnit(f"'{name}' has no known unit suffix ({', '.join(s for s, _ in UNIT_SUFFIXES)}) "
                      "and is not a known dimensionless quantity")


@dataclass(frozen=True)
class Variable:
    name: str
    causality: str  # one of CAUSALITIES
    unit: str
    description: str = ""
    size: int = 1


CAUSALITIES = ("parameter", "state", "input", "output")


class Layout:
    """An ordered set of variables packed into one column vector."""

    def __init__(self, variables: list[Variable]):
        self.variables = list(variables)
        self.offsets: dict[str, slice] = {}
        start = 0
        for v in self.variables:
            self.offsets[v.name] = slice(start, start + v.size)
            start += v.size
        self.size = start

    @property
    def names(self) -> list[str]:
        return [v.name for v in self.variables]

    def index(self, name: str) -> int:
        return self.offsets[name].start

    def pack(self, values: dict[str, object]) -> np.ndarray:
        """Dict of values -> vector; every variable must be given, sizes must fit."""
        out = np.empty(self.size)
        missing = [n for n in self.names if n not in values]
        if missing:
            raise KeyError(f"missing model variables: {', '.join(missing)}")
        for v in self.variables:
            value = np.atleast_1d(np.asarray(values[v.name], dtype=float))
            if value.size != v.size:
                raise ValueError(f"{v.name}: expected {v.size} values, got {value.size}")
            out[self.offsets[v.name]] = value
        return out

    def unpack(self, vector) -> dict[str, object]:
        vec = np.asarray(vector, dtype=float).ravel()
        return {v.name: (vec[s] if v.size > 1 else float(vec[s][0])) for v, s in zip(self.variables, self.offsets.values())}

    def scalar_names(self) -> list[str]:
        """One name per vector entry: vector variables as FMI array elements (``aero.C_Fy[3]``, 1-based)."""
        out = []
        for v in self.variables:
            out += [v.name] if v.size == 1 else [f"{v.name}[{i + 1}]" for i in range(v.size)]
        return out


class View:
    """Symbolic access to a packed vector by variable name.

    With ``allowed``, reading a name outside that set is an error: an element
    of the model must declare every parameter it reads.
    """

    def __init__(self, layout: Layout, symbol, allowed: frozenset | None = None, owner: str = ""):
        self.layout = layout
        self.symbol = symbol
        self.allowed = allowed
        self.owner = owner

    def _check(self, name: str) -> None:
        if self.allowed is not None and name not in self.allowed:
            raise KeyError(f"{self.owner or 'this element'} reads '{name}' without declaring it")

    def __getitem__(self, name: str):
        self._check(name)
        return self.symbol[self.layout.index(name)]

    def vector(self, name: str) -> list:
        self._check(name)
        s = self.layout.offsets[name]
        return [self.symbol[i] for i in range(s.start, s.stop)]

    def restricted(self, names, owner: str) -> View:
        return View(self.layout, self.symbol, frozenset(names), owner)
