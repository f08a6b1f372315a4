"""A linear model from a source a user names: a linear set as given, or a set linearized.

Linearized means at the centre of the stroke, with the coefficients of eqs. 4.3-4.5.

A *source* is a TOML document, shipped or a file: a linear set (``kind = "linear"``, Table
4-I's form), an actuator parameter set (with its ``[payload]``, if any) or a scenario (its
actuator, its rigid payload, its controller's feedback gains; a controller whose signal path
has dynamics of its own is refused). :func:`linear_source` resolves it to a
:class:`LinearSource`. Errors name this module's own arguments (``source``, ``case``,
``point``, ``velocity``) or :func:`phact.analysis.linear.linearize.linearize`'s fields
(``operating_point.pressure_left``, ``damping_velocity``), so that a caller can re-label them
with the words its user wrote.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

from phact.errors import ParameterError
from phact.model.feedback_loops import Gains
from phact.parameters import THESIS_SET
from phact.validation import relabelled

if TYPE_CHECKING:
    from phact.analysis.linear.linearize import OperatingPoint
    from phact.parameters import ActuatorParameters, LinearParameters, Payload
    from phact.parameters.reference import ReferenceVariables

__all__ = [
    "AtRest",
    "LinearSource",
    "SteadyVelocity",
    "linear_source",
    "source_kind",
    "source_references",
]


class LinearSource(NamedTuple):
    """What a source resolves to.

    ``parameters`` are the SI coefficients; ``gains`` the source's feedback gains (a scenario
    with position feedback) or None; ``description`` says what the source is, in words;
    ``actuator`` is the actuator set behind the coefficients (None for a linear set).
    """

    parameters: LinearParameters
    gains: Gains | None
    description: str
    actuator: ActuatorParameters | None = None


@dataclass(frozen=True)
class AtRest:
    """Linearize at rest: both chambers at ``chamber_pressure`` [Pa, absolute; None: 80 % of
    supply], the damper taken about ``damping_velocity`` [m/s; None: at rest it adds nothing,
    eq. 5.7]."""

    chamber_pressure: float | None = None
    damping_velocity: float | None = None


@dataclass(frozen=True)
class SteadyVelocity:
    """Linearize at the static point of a constant ``velocity`` [m/s]: the chamber pressures
    and the damper follow from it."""

    velocity: float


def _document(source: str) -> dict:
    from phact.parameters.files import read_document

    with relabelled("source"):
        return read_document(source)[0]


def source_kind(source: str) -> str:
    """"linear", "scenario" or "actuator": what the document ``source`` holds.

    Raises ParameterError (field ``source``) for a name that is neither a shipped set nor a
    readable TOML file.
    """
    document = _document(source)
    if document.get("kind") == "linear":
        return "linear"
    if any(section in document for section in ("actuator", "load", "control")):
        return "scenario"
    return "actuator"


def _linear_set(source: str, case: str | None) -> LinearSource:
    from phact.parameters import load_linear_parameters

    lp = load_linear_parameters(source, case)
    chosen = lp.name.rsplit(":", 1)[-1]
    return LinearSource(lp, None, f"linear set {source}, case {chosen}")


def _scenario_parts(source: str) -> tuple[ActuatorParameters, Payload | None, Gains | None]:
    """A scenario's actuator, payload (M_L, b_L) and position/velocity/force feedback gains."""
    from phact.loads import RigidPayload
    from phact.parameters import Payload
    from phact.scenario import load_scenario

    simulation = load_scenario(source).simulation
    load, controller = simulation.load, simulation.controller
    if not isinstance(load, RigidPayload):
        raise ParameterError(
            "source", source,
            f"the scenario's load is {type(load).__name__}: the linear model (eqs. 4.3-4.5) "
            'needs a moving ram; use a scenario with [load] kind = "mass"',
        )
    if simulation.extensions:
        tables = ", ".join(f"[{name}]" for name in simulation.extensions)
        raise ParameterError(
            "source", source,
            f"the scenario fills {tables}, an installed package's slot whose force on the ram "
            "the linear model (eqs. 4.3-4.5) leaves out; remove it to analyse the actuator "
            "without, or linearize the compiled system numerically "
            "(phact.analysis.testbench.small_signal.rest_poles)",
        )
    if any(f != float("inf") for f in controller.linear_signal_path.values()):
        raise ParameterError(
            "source", source,
            "the scenario's controller has a signal path with dynamics (velocity_filter, "
            "force_filter or amplifier_bandwidth), which the linear commands' loci and limits "
            "leave out; remove those keys to analyse the ideal loop, or close the loop in "
            "Python with phact.model.linear.closed_loop(..., velocity_filter=..., "
            "force_filter=..., amplifier_bandwidth=...)",
        )
    if getattr(controller, "pressure_feedback_gain", 0.0):
        raise ParameterError(
            "source", source,
            "the scenario's controller feeds back the chamber pressures "
            "(pressure_feedback_gain), which eq. B.1's loops leave out; remove it to analyse "
            "the loop without, or linearize the compiled system numerically "
            "(phact.analysis.testbench.small_signal.rest_poles)",
        )
    payload = Payload(mass=load.mass, damping=load.damping)
    loops = controller.loop_gains
    gains = None if loops is None else Gains(*loops)
    return simulation.actuator, payload, gains


