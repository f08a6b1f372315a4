"""Linear-model coefficients of an actuator parameter set at an operating point (Section 4.2).

Not a plain Jacobian, for the reasons the thesis gives: at a stationary point (at rest) the
damper's derivative d(c|v|v)/dv is zero, and the orifice flows' derivatives are discontinuous
at null (the left and right one-sided slopes in z differ) and singular where a chamber reaches
supply or exhaust pressure (dQ/dP ~ 1/sqrt(dP)). So, following Section 4.2:

- flow gain C_z: the slope of the load flow (Q_L - Q_R)/2 in z at the operating pressures,
  the mean of the two one-sided slopes at null (eqs. 4.1-4.2, assumption 3);
- pressure sensitivity C_P: the mean of -dQ_L/dP_L and -dQ_R/dP_R (assumption 5), zero at
  null for a critically lapped valve; C_1 = C_P/2 + R_al;
- damping: b + b_L plus the damper linearized about a steady velocity, b_h = 2 c |v_ss|
  (eq. 5.7), with v_ss the operating point's own velocity or, at rest, a velocity the user
  names (the thesis's velocity-based damping);
- mean air compliance C_air = V*/(2 k P_av) (eq. 4.4), generalized off centre to the
  stiffness-preserving V_L V_R/((V_L + V_R) k P_av).
Coulomb friction is neglected (assumption 2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from scipy.optimize import brentq

from phact.elements.chamber import chamber_volumes
from phact.elements.damper import damper_driving_force, linearized_damping
from phact.elements.orifice import null_pressure, orifice_volume_flow, servovalve_flows
from phact.errors import ParameterError
from phact.kernel_cache import plain_python
from phact.parameters import ActuatorParameters, Payload
from phact.parameters.linear import LinearParameters
from phact.parameters.reference import reference_variables
from phact.validation import finite, within

__all__ = ["EQUILIBRIUM_TOLERANCE", "OperatingPoint", "linearize"]

EQUILIBRIUM_TOLERANCE = 1e-6
"""Largest net force (relative to A_p P_s) and net chamber inflow (relative to the valve's
full flow) that still counts as an equilibrium."""

@dataclass(frozen=True)
class OperatingPoint:
    """The state a linear model is taken at, SI: pressures absolute, spool position in m.

    Build it with :meth:`at_rest` (stationary: v = 0, spool at null, equal pressures) or
    :meth:`steady_velocity` (a static point: constant velocity with the flows that sustain
    it); ``linearize`` checks that it is an equilibrium.

    Attributes
    ----------
    pressure_left : float
        P_L, the left chamber's pressure, Pa absolute.
    pressure_right : float
        P_R, the right chamber's pressure, Pa absolute.
    velocity : float
        The ram's velocity v, m/s (default 0).
    spool_position : float
        The spool's position z, m (default 0: at null).
    position : float
        The ram's position x, m (default 0: centred).
    external_force : float
        The steady external force F_ext on the ram along +x, N (default 0).
    """

    pressure_left: float
    pressure_right: float
    velocity: float = 0.0
    spool_position: float = 0.0
    position: float = 0.0
    external_force: float = 0.0

    @property
    def load_pressure(self) -> float:
        """P_pl = P_L - P_R [Pa]."""
        return self.pressure_left - self.pressure_right

    @property
    def mean_pressure(self) -> float:
        """(P_L + P_R)/2 [Pa]."""
        return 0.5 * (self.pressure_left + self.pressure_right)

    def describe(self) -> str:
        """The point in words, SI and psia, for reports."""
        psi = 6894.757
        return (
            f"P_L = {self.pressure_left / psi:.4g} psia, P_R = {self.pressure_right / psi:.4g} "
            f"psia, v = {self.velocity:.4g} m/s, z = {self.spool_position:.4g} m, "
            f"x = {self.position:.4g} m, F_ext = {self.external_force:.4g} N"
        )

    @classmethod
    def at_rest(
        cls, actuator: ActuatorParameters, chamber_pressure: float | None = None,
        position: float = 0.0,
    ) -> OperatingPoint:
        """The stationary point: at rest, spool at null, both chambers at ``chamber_pressure``
        (absolute Pa; default 80 % of supply, the null-leakage pressure of Section 3.3.5.2)."""
        pressure = (
            null_pressure(actuator.supply_pressure)
            if chamber_pressure is None else chamber_pressure
        )
        return cls(pressure, pressure, position=position)

    @classmethod
    def steady_velocity(
        cls, actuator: ActuatorParameters, payload: Payload | None, velocity: float,
        external_force: float = 0.0, position: float = 0.0,
    ) -> OperatingPoint:
        """The static point at a constant ``velocity`` (m/s): the load pressure that balances
        damping and ``external_force`` (eq. 3.19 without Coulomb friction) and the spool
        position and mean pressure at which both chambers' flows sustain the motion."""
        finite("velocity", velocity, "must be a finite velocity in m/s")
        load_pressure = _balancing_load_pressure(actuator, payload, velocity, external_force)
        required = actuator.piston_area * velocity + actuator.leakage_coefficient * load_pressure
        low = actuator.atmospheric_pressure + 0.5 * abs(load_pressure)
        high = actuator.supply_pressure - 0.5 * abs(load_pressure)
        if not low < high:
            raise ParameterError(
                "velocity", velocity,
                f"needs a load pressure of {load_pressure:.4g} Pa, more than the supply can "
                "give; choose a smaller velocity or external force",
            )

        def imbalance(mean: float) -> float:
            p_left, p_right = mean + 0.5 * load_pressure, mean - 0.5 * load_pressure
            spool = _spool_for_flow(actuator, required, p_left, "left")
            return _valve_flows(actuator, spool, p_left, p_right)[1] + required

        span = high - low
        mean = brentq(imbalance, low + 1e-9 * span, high - 1e-9 * span, xtol=1e-9 * span)
        p_left, p_right = mean + 0.5 * load_pressure, mean - 0.5 * load_pressure
        spool = _spool_for_flow(actuator, required, p_left, "left")
        if abs(spool) > actuator.max_spool_position:
            raise ParameterError(
                "velocity", velocity,
                f"needs a spool opening of {spool:.4g} m, beyond max_spool_position = "
                f"{actuator.max_spool_position:.4g} m; choose a smaller velocity",
            )
        return cls(p_left, p_right, velocity=velocity, spool_position=spool, position=position,
                   external_force=external_force)


