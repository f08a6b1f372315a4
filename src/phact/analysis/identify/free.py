"""The parameters an identification frees: a set's field or a part's key, scaled and bounded.

A NAME is a field of :class:`~phact.parameters.ActuatorParameters` (``viscous_damping``,
``port_width``, ``stiction_with_damper``...) or a key of one of the set's parts, written
``part.key`` (``valve.underlap``, ``chamber.exponent``: docs/components.md lists the keys of
each kind). The optimiser works on ``x = value / scale``, where ``scale`` is the starting
value's size (for a field that starts at zero, its schema example's), so that every free
parameter is of order one, and within the bounds of the field's rule in the schema: ``> 0``,
``>= 0``, ``(0, 1]`` or ``>= 1``. Cross-field rules (slip at most stiction) and the parts' own
checks are enforced by building the parameter set: a value they refuse is a failed trial.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from phact.components import Component
from phact.errors import ParameterError
from phact.parameters import FIELD_BY_NAME, ActuatorParameters
from phact.parameters.parts import PARTS
from phact.units import parse_quantity, si_unit

__all__ = ["FreeParameter", "free_parameters", "known_names"]

_BOUNDS = {  # schema rule -> (low, high), SI
    "positive": (0.0, math.inf),
    "nonnegative": (0.0, math.inf),
    "fraction": (0.0, 1.0),
    "at_least_one": (1.0, math.inf),
}


@dataclass(frozen=True)
class FreeParameter:
    """One freed parameter: its NAME, SI unit, starting value, scale and bounds (SI)."""

    name: str
    si_unit: str
    dimension: str
    start: float
    scale: float
    low: float
    high: float

    @property
    def part(self) -> str | None:
        """The part it is a key of (``valve``...), None for a field of the set."""
        return self.name.split(".", 1)[0] if "." in self.name else None

    def applied(self, actuator: ActuatorParameters, value: float) -> ActuatorParameters:
        """``actuator`` with this parameter at ``value`` (SI); ParameterError if refused."""
        if self.part is None:
            return actuator.with_overrides(**{self.name: float(value)})
        key = self.name.split(".", 1)[1]
        component: Component = getattr(actuator, self.part)
        target = _part_keys(component)[key].target
        return actuator.with_parts(**{self.part: dataclasses.replace(component,
                                                                     **{target: float(value)})})

    def value_of(self, actuator: ActuatorParameters) -> float:
        """Its present value in ``actuator``, SI."""
        if self.part is None:
            return float(getattr(actuator, self.name))
        key = self.name.split(".", 1)[1]
        component = getattr(actuator, self.part)
        return float(getattr(component, _part_keys(component)[key].target))


def _part_keys(component: Component) -> dict:
    return {key.name: key for key in type(component).KEYS if key.quantity is not None}


def known_names(actuator: ActuatorParameters) -> list[str]:
    """Every NAME that can be freed in ``actuator``: its number fields, then its parts' keys."""
    names = [spec.name for spec in FIELD_BY_NAME.values() if spec.dimension is not None]
    for part in PARTS:
        names += [f"{part}.{key}" for key in _part_keys(getattr(actuator, part))]
    return names


def _unknown(name: str, actuator: ActuatorParameters) -> ParameterError:
    known = known_names(actuator)
    close = difflib.get_close_matches(name, known, n=3, cutoff=0.5)
    hint = ("did you mean " + " or ".join(repr(c) for c in close) + "?") if close else \
        "freeable: " + ", ".join(known)
    return ParameterError("--free", name, f"is not a parameter of the set; {hint}")


def _field(name: str, actuator: ActuatorParameters) -> FreeParameter:
    spec = FIELD_BY_NAME[name]
    if spec.dimension is None:
        raise ParameterError("--free", name, "is a switch (true or false), not a number to "
                             "fit; set it in the parameter file")
    start = float(getattr(actuator, name))
    example = parse_quantity(spec.example, spec.dimension, name)
    low, high = _BOUNDS[spec.constraint]
    return FreeParameter(name, spec.si_unit, spec.dimension, start,
                         abs(start) if start != 0.0 else abs(example), low, high)


def _part_key(name: str, actuator: ActuatorParameters,
              start: float | None) -> tuple[ActuatorParameters, FreeParameter]:
    part, key_name = name.split(".", 1)
    component = getattr(actuator, part)
    keys = _part_keys(component)
    if key_name not in keys:
        listed = ", ".join(f"{part}.{k}" for k in keys) or "none"
        raise ParameterError("--free", name, f"is not a key of the set's {part} (kind "
                             f"{component.KIND!r}; its keys: {listed})")
    key = keys[key_name]
    dimension = key.quantity.dimension
    value = float(getattr(component, key.target)) if start is None else start
    if value == 0.0:
        raise ParameterError(
            "--free", name,
            f"starts at 0 in the set, which gives no scale to search on; give a starting "
            f"value (--start {name}=VALUE, {key.quantity.description})",
        )
    # The parts check their own ranges; most keys are physical sizes, so a key that starts
    # positive is kept positive, and the part refuses what else it must.
    low = 0.0 if value > 0.0 else -math.inf
    free = FreeParameter(name, si_unit(dimension), dimension, value, abs(value), low, math.inf)
    if start is not None:
        actuator = _started(free, actuator, start)
    return actuator, free


def free_parameters(
    actuator: ActuatorParameters,
    names: Sequence[str],
    start: Mapping[str, float] | None = None,
) -> tuple[ActuatorParameters, tuple[FreeParameter, ...]]:
    """The actuator at the starting values and the freed parameters, in the order named.

    ``start`` maps NAMEs to starting values (SI) other than the set's. Raises ParameterError
    (field ``--free``) for no name, a repeated or unknown one (naming the closest), a switch,
    or a part key that starts at zero without a starting value; (field ``--start``) for a
    starting value of a name not freed or one the set refuses.
    """
    if not names:
        raise ParameterError("--free", "", "name at least one parameter to fit, e.g. "
                             "--free viscous_damping,port_width")
    start = dict(start or {})
    for name in start:
        if name not in names:
            raise ParameterError("--start", name, "gives a starting value to a parameter "
                                 "that is not freed; add it to --free")
    free: list[FreeParameter] = []
    for name in names:
        if name in (parameter.name for parameter in free):
            raise ParameterError("--free", name, "is named twice")
        if "." in name and name.split(".", 1)[0] in PARTS:
            actuator, parameter = _part_key(name, actuator, start.get(name))
            free.append(parameter)
        elif name in FIELD_BY_NAME:
            if name in start:
                actuator = _started(_field(name, actuator), actuator, start[name])
            free.append(_field(name, actuator))
        else:
            raise _unknown(name, actuator)
    return actuator, tuple(free)


def _started(parameter: FreeParameter, actuator: ActuatorParameters,
             value: float) -> ActuatorParameters:
    try:
        return parameter.applied(actuator, value)
    except ParameterError as exc:
        raise ParameterError("--start", f"{parameter.name}={value:.6g}", exc.allowed) from exc

