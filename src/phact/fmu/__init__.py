"""FMI 2.0 co-simulation FMUs of a scenario: the actuator with its load and controller.

``build_fmu(scenario, out)`` writes one (``phact fmu``); ``CoSimulation`` is its model, a
scenario stepped one communication step at a time; ``phact.fmu.slave`` (which needs the
``fmu`` extra, pythonfmu) is the FMI slave an importer runs. See docs/fmu.md.
"""

from phact.fmu.build import build_fmu
from phact.fmu.cosimulation import CoSimulation, check_carried

__all__ = ["CoSimulation", "build_fmu", "check_carried"]
