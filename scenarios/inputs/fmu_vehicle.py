"""``--vehicle FILE.fmu [--binding FILE.yaml]``: an FMU vehicle, checked against its binding, in its sandbox."""

from __future__ import annotations

from pathlib import Path

from crosswind.symbolic.fmi import FmuScenario, load_fmu_vehicle

from ..errors import ScenarioError
from ..execution.fmu_sandbox import FmuSandbox
from .binding import load_binding
from .scenario import DEFAULT_VEHICLE, DEFAULT_WIND, Scenario, load_vehicle, load_wind
from .scenario import load_scenario as load_native_scenario

FMU_SUFFIX = ".fmu"


def is_fmu(path) -> bool:
    return path is not None and Path(path).suffix.lower() == FMU_SUFFIX


def binding_beside(fmu_file) -> Path | None:
    """The binding a vehicle FMU carries with it: FILE.binding.yaml beside FILE.fmu, if there is one.

    Commands that take several vehicles (``risk --compare``, ``reference-check --reference --fleet``) have no
    ``--binding`` per vehicle: each FMU's binding travels beside it.
    """
    path = Path(fmu_file).with_suffix(".binding.yaml")
    return path if path.is_file() else None


def load_fmu_scenario(fmu_file, binding_file, wind, env, points, wind_file, guess_vehicle) -> FmuScenario:
    """The FMU at ``fmu_file`` bound by ``binding_file`` (None: the binding beside it, else crosswind's names),
    run in a sandbox.

    ``guess_vehicle`` (a native vehicle) gives the CWC search its first guesses only.
    """
    binding_file = binding_file or binding_beside(fmu_file)
    binding = None if binding_file is None else load_binding(binding_file)
    vehicle = load_fmu_vehicle(Path(fmu_file), binding, guess_vehicle, str(binding_file or ""),
                               runner=FmuSandbox())
    return FmuScenario(vehicle, wind, env, points, str(fmu_file), str(wind_file),
                       str(binding_file) if binding_file else "(none: crosswind's own names)")


def load_scenario(vehicle_file=None, wind_file=None, coefficients_file=None, binding_file=None
                  ) -> Scenario | FmuScenario:
    """Vehicle and wind model from files; ``coefficients_file`` replaces the vehicle's own table.

    A vehicle file ending in .fmu is an FMU vehicle: ``binding_file`` maps its variables (None: FILE.binding.yaml
    beside it, else crosswind's names), the embedded baseline gives the CWC search its first guesses.
    """
    if not is_fmu(vehicle_file):
        if binding_file is not None:
            raise ScenarioError(binding_file, "", "a binding only with a vehicle FMU (--vehicle FILE.fmu)",
                                f"the vehicle file {vehicle_file or DEFAULT_VEHICLE}")
        return load_native_scenario(vehicle_file, wind_file, coefficients_file)
    wind_file = Path(wind_file or DEFAULT_WIND)
    wind, env, points = load_wind(wind_file)
    return load_fmu_scenario(vehicle_file, binding_file, wind, env, points, wind_file, load_vehicle(DEFAULT_VEHICLE))
