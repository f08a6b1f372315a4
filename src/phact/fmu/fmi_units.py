"""FMI unit definitions: an SI unit as the FMI notation names it and as base-unit exponents.

Both FMUs declare every unit they use in the model description's ``UnitDefinitions`` (an
importer that checks units on connections sees them on every connector): ``Pa`` is
kg m⁻¹ s⁻², ``m3/(s.Pa)`` is m⁴ s kg⁻¹.
"""

from __future__ import annotations

from xml.etree.ElementTree import Element, SubElement

from phact.units import ureg

__all__ = ["fmi_unit", "unit_element"]

_BASE_UNITS = {"[mass]": "kg", "[length]": "m", "[time]": "s", "[current]": "A",
               "[temperature]": "K", "[substance]": "mol", "[luminosity]": "cd"}


def fmi_unit(unit: str) -> str:
    """A pint SI unit string in the Modelica/FMI notation: ``m**3/(s*Pa)`` -> ``m3/(s.Pa)``."""
    return unit.replace("**", "").replace("*", ".").replace(" ", "")


def unit_element(unit: str) -> Element:
    """``<Unit name=...><BaseUnit kg= m= .../></Unit>``: ``unit`` as SI base-unit exponents."""
    base = ureg.Quantity(1.0, unit).to_base_units()
    exponents = {_BASE_UNITS[dimension]: power
                 for dimension, power in base.dimensionality.items()}
    element = Element("Unit", {"name": fmi_unit(unit)})
    attributes = {name: str(int(power)) for name, power in exponents.items() if power}
    if abs(base.magnitude - 1.0) > 1e-12:
        attributes["factor"] = repr(float(base.magnitude))
    SubElement(element, "BaseUnit", attributes)
    return element
