"""The native FMU's modelDescription.xml, FMI 2.0 or 3.0, written with ElementTree.

Every text that comes from the user (the scenario file's name, the parameter set's name) goes
in as an attribute value that ElementTree escapes, with the characters XML 1.0 cannot hold at
all (control characters, lone surrogates from an undecodable file name) replaced by U+FFFD
first: nothing a user writes is ever read as XML. Numbers are written by ``repr`` (exact).
The value references are the variables' positions in :class:`~phact.fmu.native_model.NativeModel`,
the same in both versions and in the C layer's tables.
"""

from __future__ import annotations

import re
from xml.etree.ElementTree import Element, SubElement, indent, tostring

from phact.fmu.fmi_units import fmi_unit, unit_element
from phact.fmu.native_model import NativeModel, NativeVariable

__all__ = ["model_description", "xml_safe"]

_NOT_XML = re.compile("[^\t\n\r\x20-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")
"""Characters XML 1.0 cannot hold, escaped or not."""

_CAUSALITY = {"time": "independent", "output": "output", "input": "input",
              "parameter": "parameter", "state": "local", "derivative": "local",
              "indicator": "local"}
_VARIABILITY = {"parameter": "tunable"}
_INITIAL = {"output": "calculated", "parameter": "exact", "state": "exact",
            "derivative": "calculated", "indicator": "calculated"}


def xml_safe(text: str) -> str:
    """``text`` with every character XML 1.0 cannot hold replaced by U+FFFD."""
    return _NOT_XML.sub("\ufffd", text)


def _number(value: float) -> str:
    return repr(float(value))


def _common(variable: NativeVariable, reference: int) -> dict[str, str]:
    attributes = {"name": xml_safe(variable.name), "valueReference": str(reference),
                  "description": xml_safe(variable.description),
                  "causality": _CAUSALITY[variable.kind],
                  "variability": _VARIABILITY.get(variable.kind, "continuous")}
    if variable.kind in _INITIAL:
        attributes["initial"] = _INITIAL[variable.kind]
    return attributes


def _typed(variable: NativeVariable, state_of: dict[int, int]) -> dict[str, str]:
    """The attributes of its type (FMI 2.0's <Real>, FMI 3.0's <Float64> itself)."""
    attributes: dict[str, str] = {}
    if variable.unit:
        attributes["unit"] = fmi_unit(variable.unit)
    if variable.kind in ("input", "parameter", "state"):
        attributes["start"] = _number(variable.start if variable.start is not None else 0.0)
    if variable.kind == "parameter" and variable.sign != "any":
        attributes["min"] = "0.0"
    if variable.kind == "derivative":
        attributes["derivative"] = str(state_of[variable.index])
    return attributes


def _units(model: NativeModel) -> Element:
    definitions = Element("UnitDefinitions")
    for unit in sorted({v.unit for v in model.variables if v.unit}, key=fmi_unit):
        definitions.append(unit_element(unit))
    return definitions


def _header(model: NativeModel, version: int, identifier: str, name: str, description: str,
            token: str, tool: str) -> Element:
    root = Element("fmiModelDescription", {
        "fmiVersion": f"{version}.0", "modelName": xml_safe(name),
        "description": xml_safe(description), "generationTool": xml_safe(tool),
        "variableNamingConvention": "flat",
        **({"guid": token, "numberOfEventIndicators": str(model.n_guards)} if version == 2
           else {"instantiationToken": token}),
    })
    state = "canGetAndSetFMUstate" if version == 2 else "canGetAndSetFMUState"
    serialize = "canSerializeFMUstate" if version == 2 else "canSerializeFMUState"
    SubElement(root, "ModelExchange", {"modelIdentifier": identifier, state: "true",
                                       serialize: "true"})
    SubElement(root, "CoSimulation", {
        "modelIdentifier": identifier, "canHandleVariableCommunicationStepSize": "true",
        state: "true", serialize: "true",
        **({"fixedInternalStepSize": _number(model.step)} if version == 3 else {}),
    })
    root.append(_units(model))
    categories = SubElement(root, "LogCategories")
    SubElement(categories, "Category", {"name": "logEvents", "description": "events"})
    SubElement(categories, "Category", {"name": "logStatusError",
                                        "description": "errors, with the reason"})
    SubElement(root, "DefaultExperiment", {"startTime": "0.0",
                                           "stopTime": _number(model.stop_time),
                                           "stepSize": _number(model.output_interval)})
    return root


def model_description(model: NativeModel, version: int, identifier: str, name: str,
                      description: str, token: str, tool: str) -> bytes:
    """The modelDescription.xml (UTF-8) of a native FMU of FMI ``version`` (2 or 3), whose
    binary is ``identifier`` and whose instantiation token (GUID) is ``token``; ``name`` and
    ``description`` may hold any text."""
    root = _header(model, version, identifier, name, description, token, tool)
    variables = SubElement(root, "ModelVariables")
    states = [r for r, v in enumerate(model.variables) if v.kind == "state"]
    # FMI 2.0 names a state by its place in ModelVariables (from 1), FMI 3.0 by its reference.
    state_of = {model.variables[r].index: (r + 1 if version == 2 else r) for r in states}
    for reference, variable in enumerate(model.variables):
        common, typed = _common(variable, reference), _typed(variable, state_of)
        if version == 2:
            element = SubElement(variables, "ScalarVariable", common)
            SubElement(element, "Real", typed)
        else:
            SubElement(variables, "Float64", {**common, **typed})
    structure = SubElement(root, "ModelStructure")
    kinds = [v.kind for v in model.variables]
    outputs = [r for r, kind in enumerate(kinds) if kind == "output"]
    derivatives = [r for r, kind in enumerate(kinds) if kind == "derivative"]
    indicators = [r for r, kind in enumerate(kinds) if kind == "indicator"]
    if version == 2:
        for tag, listed in (("Outputs", outputs), ("Derivatives", derivatives),
                            ("InitialUnknowns", outputs + derivatives)):
            group = SubElement(structure, tag)
            for reference in listed:
                SubElement(group, "Unknown", {"index": str(reference + 1)})
    else:
        for tag, listed in (("Output", outputs), ("ContinuousStateDerivative", derivatives),
                            ("InitialUnknown", outputs + derivatives),
                            ("EventIndicator", indicators)):
            for reference in listed:
                SubElement(structure, tag, {"valueReference": str(reference)})
    indent(root)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + tostring(root, encoding="utf-8") + b"\n"
