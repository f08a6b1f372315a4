"""The datasheet as data: its quantities (SI, the thesis's units beside) and the curves it draws.

Every value is SI; :attr:`Quantity.thesis_unit` is the unit the thesis would print it in, and
:meth:`Quantity.shown` gives either, so that a view (the terminal table, the page and its
figures) keeps to one system of units (:data:`UNIT_SYSTEMS`). A quantity that does not exist
(no passive stiffness, no force-loop limit) has the value None and says why in its method.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from phact.errors import ParameterError
from phact.units import convert

__all__ = ["GROUPS", "UNIT_SYSTEMS", "Datasheet", "ForceDeflection", "Quantity", "check_units"]

UNIT_SYSTEMS = ("si", "thesis")
"""The unit systems a view is drawn in: SI, or the thesis's lbf-ft-slug (psi, mA/lbf)."""

GROUPS = {
    "natural": "Natural (open loop)",
    "vsa": "For a VSA user (Grioli et al. 2015)",
    "controlled": "Controlled (impedance law, eq. 5.11)",
    "measured": "Measured on the non-linear model",
}
"""The datasheet's groups of quantities, in order, with their titles."""

_THESIS_UNITS = {
    "N/m": "lbf/ft", "N*s/m": "lbf*s/ft", "N": "lbf", "m/s": "ft/s", "Hz": "Hz",
    "A/N": "mA/lbf", "Pa": "psi", "m": "in", "s": "s", "": "", "kg": "slug",
    "kg/s": "slug/s", "J": "ft*lbf", "W": "ft*lbf/s",
}


def check_units(units: str) -> str:
    """``units`` if it is one of :data:`UNIT_SYSTEMS`, else ParameterError(``units``)."""
    if units not in UNIT_SYSTEMS:
        raise ParameterError("units", units, "must be one of " + ", ".join(UNIT_SYSTEMS)
                             + " (SI, or the thesis's lbf, ft, psi, mA/lbf)")
    return units


@dataclass(frozen=True)
class Quantity:
    """One line of the datasheet: ``value`` in SI ``unit`` (None where it does not exist,
    e.g. no passive stiffness), what it is (``label``) and how it was found (``method``).

    ``also`` gives it in other units that are not a conversion of the SI one, for each unit
    system: ``(("si", 34.1, "NL/min"), ("thesis", 1.27, "SCFM"))`` for a mass flow."""

    name: str
    label: str
    value: float | None
    unit: str
    group: str
    method: str
    also: tuple[tuple[str, float, str], ...] = ()

    @property
    def thesis_unit(self) -> str:
        """The unit the thesis would print it in (lbf, ft, s, mA)."""
        return _THESIS_UNITS[self.unit]

    @property
    def thesis_value(self) -> float | None:
        """``value`` in :attr:`thesis_unit`."""
        if self.value is None or not math.isfinite(self.value):
            return self.value
        return convert(self.value, self.unit, self.thesis_unit)

    def shown(self, units: str = "si") -> tuple[float | None, str]:
        """(value, unit) in the unit system ``units`` ("si" or "thesis")."""
        if check_units(units) == "thesis":
            return self.thesis_value, self.thesis_unit
        return self.value, self.unit

    def shown_also(self, units: str = "si") -> list[tuple[float, str]]:
        """Its other expressions in ``units``' system, e.g. [(34.1, "NL/min")]."""
        check_units(units)
        return [(value, unit) for system, value, unit in self.also if system == units]

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: value and unit, the thesis's unit beside, label, group and method, and
        ``also`` (unit -> value) where it has other expressions."""
        def clean(value: float | None) -> float | None:
            return value if value is not None and math.isfinite(value) else None

        document: dict[str, Any] = {
            "value": clean(self.value), "unit": self.unit, "label": self.label,
            "thesis_value": clean(self.thesis_value), "thesis_unit": self.thesis_unit,
            "group": self.group, "method": self.method,
        }
        if self.also:
            document["also"] = {unit: clean(value) for _, value, unit in self.also}
        return document


@dataclass(frozen=True)
class ForceDeflection:
    """Eq. 5.2's force-deflection curve of the sealed, centred ram at one stiffness preset:
    the supply [Pa, absolute] (chambers at 80 % of it), its centred stiffness (eq. 5.3)
    [N/m], deflections [m] across the passive deflection range and the forces [N]."""

    supply_pressure: float
    stiffness: float
    deflection: np.ndarray
    force: np.ndarray

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready, SI."""
        return {"supply_pressure": self.supply_pressure, "natural_stiffness": self.stiffness,
                "deflection": self.deflection.tolist(), "force": self.force.tolist()}


@dataclass(frozen=True)
class Datasheet:
    """The datasheet of one actuator: its quantities and the curves its figures draw (SI)."""

    actuator: str
    """The parameter set's name."""
    controller: str
    """The controller the controlled figures are read under (``"impedance"``)."""
    quantities: list[Quantity]
    """Every line of the sheet, each with its value, SI unit and method."""
    stiffness_positions: np.ndarray
    """Ram positions [m] of :attr:`stiffness_grid`'s columns."""
    stiffness_supplies: np.ndarray
    """Supply pressures [Pa, absolute] of :attr:`stiffness_grid`'s rows."""
    stiffness_grid: np.ndarray
    """Eq. 5.3 [N/m] at each (supply, position), chambers at 80 % of that supply, n = k."""
    frequency: np.ndarray
    """Frequencies [Hz] of the closed-loop magnitudes."""
    force_magnitude: np.ndarray
    """|F_td/F_d| of the blocked force loop, relative to its DC gain [1]."""
    position_magnitude: np.ndarray
    """|x/x_set| of the impedance law, relative to its DC gain [1]."""
    z_widths: list[tuple[str, Any]] = field(default_factory=list)
    """(label, :class:`~phact.analysis.linear.passivity.ZWidth`) maps, continuous and sampled."""
    measured: list[dict[str, Any]] = field(default_factory=list)
    """Rows of the non-linear impedance map (:class:`ImpedanceMap` rows)."""
    model: str = "linear"
    """Where the controlled numbers came from: ``linear`` (eqs. 4.3-4.5) or ``compiled``."""
    force_deflection: list[ForceDeflection] = field(default_factory=list)
    """Eq. 5.2's curves at the stiffness presets (supplies), lowest first."""

    def quantity(self, name: str) -> Quantity:
        """The quantity called ``name``; ParameterError naming those there are."""
        for entry in self.quantities:
            if entry.name == name:
                return entry
        raise ParameterError("name", name, "must be one of "
                             + ", ".join(q.name for q in self.quantities))

    def value(self, name: str) -> float | None:
        """The SI value of the quantity called ``name``."""
        return self.quantity(name).value

    def as_json(self) -> dict[str, Any]:
        """Every number with its unit: ``{"actuator", "controller", "model", "quantities":
        {name: {value, unit, thesis_value, thesis_unit, label, group, method[, also]}},
        "curves": {"force_deflection": [...]}}``."""
        return {
            "actuator": self.actuator, "controller": self.controller, "model": self.model,
            "quantities": {q.name: q.as_dict() for q in self.quantities},
            "curves": {"force_deflection": [c.as_dict() for c in self.force_deflection]},
        }
