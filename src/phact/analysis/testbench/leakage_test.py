"""Piston leakage relaxing the sealed air spring (Section 5.2.1), tested on the non-linear model.

The leakage past the piston "makes the restoring force decay with time": held displaced, the
ram's restoring force decays with the time constant tau of
:func:`phact.analysis.laws.air_spring.leakage_time_constant`; pushed by a constant force, the
ram creeps. Both tests run the sealed cylinder (spool at null, zero current) of the stiffness
test (:mod:`phact.analysis.testbench.stiffness_test`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from phact.analysis.laws.air_spring import (
    chamber_volumes_at,
    displaced_position,
    leakage_time_constant,
    natural_stiffness,
    sealed_state,
)
from phact.analysis.testbench.stiffness_test import charged_pressure, null_current
from phact.elements.air_spring import polytropic_pressure
from phact.engine import Recording, Solver
from phact.errors import ParameterError
from phact.loads import Immobilized
from phact.loads.shaker import ShakenPayload
from phact.parameters import ActuatorParameters
from phact.result import SimulationResult
from phact.simulation import InitialState, Simulation
from phact.validation import finite, positive

__all__ = [
    "LEAKAGE_FIT_DECADES",
    "CreepTest",
    "LeakageDecay",
    "creep_under_constant_force",
    "held_displacement_decay",
]

LEAKAGE_FIT_DECADES = 1.0
"""The held-displacement fit uses the record until the force has decayed by this many
decades: long enough to see the exponential, short of the rounding floor."""


def _non_zero(field_name: str, value: float, allowed: str) -> float:
    if finite(field_name, value, allowed) == 0.0:
        raise ParameterError(field_name, value, allowed)
    return float(value)


@dataclass(frozen=True)
class LeakageDecay:
    """The restoring force of a held, displaced ram relaxing through piston leakage.

    ``time_constant`` is fitted (s) to the simulated piston force A_p (P_L - P_R), which
    decays as exp(-t/tau); ``derived`` is :func:`leakage_time_constant` for the run's
    chambers (their compliance V/(k P_av)); ``initial_force`` N; ``result`` the run.
    """

    time_constant: float
    derived: float
    initial_force: float
    displacement: float
    result: SimulationResult = field(repr=False)


def held_displacement_decay(
    actuator: ActuatorParameters,
    *,
    displacement: float,
    position: float = 0.0,
    chamber_pressure: float | None = None,
    duration: float | None = None,
    solver: Solver | None = None,
    recording: Recording | None = None,
) -> LeakageDecay:
    """Displace the sealed ram suddenly by ``displacement`` m from equilibrium at
    ``position`` and hold it there (spool at null, zero current): the restoring force decays.

    The chambers start at the pressures an isentropic displacement leaves (eq. 5.1, n = k,
    from ``chamber_pressure``, default 80 % of supply); the ram is immobilized at
    ``position + displacement``. ``duration`` defaults to 3 derived time constants.
    """
    pressure, _ = sealed_state(actuator, position, chamber_pressure, None)
    charged_pressure(actuator, pressure)
    _non_zero("displacement", displacement, "must be a finite, non-zero length, m")
    held = float(displaced_position(actuator, position, displacement))
    derived = leakage_time_constant(
        actuator, position=held, chamber_pressure=actuator.average_pressure,
        exponent=actuator.heat_capacity_ratio,
    )
    if not math.isfinite(derived):
        raise ParameterError(
            "actuator.leakage_coefficient", 0.0, "a leak-free cylinder holds its force forever"
        )
    left_initial, right_initial = chamber_volumes_at(actuator, position)
    left, right = chamber_volumes_at(actuator, held)
    k = actuator.heat_capacity_ratio
    initial = InitialState(
        pressure_left=polytropic_pressure(pressure, left_initial, left, k),
        pressure_right=polytropic_pressure(pressure, right_initial, right, k),
        position=held,
    )
    duration = 3.0 * derived if duration is None else duration
    positive("duration", duration, "must be a positive time, s")
    recording = Recording(interval=derived / 200.0) if recording is None else recording
    result = Simulation(actuator, Immobilized(), null_current(), initial).run(
        duration, solver, recording
    )
    force = np.abs(result["piston_force"])
    fitted = float(_decay_time_constant(result.time, force))
    return LeakageDecay(fitted, derived, float(result["piston_force"][0]), displacement, result)


def _decay_time_constant(time: np.ndarray, magnitude: np.ndarray) -> float:
    """tau of magnitude ~ exp(-t/tau), by least squares on the log over the first decade."""
    keep = magnitude >= magnitude[0] * 10.0 ** (-LEAKAGE_FIT_DECADES)
    slope = np.polyfit(time[keep], np.log(magnitude[keep]), 1)[0]
    return -1.0 / slope


@dataclass(frozen=True)
class CreepTest:
    """A sealed ram pushed by a constant force creeping through piston leakage.

    A line x - x_0 = a + c t fitted over the second half of the run gives the
    ``creep_velocity`` c (m/s) and the ``time_constant`` a/c (s). Derived from the linear
    model (eqs. 4.3-4.4, sealed ports): the steady creep ``derived_velocity`` =
    F/(B + K tau) with B = b + b_L (the viscous friction resists the creep beside the leakage
    dashpot K tau = A_p^2/R_al), and the asymptote's intercept F (K tau^2 - M)/(B + K tau)^2,
    so ``derived_time_constant`` = (K tau^2 - M)/(B + K tau), tau of
    :func:`leakage_time_constant` and K of the run's chambers; the two agree with tau to
    B/(K tau). ``apparent_stiffness`` N/m is F/(x(t) - x_0) at each recorded time, falling
    as K/(1 + t/tau).
    """

    force: float
    creep_velocity: float
    derived_velocity: float
    time_constant: float
    derived_time_constant: float
    time: np.ndarray = field(repr=False)
    apparent_stiffness: np.ndarray = field(repr=False)
    result: SimulationResult = field(repr=False)


def creep_under_constant_force(
    actuator: ActuatorParameters,
    *,
    force: float,
    duration: float,
    position: float = 0.0,
    chamber_pressure: float | None = None,
    payload_mass: float = 0.0,
    solver: Solver | None = None,
    recording: Recording | None = None,
) -> CreepTest:
    """Push the sealed ram (spool at null) with a constant ``force`` N from t = 0 and watch it
    creep: the static restoring force of the air spring leaks away (Section 5.2.1).

    Coulomb friction would stop the creep once the air spring balances the force: use a
    set without friction (``actuator.without_friction()``) or a force well above stiction.
    """
    pressure, _ = sealed_state(actuator, position, chamber_pressure, None)
    charged_pressure(actuator, pressure)
    _non_zero("force", force, "must be a finite, non-zero force, N")
    positive("duration", duration, "must be a positive time, s")
    load = ShakenPayload(mass=payload_mass, force_offset=force)
    initial = InitialState.at_pressure(pressure, position=position)
    recording = Recording(interval=duration / 1000.0) if recording is None else recording
    result = Simulation(actuator, load, null_current(), initial).run(duration, solver, recording)
    time, x = result.time, result["position"] - position
    late = time >= 0.5 * duration
    velocity, intercept = (float(c) for c in np.polyfit(time[late], x[late], 1))
    stiffness = natural_stiffness(
        actuator, position=position, chamber_pressure=actuator.average_pressure,
        exponent=actuator.heat_capacity_ratio,
    )
    tau = leakage_time_constant(
        actuator, position=position, chamber_pressure=actuator.average_pressure,
        exponent=actuator.heat_capacity_ratio,
    )
    damping = actuator.viscous_damping + load.damping
    mass = actuator.actuator_mass + payload_mass
    if math.isinf(tau):
        derived_velocity, derived_tau = 0.0, math.inf
    else:
        derived_velocity = force / (damping + stiffness * tau)
        derived_tau = (stiffness * tau**2 - mass) / (damping + stiffness * tau)
    with np.errstate(divide="ignore", invalid="ignore"):
        apparent = np.where(x != 0.0, force / x, np.nan)
    return CreepTest(force, velocity, derived_velocity, intercept / velocity, derived_tau,
                     time, apparent, result)
