"""What fixes the size of the compiled functions: table sizes and the time step.

One compiled library per ``ModelStructure`` — not per run, not per parameter
set.  The integration settings live here once; the simulation settings and
every report read them from here.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Integration:
    """The fixed-step scheme: RK4 at ``dt_s``, ``substeps`` per load/output sample, chunks of samples."""

    # RK4 at 10 ms, one step per sample (issue 18): stable over the table's speeds, max ΔQ/Q0 within
    # about 1e-7 of 5 ms steps and within 1e-4 of BDF at rtol 1e-8 (tests/symbolic/test_verification.py)
    dt_s: float = 0.01
    substeps: int = 1
    # output samples per call of the compiled chunk: a run pads its last chunk, so short chunks waste
    # less (100 wasted a fifth of a typical run); with buffered calls a call costs a few microseconds
    chunk_steps: int = 25
    load_iterations: int = 0  # extra fixed-point passes on the wheel loads (vehicle.md §5)

    @property
    def macro_dt_s(self) -> float:
        """Sample interval of the wind, the loads and the outputs."""
        return self.dt_s * self.substeps

    def describe(self) -> str:
        steps = f"{self.substeps} step{'s' if self.substeps != 1 else ''}"
        return (f"RK4 at {self.dt_s * 1e3:g} ms, {steps} per {self.macro_dt_s * 1e3:g} ms sample, "
                f"chunks of {self.chunk_steps} samples")


@dataclass(frozen=True)
class ModelStructure:
    n_beta: int = 15  # points of the coefficient table
    n_bump: int = 7  # points of the bump-stop curve
    integration: Integration = Integration()
    #: True: the generated code as it was before issue 18 (a second pow per wheel in the contact model,
    #: the library built without hidden visibility) - kept only as benchmark B1's "before" path
    legacy: bool = False
    #: the wheel-rail geometry of a profile pair, a ``contact_tables.ContactTables`` (None: the linearised
    #: contact); its repr names the pair's digest.  Not imported: contact_tables reads this module's readers
    contact: object | None = None

    @property
    def dt_s(self) -> float:
        return self.integration.dt_s

    @property
    def substeps(self) -> int:
        return self.integration.substeps

    @property
    def chunk_steps(self) -> int:
        return self.integration.chunk_steps

    @property
    def load_iterations(self) -> int:
        return self.integration.load_iterations

    @property
    def macro_dt_s(self) -> float:
        return self.integration.macro_dt_s
