"""The actuator's fastest time scales, from which a safe fixed integration step follows."""

from __future__ import annotations

import math

from phact.elements.air_spring import air_spring_stiffness
from phact.elements.chamber import chamber_volumes
from phact.elements.damper import linearized_damping
from phact.elements.orifice import rated_mass_flow
from phact.kernel_cache import plain_python
from phact.model.null import edge_flow
from phact.parameters import ActuatorParameters
from phact.parameters.reference import reference_variables

STEPS_PER_TIME_SCALE = 5
"""RK4 steps per fastest time scale: the local error is then ~(1/5)^5/120, about 3e-6, and h
times the fastest rate, 0.2, is far inside RK4's stability limit (2.8); the stiffest closed
loops of the impedance map (K_aK_F = 3 mA/lbf) put their fastest pole at h |lambda| = 0.36.
Measured against the tight reference on every example (``benchmarks/step_error.py``), the
position error is under 3e-6 of the stroke and the sensor force under 0.04 % of its peak."""


def line_conditions(params: ActuatorParameters) -> tuple[float, float, float, float]:
    """What a line's time scales are read at: the gas, atmospheric pressure (its lowest
    density) and the valve's rated flow (its largest)."""
    full_area = params.port_width * params.max_spool_position
    rated_flow = plain_python(rated_mass_flow)(
        params.discharge_coefficient, full_area, params.average_density,
        params.supply_pressure, params.atmospheric_pressure,
    )
    return (params.gas_constant, params.supply_temperature, params.atmospheric_pressure,
            rated_flow)


FILLING_RATIO = 0.8
"""The pressure ratio across a fully open edge at which its filling of the line is read: the
thesis's null balance (Sec. 3.3.5.2), where a leaking valve's chambers rest."""


def line_filling_rate(params: ActuatorParameters) -> float:
    """The rate, 1/s, at which the valve's supply edge, fully open, fills the line's first
    segment (the gas its openings feed directly): n R T rho_av (dQ/dP) / (A l), dQ/dP the set's
    orifice law's slope at ``FILLING_RATIO`` of the supply; 0 without a line.

    Unlike a wave, this rate is not linear (the compressible laws' slope grows without bound
    as the ratio nears 1), so the integrator cannot take it exactly: a blocked ram driven to
    one side brings its supply-side segment to the supply through it, and RK4's error there
    grows with the step. Read at 0.8 it keeps the immobilized rig's steady force (f_out of
    Fig. 3-12) within 0.4 % of the tight reference (``tests/integration/test_lines.py``), where
    the wave limit alone (1.6 ms on the rig set) left it 6 % low."""
    volume, exponent = params.line.valve_end()
    if volume <= 0.0:
        return 0.0
    full_area = params.port_width * params.max_spool_position
    supply = params.supply_pressure
    downstream, nudge = FILLING_RATIO * supply, 1e-4 * supply
    slope = (edge_flow(params, full_area, supply, downstream - nudge)
             - edge_flow(params, full_area, supply, downstream + nudge)) / (2.0 * nudge)
    return (exponent * params.gas_constant * params.supply_temperature
            * params.average_density * abs(slope) / volume)


def line_step_limit(params: ActuatorParameters) -> float:
    """The longest step the line allows, s (``Line.step_limit``; infinite without one): its
    waves are propagated exactly (``phact.engine.exponential``), so the step need not resolve
    them, only keep their coupling to the rest and the explicit friction stable."""
    return params.line.step_limit(*line_conditions(params))


def fastest_rate(params: ActuatorParameters, moving_mass: float | None) -> float:
    """Largest characteristic rate of the actuator, 1/s.

    The valve's spool (the lag 1/T of eq. 3.22 for the thesis's valve); and, if the ram
    moves (``moving_mass`` kg, actuator plus payload; None for an immobilized ram), the
    air-spring frequency with the ram against an end stop, where the smaller chamber is
    stiffest (eq. 5.3 with the chamber law's n P: k P_av for the thesis's), and the damping
    rate (b + linearized damper at the reference velocity v*, eq. 5.7) over the mass. A line
    whose waves the integrator propagates exactly adds none of theirs (their bound is
    ``line_step_limit``), only the valve's filling of its first segment
    (``line_filling_rate``);
    a regulator adds its lag's rate; a friction law its own (``Friction.fastest_rate`` at the
    reference velocity).
    """
    full_area = params.port_width * params.max_spool_position
    gas = (params.heat_capacity_ratio, params.gas_constant, params.supply_temperature)
    rates = [params.valve.fastest_rate(params.spool_time_constant, params.supply_pressure),
             params.chamber.fastest_rate(),
             params.line.fastest_rate(*line_conditions(params)),
             line_filling_rate(params),
             params.supply.fastest_rate(params.supply_pressure, params.atmospheric_pressure,
                                        params.discharge_coefficient, full_area,
                                        params.average_density, *gas),
             params.damper.fastest_rate()]
    if moving_mass is not None:
        large, small = plain_python(chamber_volumes)(
            params.centre_chamber_volume, params.piston_area, params.half_stroke
        )
        extra = params.chamber.extra_volume()
        exponent, pressure = params.chamber.spring_terms(
            params.heat_capacity_ratio, params.average_pressure, params.supply_pressure
        )
        stiffness = air_spring_stiffness(
            exponent, pressure, params.piston_area, large + extra, small + extra
        )
        rates.append(math.sqrt(stiffness / moving_mass))
        velocity = reference_variables(params).velocity
        # A driven orifice may close to its least opening: c grows as 1/a_d^2 (eq. 5.6).
        least = params.damper.least_opening(params.damper_opening)
        coefficient = params.damper_force_coefficient * (params.damper_opening / least) ** 2
        damping = params.viscous_damping + linearized_damping(coefficient, velocity)
        rates.append(damping / moving_mass)
        # A friction law with dynamics of its own (LuGre's bristles, Stribeck's slope).
        rates.append(params.friction.fastest_rate(params.stiction, params.slip, moving_mass,
                                                  velocity))
    return max(rates)


def default_step(
    params: ActuatorParameters, moving_mass: float | None, load_rate: float | None = None
) -> float:
    """A fixed RK4 step, s: 1/5 of the fastest time scale (see ``fastest_rate``), or the
    line's limit if shorter (``line_step_limit``).

    ``load_rate`` (1/s) is the load's own fastest rate, if it has one (a contact spring).
    """
    rate = fastest_rate(params, moving_mass)
    if load_rate is not None:
        rate = max(rate, load_rate)
    return min(1.0 / (STEPS_PER_TIME_SCALE * rate), line_step_limit(params))
