"""The non-linear model linearized numerically about a rest state, with whatever parts it has.

The thesis's linear model (eqs. 4.3-4.5) describes its own valve, orifice and chamber laws
only; a set with a line, a leaking valve, a second-order spool or a signal path needs another
route to its small-signal dynamics. Here the compiled right-hand side itself is differentiated
by central differences about an equilibrium: the ram at rest and free (friction removed: Coulomb
friction has no slope once the ram slides, and a stuck ram opens every loop through its
payload), the chambers and lines at one pressure, every other state at rest. A valve that leaks
at null holds its chambers at a pressure of its own (section 3.3.5.2): the rest state is first
settled there (:func:`settled`), the states other than the ram's position solved for zero rates;
a closed-centre valve, at rest at any common pressure, keeps the one it is given. The eigenvalues
of that Jacobian are the poles of the model's small-signal dynamics; where the largest real
part crosses zero as a gain grows is the loop's stability limit, and the crossing pair's
imaginary part its oscillation frequency.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from phact.errors import ParameterError
from phact.model import actuator as model
from phact.simulation import InitialState, Simulation

__all__ = ["StabilityLimit", "rest_current_response", "rest_jacobian", "rest_poles", "rest_state",
           "settled", "stability_limit"]

RELATIVE_STEP = 1e-6
"""Central-difference step, relative to each state's scale."""


def _scales(simulation: Simulation) -> np.ndarray:
    scale = simulation.state_scale()
    return np.where(scale > 0.0, scale, 1.0)


SETTLED_RATE = 1e-9
"""A state counts as settled when its rate, over its scale, is below this (1/s)."""


def _rest_modes() -> np.ndarray:
    modes = np.zeros(model.N_MODES)
    modes[model.MODE_DIRECTION] = 1.0
    return modes


def _scaled_rates(simulation: Simulation, y: np.ndarray, scales: np.ndarray) -> np.ndarray:
    rates = np.empty(y.size)
    simulation.kernels.rhs(0.0, y, _rest_modes(), simulation.parameter_vector(), rates)
    return rates / scales


def _free(simulation: Simulation) -> Simulation:
    return Simulation(simulation.actuator.without_friction(), simulation.load,
                      simulation.controller, simulation.initial, simulation.extensions)


def rest_state(simulation: Simulation) -> np.ndarray:
    """The full state vector of ``simulation`` (friction removed) at the rest state nearest
    its initial one: every state but the ram's position solved, by least squares in scaled
    coordinates, for zero rates. Where the initial state is at rest already (a closed-centre
    valve at any common pressure) it is kept as given; a valve leaking at null moves its
    chambers, and any line, to the pressure its edges' flows balance at (section 3.3.5.2)."""
    free = _free(simulation)
    y0 = free.state_vector()
    scales = _scales(free)
    if np.max(np.abs(_scaled_rates(free, y0, scales))) < SETTLED_RATE:
        return y0
    moving = np.arange(1, y0.size)

    def residual(scaled: np.ndarray) -> np.ndarray:
        y = y0.copy()
        y[moving] = scaled * scales[moving]
        return _scaled_rates(free, y, scales)

    found = least_squares(residual, y0[moving] / scales[moving], xtol=1e-15, ftol=1e-15,
                          gtol=1e-15, method="lm")
    y = y0.copy()
    y[moving] = found.x * scales[moving]
    if not np.all(np.isfinite(y)) or np.max(np.abs(residual(found.x))) > 1e3 * SETTLED_RATE:
        raise ParameterError("initial", simulation.initial,
                             "has no rest state near it (the valve's leakage balances "
                             "nowhere between atmosphere and supply): check the valve")
    return y


def settled(simulation: Simulation) -> InitialState:
    """The ram's and chambers' part of :func:`rest_state`, as an initial state."""
    y = rest_state(simulation)
    return InitialState(pressure_left=float(y[model.PRESSURE_LEFT]),
                        pressure_right=float(y[model.PRESSURE_RIGHT]),
                        position=float(y[model.POSITION]), velocity=float(y[model.VELOCITY]),
                        spool_position=float(y[model.SPOOL]))


