"""The non-linear model linearized numerically about a rest state, with whatever parts it has.

The thesis's linear model (eqs. 4.3-4.5) describes its own valve, orifice and chamber laws
only; a set with a line, a jet-pipe valve, a second-order spool or a signal path needs another
route to its small-signal dynamics. Here the compiled right-hand side itself is differentiated
by central differences about an equilibrium: the ram at rest and free (friction removed: Coulomb
friction has no slope once the ram slides, and a stuck ram opens every loop through its
payload), the chambers and lines at one pressure, every other state at rest. The eigenvalues
of that Jacobian are the poles of the model's small-signal dynamics; where the largest real
part crosses zero as a gain grows is the loop's stability limit, and the crossing pair's
imaginary part its oscillation frequency.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from phact.errors import ParameterError
from phact.model import actuator as model
from phact.simulation import Simulation

__all__ = ["StabilityLimit", "rest_jacobian", "rest_poles", "stability_limit"]

RELATIVE_STEP = 1e-6
"""Central-difference step, relative to each state's scale."""


def _scales(simulation: Simulation) -> np.ndarray:
    scale = simulation.state_scale()
    return np.where(scale > 0.0, scale, 1.0)


def rest_jacobian(simulation: Simulation) -> np.ndarray:
    """d(dy/dt)/dy of ``simulation``'s compiled system at its initial state, the ram free.

    The initial state should be an equilibrium (the ram at rest, spool at null, equal
    chamber pressures); the actuator is taken without friction (see the module's note)."""
    free = Simulation(simulation.actuator.without_friction(), simulation.load,
                      simulation.controller, simulation.initial)
    y0 = free.state_vector()
    p = free.parameter_vector()
    modes = np.zeros(model.N_MODES)
    modes[model.MODE_DIRECTION] = 1.0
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
