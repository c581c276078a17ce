"""``modelDescription.xml`` of the Co-Simulation FMU (FMI 3.0), written directly (no DaeBuilder)."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from ..layout import parameter_layout
from ..structure import ModelStructure
from .fmu_cs_variables import LOAD_FRAME, VR_PARAMETER, Variable, interface

#: parameters a load-input FMU does not read (its loads come from outside): left out of its description
AERODYNAMIC_GROUPS = ("aero.", "aero_scale.", "env.air_density_kg_m3")


def vehicle_parameters(structure: ModelStructure, p: np.ndarray, kind: str) -> list[Variable]:
    """Every vehicle quantity as a fixed parameter (vector entries as FMI array elements), op.* left out."""
    layout = parameter_layout(structure)
    out = []
    for v in layout.variables:
        if v.name.startswith("op.") or (kind == "loads" and v.name.startswith(AERODYNAMIC_GROUPS)):
            continue
        start = layout.index(v.name)
        names = [v.name] if v.size == 1 else [f"{v.name}[{i + 1}]" for i in range(v.size)]
        out += [Variable(n, VR_PARAMETER + start + i, "parameter", v.unit, v.description or v.name,
                         float(p[start + i]), "fixed") for i, n in enumerate(names)]
    return out


def _element(parent: ET.Element, v: Variable) -> None:
    attrs = {"name": v.name, "valueReference": str(v.value_reference), "causality": v.causality,
             "variability": v.variability, "description": v.description}
    if v.unit:
        attrs["unit"] = v.unit
    if v.start is not None:
        attrs["start"] = repr(v.start)
    ET.SubElement(parent, "Float64", attrs)


def model_description(kind: str, variables: list[Variable], token: str, description: str, dt_s: float,
                      generation_tool: str, identifier: str) -> str:
    """The XML text; ``kind`` wind | loads names the input set in the model's description."""
    inputs = ("the wind at the train (speed, angle to the track)" if kind == "wind"
              else "the aerodynamic loads on the car body " + LOAD_FRAME)
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "3.0", "modelName": identifier, "instantiationToken": token,
        "description": f"{description}\ninputs: {inputs}", "generationTool": generation_tool,
        "variableNamingConvention": "flat"})
    ET.SubElement(root, "CoSimulation", {
        "modelIdentifier": identifier, "canHandleVariableCommunicationStepSize": "true",
        "fixedInternalStepSize": repr(dt_s), "canGetAndSetFMUState": "false", "canSerializeFMUState": "false",
        "hasEventMode": "false", "providesIntermediateUpdate": "false"})
    units = ET.SubElement(root, "UnitDefinitions")
    for u in sorted({v.unit for v in variables if v.unit}):
        ET.SubElement(units, "Unit", {"name": u})
    ET.SubElement(root, "DefaultExperiment", {"startTime": "0.0", "stepSize": repr(dt_s)})
    mv = ET.SubElement(root, "ModelVariables")
    for v in sorted(variables, key=lambda v: v.value_reference):
        _element(mv, v)
    structure = ET.SubElement(root, "ModelStructure")
    outputs = [v for v in variables if v.causality == "output"]
    for v in outputs:
        ET.SubElement(structure, "Output", {"valueReference": str(v.value_reference)})
    for v in outputs:
        ET.SubElement(structure, "InitialUnknown", {"valueReference": str(v.value_reference)})
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


__all__ = ["interface", "model_description", "vehicle_parameters"]
