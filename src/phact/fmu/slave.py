"""The FMI 2.0 co-simulation slave of a scenario: pythonfmu's Fmi2Slave around CoSimulation.

An FMU that ``phact fmu`` writes runs this class in the importer's Python (its script in the
FMU's resources subclasses it). It reads the scenario the FMU carries from its resources,
declares the variables of :class:`~phact.fmu.cosimulation.CoSimulation` with their SI units
(FMI ``UnitDefinitions``, each unit as its SI base-unit exponents) and start values, and
steps the scenario at each ``fmi2DoStep``. Errors are logged to the importer and the call
fails (fmi2Error), never with a traceback alone.
"""

from __future__ import annotations

import atexit
import gc
import json
from pathlib import Path
from typing import Any
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Boolean, DefaultExperiment, Fmi2Causality, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.enums import Fmi2Status

from phact.errors import PhactError
from phact.fmu.cosimulation import CoSimulation, Variable
from phact.fmu.fmi_units import fmi_unit, unit_element

__all__ = ["META_FILE", "SCENARIO_FILE", "PhactSlave", "fmi_unit"]

SCENARIO_FILE = "scenario.json"
"""The scenario document the FMU carries (its parameter file, if any, beside it)."""
META_FILE = "phact_fmu.json"
"""What the builder records for the slave: model identifier, description, the building
environment's site-packages."""

# A host that is not Python (Simulink, OpenModelica) runs the FMU in an embedded interpreter,
# which pythonfmu finalizes when it unloads the FMU. The garbage collection of that
# finalization can crash in scipy's extension modules (numba and phact import scipy), a known
# fault of scipy in embedded interpreters: about one exit in three here, tests/system/fmi_host.c.
# Freezing the collector at exit skips that collection (the process frees what is left).
atexit.register(gc.freeze)

class _UnitReal(Real):
    """pythonfmu's Real with the FMI ``unit`` attribute."""

    def __init__(self, name: str, unit: str, **kwargs: Any) -> None:
        super().__init__(name, **kwargs)
        self.unit = unit

    def to_xml(self) -> Element:
        element = super().to_xml()
        if self.unit:
            element.find("Real").set("unit", fmi_unit(self.unit))
        return element


class PhactSlave(Fmi2Slave):
    """A phact scenario as an FMI 2.0 co-simulation slave (see ``phact.fmu.cosimulation``)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        resources = Path(self.resources)
        meta = json.loads((resources / META_FILE).read_text(encoding="utf-8"))
        document = json.loads((resources / SCENARIO_FILE).read_text(encoding="utf-8"))
        self.model = CoSimulation(document, resources)
        self.modelName = meta["model_identifier"]
        self.description = meta["description"]
        self.author = "phact"
        self.version = meta["phact_version"]
        self.default_experiment = DefaultExperiment(
            start_time=0.0, stop_time=meta["stop_time"], step_size=meta["step_size"]
        )
        self._start_time = 0.0
        for variable in self.model.variables:
            self.register_variable(self._fmi_variable(variable), nested=False)

    def _fmi_variable(self, variable: Variable) -> Real | Boolean:
        name = variable.name
        model = self.model

        def getter() -> float | bool:
            return model.get(name)

        def setter(value: float | bool) -> None:
            model.set(name, value)

        causality = Fmi2Causality[variable.causality]
        common: dict[str, Any] = {
            "causality": causality, "description": variable.description,
            "getter": getter, "setter": None if causality is Fmi2Causality.output else setter,
        }
        if causality is Fmi2Causality.parameter:
            common["variability"] = Fmi2Variability.fixed
        elif causality is Fmi2Causality.input:
            common["variability"] = Fmi2Variability.continuous
        if variable.boolean:
            return Boolean(name, **common)
        return _UnitReal(name, variable.unit, **common)

    def to_xml(self, model_options: dict[str, str] | None = None) -> Element:
        """The model description, with a ``UnitDefinitions`` entry for every unit used."""
        root = super().to_xml({} if model_options is None else model_options)
        units = sorted({v.unit for v in self.model.variables if v.unit and not v.boolean})
        definitions = Element("UnitDefinitions")
        for unit in units:
            definitions.append(unit_element(unit))
        # The FMI 2.0 schema puts UnitDefinitions right after the CoSimulation element.
        position = list(root).index(root.find("CoSimulation")) + 1
        root.insert(position, definitions)
        # The outputs are calculated at initialization (the state at the start time), so the
        # schema wants them listed as initial unknowns too.
        structure = root.find("ModelStructure")
        initial = SubElement(structure, "InitialUnknowns")
        for index, variable in enumerate(self.vars.values(), start=1):
            if variable.causality is Fmi2Causality.output:
                SubElement(initial, "Unknown", {"index": str(index)})
        return root

    def setup_experiment(self, start_time: float, stop_time: float | None,
                         tolerance: float | None) -> None:
        """Note the importer's start time: the run starts there."""
        self._start_time = float(start_time)

    def exit_initialization_mode(self) -> None:
        """Build the run with the parameters as set (the scenario's own checks)."""
        self._guarded(lambda: self.model.start(self._start_time))

    def do_step(self, current_time: float, step_size: float) -> bool:
        """Advance by ``step_size`` s with phact's RK4 (sub-stepping inside)."""
        try:
            self.model.do_step(current_time, step_size)
        except PhactError as exc:
            self.log(str(exc), Fmi2Status.error)
            return False
        return True

    def _guarded(self, call) -> None:
        try:
            call()
        except PhactError as exc:
            self.log(str(exc), Fmi2Status.error)
            raise