# ----- the non-linear model's pieces, without Coulomb friction (assumption 2) -----------------


def _moving(actuator: ActuatorParameters, payload: Payload | None) -> tuple[float, float]:
    if payload is None:
        return actuator.actuator_mass, 0.0
    return actuator.actuator_mass + payload.mass, payload.damping


def _balancing_load_pressure(actuator: ActuatorParameters, payload: Payload | None,
                             velocity: float, external_force: float) -> float:
    _, payload_damping = _moving(actuator, payload)
    resisting = (actuator.viscous_damping + payload_damping) * velocity
    damper = float(damper_driving_force(actuator.damper_force_coefficient, velocity))
    return (resisting + damper - external_force) / actuator.piston_area


def _orifice(actuator: ActuatorParameters, opening: float, upstream: float, chamber: float
             ) -> float:
    """Flow into a chamber through an opening of ``opening`` m of spool travel (eq. 3.26)."""
    return plain_python(orifice_volume_flow)(
        actuator.discharge_coefficient, actuator.port_width * opening,
        actuator.average_density, upstream, chamber,
    )


def _valve_flows(actuator: ActuatorParameters, spool: float, p_left: float, p_right: float
                 ) -> tuple[float, float]:
    """(Q_L, Q_R) into the chambers, eqs. 3.26-3.27: the model's own servovalve law."""
    return plain_python(servovalve_flows)(
        spool, p_left, p_right, actuator.supply_pressure, actuator.atmospheric_pressure,
        actuator.port_width, actuator.discharge_coefficient, actuator.average_density,
    )


def _spool_for_flow(actuator: ActuatorParameters, flow: float, pressure: float, side: str
                    ) -> float:
    """The spool position giving ``flow`` into the left chamber (or out of the right one)."""
    if flow == 0.0:
        return 0.0
    source = actuator.supply_pressure if flow > 0 else actuator.atmospheric_pressure
    per_spool = abs(_orifice(actuator, 1.0, source, pressure))  # flow is linear in |z|
    if per_spool == 0.0:
        raise ParameterError("velocity", flow, f"the {side} chamber has no pressure drop to "
                             "flow through")
    return flow / per_spool


def _slopes_in_spool(actuator: ActuatorParameters, p_left: float, p_right: float, side: float
                     ) -> tuple[float, float]:
    """(dQ_L/dz, dQ_R/dz) just to one side of the point (side = +1 or -1): Q is linear in z
    on each side of null, so the one-sided slope is the flow at a unit opening."""
    return _valve_flows(actuator, side, p_left, p_right)


def _pressure_sensitivity(actuator: ActuatorParameters, spool: float, upstream: float,
                          chamber: float, field: str) -> float:
    """C_P of one orifice, -dQ/dP_chamber = C_d w |z| / sqrt(2 rho_av |dP|) (eq. 4.1)."""
    if spool == 0.0:
        return 0.0
    difference = abs(upstream - chamber)
    if difference == 0.0:
        raise ParameterError(
            field, chamber,
            "equals the pressure the open orifice connects it to: the pressure sensitivity "
            "dQ/dP is infinite there (eq. 4.1); choose an operating point inside the range",
        )
    return (actuator.discharge_coefficient * actuator.port_width * abs(spool)
            / math.sqrt(2.0 * actuator.average_density * difference))


