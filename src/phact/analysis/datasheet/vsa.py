"""The datasheet's fields for a variable-stiffness-actuator user (Grioli et al., IJRR 2015).

Grioli, Wolf, Garabini et al., "Variable stiffness actuators: the user's point of view",
ask every VSA for the same fields; for this pneumatic actuator, whose stiffness preset is its
supply pressure (eq. 5.3 with the chambers at 80 % of supply), they are:

- force-deflection curves at several presets: eq. 5.2 of the sealed, centred ram at
  :data:`PRESET_COUNT` supplies from just above the lowest to the set's;
- the passive deflection range: how far the actuator's own peak force pushes the sealed
  spring (eq. 5.2 inverted), at most the half stroke; and the elastic energy stored there
  (eq. 5.2 integrated in closed form);
- peak and continuous force: the stall force A_p (P_s - P_atm), and the force held at rest
  indefinitely, the valve fully open and the piston leakage fed through it (the compiled
  model's rest state, :func:`~phact.analysis.testbench.consumption.held_at_rest`);
- air consumption and air power at rest (holding the continuous force: a critically lapped
  valve then draws only what the piston leakage passes) and over a cycle (the impedance law
  at the sheet's setting tracking a sine of half the half stroke at :data:`CYCLE_FREQUENCY`,
  carrying the set's payload; its second cycle), in kg/s and normal litres per minute;
- the stiffness-change time by a supply change (from the lowest preset to the set's supply,
  :mod:`phact.analysis.testbench.supply_change`);
- the reflected mass: the moving mass the output carries, a direct drive's ram.
"""

from __future__ import annotations

import numpy as np

from phact.analysis.laws.air_consumption import (
    air_power,
    normal_litres_per_minute,
    standard_cubic_feet_per_minute,
)
from phact.analysis.laws.air_spring import (
    natural_stiffness,
    passive_deflection,
    static_force,
    stored_energy,
)
from phact.analysis.testbench.consumption import cycle_consumption, held_at_rest
from phact.analysis.testbench.supply_change import CHANGE_FRACTION, CHANGE_WINDOW, stiffness_change
from phact.control import ImpedanceController
from phact.errors import PhysicalRangeError
from phact.parameters import ActuatorParameters, Payload
from phact.signals import Sine

from .natural import lowest_supply, maximum_force
from .quantities import ForceDeflection, Quantity

__all__ = [
    "CURVE_POINTS",
    "CYCLE_AMPLITUDE",
    "CYCLE_FREQUENCY",
    "PRESET_COUNT",
    "force_deflection_curves",
    "presets",
    "vsa_quantities",
]

PRESET_COUNT = 5
"""Stiffness presets (supplies) the force-deflection curves are drawn at."""

CURVE_POINTS = 101
"""Deflections each force-deflection curve is sampled at."""

CYCLE_FREQUENCY = 1.0
"""Hz of the cycle the air consumption per cycle is measured over."""

CYCLE_AMPLITUDE = 0.5
"""The cycle's set-point amplitude, as a share of the half stroke."""


def presets(actuator: ActuatorParameters) -> np.ndarray:
    """The supplies [Pa, absolute] of the stiffness presets: :data:`PRESET_COUNT` evenly from
    above the lowest supply (where P_av would reach atmospheric) to the set's own."""
    return np.linspace(lowest_supply(actuator), actuator.supply_pressure,
                       PRESET_COUNT + 1)[1:]


def force_deflection_curves(actuator: ActuatorParameters) -> list[ForceDeflection]:
    """Eq. 5.2 of the sealed, centred ram at each preset, across its passive deflection range
    (the deflection its own peak force gives, each way)."""
    curves = []
    for supply in presets(actuator):
        at = actuator.with_supply_pressure(float(supply))
        reach = passive_deflection(at, maximum_force(at))
        deflection = np.linspace(-reach, reach, CURVE_POINTS)
        force = np.asarray(static_force(at, deflection), float)
        curves.append(ForceDeflection(float(supply), natural_stiffness(at), deflection, force))
    return curves


def _flow_quantity(name: str, label: str, flow: float | None, gas_constant: float,
                   method: str) -> Quantity:
    also = () if flow is None else (
        ("si", normal_litres_per_minute(flow, gas_constant), "NL/min"),
        ("thesis", standard_cubic_feet_per_minute(flow, gas_constant), "SCFM"))
    return Quantity(name, label, flow, "kg/s", "vsa", method, also)


def _power(actuator: ActuatorParameters, flow: float | None) -> float | None:
    if flow is None:
        return None
    return air_power(flow, actuator.supply_pressure, actuator.atmospheric_pressure,
                     actuator.gas_constant, actuator.supply_temperature)


