"""FMUs of a scenario: the actuator with its load and controller, for any FMI importer.

``build_native_fmu(scenario, out, fmi_version)`` writes the native one (``phact fmu``): the
compiled system's machine code in a C FMI 2.0/3.0 layer, co-simulation and model exchange,
that needs no Python (``phact.fmu.native``). ``build_fmu(scenario, out)`` writes the
Python-embedding FMI 2.0 co-simulation FMU (``phact fmu --python``), whose model is
``CoSimulation``, a scenario stepped one communication step at a time, and whose FMI slave
``phact.fmu.slave`` needs the ``fmu`` extra (pythonfmu). See docs/fmu.md.
"""

from phact.fmu.build import build_fmu
from phact.fmu.cosimulation import CoSimulation, check_carried
from phact.fmu.native import build_native_fmu

__all__ = ["CoSimulation", "build_fmu", "build_native_fmu", "check_carried"]