# ----- checks ---------------------------------------------------------------------------------


def _require_thesis_parts(actuator: ActuatorParameters) -> None:
    """Eqs. 4.3-4.5 describe the thesis's valve, orifice law and chamber law, with no line and
    an ideal supply, only."""
    if actuator.thesis_parts:
        return
    others = [f"{part} = {getattr(actuator, part).KIND!r}" for part in ("valve", "orifice",
              "chamber", "line", "supply") if not getattr(actuator, part).is_thesis]
    raise ParameterError(
        "parameters", actuator.name,
        f"chooses parts the thesis's linear model (eqs. 4.3-4.5) does not describe ("
        f"{', '.join(others)}); linearize the set without them (the thesis's spool valve, "
        "incompressible orifice and mean-pressure chamber, no line, an ideal supply), or "
        "measure the non-linear model's frequency response and fit it (phact fit-frf)",
    )


def _check_point(actuator: ActuatorParameters, point: OperatingPoint) -> None:
    for name in ("pressure_left", "pressure_right"):
        within(
            f"operating_point.{name}", getattr(point, name),
            actuator.atmospheric_pressure, actuator.supply_pressure,
            "must be an absolute pressure strictly between atmospheric "
            f"({actuator.atmospheric_pressure:.6g} Pa) and supply "
            f"({actuator.supply_pressure:.6g} Pa): at either end the orifice law's "
            "derivatives are singular",
            include_low=False, include_high=False,
        )
    travel = actuator.max_spool_position
    within(
        "operating_point.spool_position", point.spool_position, -travel, travel,
        f"must lie within the spool travel, |z| <= {travel:.6g} m",
    )
    within(
        "operating_point.position", point.position, -actuator.half_stroke, actuator.half_stroke,
        f"must lie inside the stroke, |x| < {actuator.half_stroke:.6g} m (half_stroke)",
        include_low=False, include_high=False,
    )
    for name in ("velocity", "external_force"):
        finite(f"operating_point.{name}", getattr(point, name), "must be finite")


def _equilibrium_residuals(actuator: ActuatorParameters, payload: Payload | None,
                           point: OperatingPoint) -> tuple[float, float, float]:
    """Net force [N] and net inflows into the left and right chambers [m^3/s] at the point."""
    net_force = actuator.piston_area * point.load_pressure - actuator.piston_area * (
        _balancing_load_pressure(actuator, payload, point.velocity, point.external_force)
    )
    q_left, q_right = _valve_flows(actuator, point.spool_position, point.pressure_left,
                                   point.pressure_right)
    leak = actuator.leakage_coefficient * point.load_pressure
    displaced = actuator.piston_area * point.velocity
    return net_force, q_left - displaced - leak, q_right + displaced + leak


def _require_equilibrium(actuator: ActuatorParameters, payload: Payload | None,
                         point: OperatingPoint) -> None:
    net_force, inflow_left, inflow_right = _equilibrium_residuals(actuator, payload, point)
    force_scale = reference_variables(actuator).force
    flow_scale = abs(_orifice(actuator, actuator.max_spool_position, actuator.supply_pressure,
                              actuator.atmospheric_pressure))
    if (abs(net_force) <= EQUILIBRIUM_TOLERANCE * force_scale
            and max(abs(inflow_left), abs(inflow_right)) <= EQUILIBRIUM_TOLERANCE * flow_scale):
        return
    raise ParameterError(
        "operating_point", point.describe(),
        f"is not an equilibrium of the model: net force {net_force:.4g} N, net inflow "
        f"{inflow_left:.4g} m^3/s (left) and {inflow_right:.4g} m^3/s (right). Use "
        "OperatingPoint.at_rest(...) or OperatingPoint.steady_velocity(...), or linearize at "
        "rest with damping_velocity=... to take the damper about a steady velocity as the "
        "thesis does (eq. 5.7)",
    )


# ----- the linearization ----------------------------------------------------------------------


def _air_compliance(actuator: ActuatorParameters, position: float) -> float:
    volume_left, volume_right = plain_python(chamber_volumes)(
        actuator.centre_chamber_volume, actuator.piston_area, position
    )
    series = volume_left * volume_right / (volume_left + volume_right)
    return series / (actuator.heat_capacity_ratio * actuator.average_pressure)  # eq. 4.4


