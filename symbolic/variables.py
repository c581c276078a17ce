"""Named, unit-carrying model variables (Modelica/FMI style).

Every parameter, state, input and output of the vehicle model is a
``Variable`` with a name, a unit, a causality and a description, so the model
can be listed, documented, and handed to ``casadi.DaeBuilder`` or an FMU
exporter without guessing what a vector entry means.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# longest suffix first, so "_nm_rad" wins over "_rad"
_UNIT_SUFFIXES = (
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
    ("_kg", "kg"),
    ("_nm", "N.m"),
    ("_ms", "m/s"),
    ("_m", "m"),
    ("_n", "N"),
    ("_s", "s"),
)


def unit_of(name: str) -> str:
    """Unit from a name's suffix (``mass_kg`` -> ``kg``); '1' when dimensionless."""
    leaf = name.rsplit(".", 1)[-1]
    for suffix, unit in _UNIT_SUFFIXES:
        if leaf.endswith(suffix):
            return unit
    return "1"


@dataclass(frozen=True)
class Variable:
    name: str
    causality: str  # parameter | state | input | output
    unit: str
    description: str = ""
    size: int = 1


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


class View:
    """Symbolic access to a packed vector by variable name."""

    def __init__(self, layout: Layout, symbol):
        self.layout = layout
        self.symbol = symbol

    def __getitem__(self, name: str):
        return self.symbol[self.layout.index(name)]

    def vector(self, name: str) -> list:
        s = self.layout.offsets[name]
        return [self.symbol[i] for i in range(s.start, s.stop)]