def _operating_point(
    actuator: ActuatorParameters, payload: Payload | None, point: AtRest | SteadyVelocity
) -> tuple[OperatingPoint, float | None]:
    """The state to linearize at and the damper's linearization velocity [m/s]."""
    from phact.analysis.linear.linearize import OperatingPoint

    if isinstance(point, SteadyVelocity):
        return OperatingPoint.steady_velocity(actuator, payload, point.velocity), None
    return OperatingPoint.at_rest(actuator, point.chamber_pressure), point.damping_velocity


def linear_source(
    source: str, case: str | None = None, point: AtRest | SteadyVelocity | None = None
) -> LinearSource:
    """Resolve ``source`` (and how to linearize it) to a linear model.

    A linear set gives its coefficients as they stand (``case`` picks one, default the first;
    ``point`` must be None). An actuator set or a scenario is linearized by
    :func:`phact.analysis.linear.linearize.linearize` at the centre of the stroke, at ``point``
    (default :class:`AtRest` with its defaults); ``case`` must then be None.
    """
    from phact.analysis.linear.linearize import linearize
    from phact.parameters import load_parameter_set, load_payload

    kind = source_kind(source)
    if kind == "linear":
        if point is not None:
            raise ParameterError(
                "point", point,
                f"applies to an actuator parameter set or a scenario; {source} is a linear "
                "set, whose coefficients are given, not linearized",
            )
        return _linear_set(source, case)
    if case is not None:
        raise ParameterError(
            "case", case,
            f'applies to a linear set (kind = "linear"); {source} is '
            + ("a scenario" if kind == "scenario" else "an actuator parameter set"),
        )
    if kind == "scenario":
        actuator, payload, gains = _scenario_parts(source)
        what = f"scenario {source} ({actuator.name})"
    else:
        actuator, payload, gains = load_parameter_set(source), load_payload(source), None
        what = f"actuator set {source}"
    if payload is not None:
        what += f" with a {payload.mass:.4g} kg payload"
    state, about = _operating_point(actuator, payload, point or AtRest())
    lp = linearize(actuator, payload, state, about)
    return LinearSource(lp, gains, f"{what}, linearized", actuator)


def source_references(source: LinearSource) -> tuple[ReferenceVariables, str]:
    """The reference variables (Table 3-II) that make the source's gains dimensionless, and the
    name of the set they come from (a linear set has no actuator: the thesis's set)."""
    from phact.parameters import load_parameter_set
    from phact.parameters.reference import reference_variables

    if source.actuator is not None:
        return reference_variables(source.actuator), source.actuator.name
    note = f"{THESIS_SET} (a linear set has no actuator of its own)"
    return reference_variables(load_parameter_set(THESIS_SET)), note