def rest_jacobian(simulation: Simulation) -> np.ndarray:
    """d(dy/dt)/dy of ``simulation``'s compiled system at its rest state, the ram free.

    The initial state should be near an equilibrium (the ram at rest, spool at null, equal
    chamber pressures): it is settled first (:func:`settled`); the actuator is taken without
    friction (see the module's note)."""
    free = _free(simulation)
    y0 = rest_state(simulation)
    p = free.parameter_vector()
    modes = _rest_modes()
    evaluate = free.kernels.rhs
    scales = _scales(free)
    n = y0.size
    jacobian = np.empty((n, n))
    plus, minus = np.empty(n), np.empty(n)
    for column in range(n):
        h = RELATIVE_STEP * scales[column]
        y = y0.copy()
        y[column] += h
        evaluate(0.0, y, modes.copy(), p, plus)
        y[column] -= 2.0 * h
        evaluate(0.0, y, modes.copy(), p, minus)
        jacobian[:, column] = (plus - minus) / (2.0 * h)
    if not np.all(np.isfinite(jacobian)):
        raise ParameterError("initial", simulation.initial,
                             "gives a non-finite Jacobian: choose a state inside the model's "
                             "range (pressures between atmosphere and supply)")
    return jacobian


def rest_poles(simulation: Simulation) -> np.ndarray:
    """Eigenvalues of :func:`rest_jacobian`, 1/s (real parts < 0: decaying)."""
    return np.linalg.eigvals(rest_jacobian(simulation))


@dataclass(frozen=True)
class StabilityLimit:
    """Where a gain makes the rest state unstable: the gain (its own unit), the frequency of
    the pair that crosses (Hz; 0 for a real pole), and whether the search found one below
    ``highest`` (``gain`` is then ``highest`` itself, a lower bound)."""

    gain: float
    frequency: float
    found: bool


def _growth(poles: np.ndarray) -> float:
    # A pole at the origin (a free payload's position) is neutral, not a growth.
    return float(np.max(np.where(np.abs(poles) < 1e-6, -np.inf, poles.real)))


def stability_limit(build: Callable[[float], Simulation], lowest: float, highest: float,
                    *, rtol: float = 0.01) -> StabilityLimit:
    """The smallest gain in [``lowest``, ``highest``] at which ``build(gain)``'s rest state is
    unstable, by a log-spaced scan then bisection to ``rtol``; ParameterError if the lowest
    gain is unstable already (no limit to bracket)."""
    if not (0.0 < lowest < highest and math.isfinite(highest)):
        raise ParameterError("gains", (lowest, highest),
                             "must be 0 < lowest < highest, finite (the range to search)")
    if _growth(rest_poles(build(lowest))) > 0.0:
        raise ParameterError("gains", lowest, "is unstable already at the lowest gain: lower it")
    scan = np.geomspace(lowest, highest, 25)
    stable = lowest
    for gain in scan[1:]:
        if _growth(rest_poles(build(gain))) > 0.0:
            break
        stable = gain
    else:
        return StabilityLimit(highest, 0.0, False)
    unstable = gain
    while unstable / stable > 1.0 + rtol:
        middle = math.sqrt(stable * unstable)
        if _growth(rest_poles(build(middle))) > 0.0:
            unstable = middle
        else:
            stable = middle
    poles = rest_poles(build(unstable))
    crossing = poles[np.argmax(np.where(np.abs(poles) < 1e-6, -np.inf, poles.real))]
    return StabilityLimit(unstable, abs(crossing.imag) / (2.0 * math.pi), True)


CURRENT_STEP = 1e-6
"""Central-difference step of the servo current, A, for the input's column."""


def rest_current_response(actuator, load, frequencies, output: str = "velocity") -> np.ndarray:
    """The small-signal response of ``output`` (a state: ``velocity`` m/s, ``position`` m) to
    the servo current at ``frequencies`` (Hz), open loop at the null rest state, friction
    removed: C (j omega I - A)^-1 B with A the rest Jacobian and B the rates' derivative in
    the current, (unit)/A, complex."""
    from phact.control import OpenLoop
    from phact.signals import Step

    def open_loop(current: float) -> Simulation:
        return Simulation(actuator, load, OpenLoop(Step(current)), InitialState.at_null(actuator))

    rest = open_loop(0.0)
    jacobian = rest_jacobian(rest)
    y0 = rest_state(rest)
    scales = _scales(rest)
    column = (_scaled_rates(_free(open_loop(CURRENT_STEP)), y0, scales)
              - _scaled_rates(_free(open_loop(-CURRENT_STEP)), y0, scales)) * scales / (
        2.0 * CURRENT_STEP)
    at = model.STATE_NAMES.index(output)
    identity = np.eye(jacobian.shape[0])
    return np.array([np.linalg.solve(2j * math.pi * f * identity - jacobian, column)[at]
                     for f in np.atleast_1d(frequencies)])