def _flow_coefficient(actuator: ActuatorParameters, point: OperatingPoint) -> float:
    """C_z = d/dz of the load flow (Q_L - Q_R)/2 (eqs. 4.1-4.4)."""
    p_left, p_right = point.pressure_left, point.pressure_right
    if point.spool_position != 0.0:
        side = math.copysign(1.0, point.spool_position)
        slope_left, slope_right = _slopes_in_spool(actuator, p_left, p_right, side)
        return 0.5 * (slope_left - slope_right) * side
    opening = _slopes_in_spool(actuator, p_left, p_right, 1.0)
    closing = _slopes_in_spool(actuator, p_left, p_right, -1.0)
    # At null the one-sided slopes of Q_L and Q_R differ; the load flow's agree when the
    # chamber pressures are equal, and their mean is the thesis's symmetric C_z otherwise.
    return 0.25 * ((opening[0] - opening[1]) + (closing[1] - closing[0]))


def _leakage(actuator: ActuatorParameters, point: OperatingPoint) -> float:
    """C_1 = C_P/2 + R_al with C_P the mean of the two orifices' sensitivities (eq. 4.4)."""
    supply, exhaust = actuator.supply_pressure, actuator.atmospheric_pressure
    left_source, right_source = (
        (supply, exhaust) if point.spool_position > 0 else (exhaust, supply)
    )
    c_left = _pressure_sensitivity(actuator, point.spool_position, left_source,
                                   point.pressure_left, "operating_point.pressure_left")
    c_right = _pressure_sensitivity(actuator, point.spool_position, right_source,
                                    point.pressure_right, "operating_point.pressure_right")
    return 0.25 * (c_left + c_right) + actuator.leakage_coefficient


def linearize(
    actuator: ActuatorParameters,
    payload: Payload | None = None,
    point: OperatingPoint | None = None,
    damping_velocity: float | None = None,
) -> LinearParameters:
    """The linear model (eqs. 4.3-4.5) of ``actuator`` with ``payload`` at ``point``.

    At rest the damper contributes nothing (its derivative is zero there); ``damping_velocity``
    linearizes it instead about a steady velocity (eq. 5.7), the thesis's velocity-based
    damping.

    Parameters
    ----------
    actuator : ActuatorParameters
        The actuator, SI.
    payload : Payload, optional
        The payload moving with the ram (M_L kg, b_L N s/m); None: the ram alone.
    point : OperatingPoint, optional
        Where to linearize; default :meth:`OperatingPoint.at_rest` (80 % of supply in both
        chambers). It must be an equilibrium of the non-linear model without Coulomb friction.
    damping_velocity : float, optional
        The steady velocity, m/s, the damper is linearized about; refused at a moving point
        (which already carries its velocity).

    Returns
    -------
    LinearParameters
        The coefficients of eqs. 4.3-4.5, SI; its ``operating_point`` says what was used.

    Raises
    ------
    ParameterError
        For a point that is not an equilibrium, or a ``damping_velocity`` at a moving point.
    """
    _require_thesis_parts(actuator)
    point = OperatingPoint.at_rest(actuator) if point is None else point
    _check_point(actuator, point)
    _require_equilibrium(actuator, payload, point)
    if damping_velocity is not None:
        finite("damping_velocity", damping_velocity, "must be finite (m/s)")
        if point.velocity != 0.0:
            raise ParameterError(
                "damping_velocity", damping_velocity,
                "is only for a point at rest: this operating point moves at "
                f"{point.velocity:.4g} m/s and its damper is linearized about that velocity",
            )
    damper_velocity = point.velocity if damping_velocity is None else damping_velocity
    mass, payload_damping = _moving(actuator, payload)
    damper = linearized_damping(actuator.damper_force_coefficient, damper_velocity)  # eq. 5.7
    flow_coefficient = _flow_coefficient(actuator, point)
    how = f"linearized at {point.describe()}"
    if damping_velocity is not None:
        how += f"; damper taken about v_ss = {damping_velocity:.4g} m/s (eq. 5.7)"
    return LinearParameters(
        name=f"{actuator.name} linearized",
        piston_area=actuator.piston_area,
        actuator_mass=actuator.actuator_mass,
        payload_mass=mass - actuator.actuator_mass,
        payload_damping=payload_damping,
        air_compliance=_air_compliance(actuator, point.position),
        spool_time_constant=actuator.spool_time_constant,
        spool_gain=actuator.spool_gain,
        flow_gain=flow_coefficient * actuator.spool_gain * actuator.piston_area,
        damping=actuator.viscous_damping + damper + payload_damping,
        leakage=_leakage(actuator, point),
        operating_point=how,
        sources={"all": f"phact.analysis.linear.linearize of {actuator.name}: {how}"},
    )
