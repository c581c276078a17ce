"""An FMU unpacked, its model description read and its library loaded once per process, then lent out.

Every simulation used to read modelDescription.xml again (FMPy parses every variable: 3 to 7 ms for
crosswind's FMU with its parameter vector) and load the shared library again (FMPy binds every FMI function
by inspecting its wrapper's signature, then unloads the library when the instance is freed: 4 to 8 ms), as
long as crosswind's whole native simulation.  Here both happen once per process and FMU; each simulation
instantiates afresh on the loaded library (fmi2Instantiate / fmi3Instantiate...: the FMU's own start, as
before) and frees its instance after.

No fmi2Reset / fmi3Reset to reuse an instance: on the loaded library a new instance costs microseconds more
than a reset (crosswind's FMU: a calloc), and a reset that does not restore the instantiated state (the
tests' toy FMU's is a no-op) would carry one simulation's state into the next without a word.  A library
whose instance failed (an exception out of an FMI call, or a refusal to terminate) is unloaded, as before,
and the next simulation loads it anew.  A loaded library is lent to one instance at a time (FMPy's object
holds the instance); a second instance at the same time gets a library object of its own.
"""

from __future__ import annotations

import functools
import os
import tempfile
import zipfile
from pathlib import Path

from .description import FmuInfo, fmpy_module

_FREE: dict[tuple[str, str], list] = {}  # (unpacked folder, FMI type) -> FMPy objects with no instance


def unpacked(info: FmuInfo) -> Path:
    """The archive extracted once per process and FMU content (a private folder)."""
    folder = Path(tempfile.gettempdir()) / f"crosswind-fmu-{os.getpid()}" / info.sha256[:24]
    if not (folder / "modelDescription.xml").is_file():
        folder.mkdir(parents=True, exist_ok=True)
        with zipfile.ZipFile(info.path) as z:
            z.extractall(folder)
    return folder


@functools.lru_cache(maxsize=16)
def _model_description(folder: str):
    return fmpy_module().read_model_description(os.path.join(folder, "modelDescription.xml"), validate=False)


def model_description(info: FmuInfo):
    """FMPy's model description of the FMU (read once per process and FMU content: do not modify it)."""
    return _model_description(str(unpacked(info)))


def instantiate(info: FmuInfo, fmi_type: str):
    """An FMPy FMU object with a new instance (``.component``): the library loaded once, lent to this instance."""
    folder = str(unpacked(info))
    free = _FREE.setdefault((folder, fmi_type), [])
    if not free:  # FMPy loads the library, binds its functions and instantiates
        return fmpy_module().instantiate_fmu(folder, model_description(info), fmi_type)
    fmu = free.pop()
    try:
        fmu.instantiate()  # FMPy's defaults, as instantiate_fmu passes them (no logger, not visible)
    except Exception:
        fmu.freeLibrary()
        raise
    return fmu


def release(fmu, info: FmuInfo, fmi_type: str, fmi3: bool, healthy: bool) -> None:
    """Terminate and free the instance; the library is kept for the next instance if ``healthy``, else unloaded."""
    try:
        fmu.terminate()
    except Exception:  # noqa: BLE001 - an FMU that failed may refuse to terminate; free it anyway
        healthy = False
    try:
        (fmu.fmi3FreeInstance if fmi3 else fmu.fmi2FreeInstance)(fmu.component)
    except Exception:  # noqa: BLE001 - FMPy raises on an error status; the instance is gone or lost either way
        healthy = False
    fmu.component = None
    if healthy:
        _FREE.setdefault((str(unpacked(info)), fmi_type), []).append(fmu)
    else:
        fmu.freeLibrary()


__all__ = ["instantiate", "model_description", "release", "unpacked"]