def _cycle(actuator: ActuatorParameters, payload: Payload | None, force_gain: float,
           stiffness: float, damping: float):
    """The cycle's consumption, or (None, why) where it cannot be run."""
    if stiffness <= 0.0:
        return None, "none: the setting asks for no stiffness, so nothing tracks the cycle"
    signal = Sine(amplitude=CYCLE_AMPLITUDE * actuator.half_stroke, frequency=CYCLE_FREQUENCY)
    controller = ImpedanceController(signal, stiffness, force_gain, damping)
    try:
        cycle = cycle_consumption(actuator, controller, 0.0 if payload is None else payload.mass,
                                  1.0 / CYCLE_FREQUENCY)
    except PhysicalRangeError as failure:
        return None, f"none: the cycle's run failed ({failure})"
    return cycle, (f"the impedance law at the setting (K_x, K_v, K_aK_F above) tracking x_set "
                   f"= {CYCLE_AMPLITUDE:g} x_stop sin(2 pi {CYCLE_FREQUENCY:g} Hz t), the "
                   "set's payload: the supply mass over the second cycle (the valve's "
                   "supply-side flows, compiled model)")


def vsa_quantities(actuator: ActuatorParameters, payload: Payload | None, force_gain: float,
                   stiffness: float, damping: float) -> list[Quantity]:
    """The VSA group at the controller setting (K_aK_F [A/N], K_x [N/m], K_v [N s/m]) the
    per-cycle consumption is measured with (module docstring)."""
    q = []
    peak = maximum_force(actuator)
    q.append(Quantity("force_peak", "peak force (stall)", peak, "N", "vsa",
                      "A_p (P_s - P_atm): one chamber at supply, the other exhausted (eq. 3.19 "
                      "at rest, leakage and friction aside)"))
    held = held_at_rest(actuator)
    unsettled = "" if held.solved else " (no exact rest state found: the end of an 11 s run)"
    q.append(Quantity("force_continuous", "continuous force (held at rest)", held.force, "N",
                      "vsa", "A_p (P_L - P_R) held indefinitely: the ram still, the valve at the "
                      "rated current, the piston leakage fed through it (rest state of the "
                      f"compiled model){unsettled}"))
    reach = passive_deflection(actuator, peak)
    q.append(Quantity("passive_deflection_range", "passive deflection range (each way)", reach,
                      "m", "vsa", "the sealed, centred ram's deflection under the peak force "
                      "(eq. 5.2 inverted, n = k, 80 % of supply), at most the half stroke"))
    q.append(Quantity("stored_energy", "stored elastic energy", float(stored_energy(
        actuator, reach)), "J", "vsa", "eq. 5.2 integrated over the passive deflection range "
        "(closed form, polytropic n = k)"))
    q.append(Quantity("reflected_mass", "reflected mass", actuator.actuator_mass, "kg", "vsa",
                      "the ram's moving mass m: a direct drive, no transmission between the "
                      "piston and the output"))
    rest = ("the rest state holding the continuous force: the supply-side flow of the valve "
            "(a critically lapped valve: only what the piston leakage R_al (P_L - P_R) passes; "
            f"holding no force it draws nothing){unsettled}")
    q.append(_flow_quantity("air_consumption_at_rest", "air consumption at rest",
                            held.supply_mass_flow, actuator.gas_constant, rest))
    q.append(Quantity("air_power_at_rest", "air power at rest", _power(actuator,
                      held.supply_mass_flow), "W", "vsa",
                      "m' R T ln(P_s/P_atm): isothermal compression of that flow"))
    cycle, how = _cycle(actuator, payload, force_gain, stiffness, damping)
    flow = None if cycle is None else cycle.mean_flow
    q.append(_flow_quantity("air_consumption_per_cycle", "air consumption per cycle (mean)",
                            flow, actuator.gas_constant, how))
    q.append(Quantity("air_mass_per_cycle", "air mass per cycle", None if cycle is None
                      else cycle.mass, "kg", "vsa", how))
    q.append(Quantity("air_power_per_cycle", "air power per cycle (mean)", _power(actuator, flow),
                      "W", "vsa", "m' R T ln(P_s/P_atm) of the cycle's mean flow"))
    change = stiffness_change(actuator, float(presets(actuator)[0]))
    if change.sealed:
        words = ("none: the valve at null seals the chambers, so a supply change never reaches "
                 "them (the preset changes only through a controller)")
    elif not change.reached:
        words = f"none within {CHANGE_WINDOW:g} s: slower than the window"
    else:
        words = (f"supply stepped from the lowest preset ({change.from_supply:.4g} Pa) to the "
                 f"set's, the ram held, the valve at null: eq. 5.3 at the chambers' mean "
                 f"pressure covers {CHANGE_FRACTION:.0%} of its change (compiled model)")
    q.append(Quantity("stiffness_change_time", "stiffness change time (supply change)",
                      change.time, "s", "vsa", words))
    return q
