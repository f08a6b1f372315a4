"""The port of the compiled system at rest: its state-space model from the numerical Jacobian.

The impedance law's port (inputs the desired force F_d and the environment's push F_ext [N],
outputs the ram position x [m] and velocity v [m/s]) read off the compiled right-hand side
itself, differentiated about the rest state (``phact.analysis.testbench.small_signal``: the
ram free and centred, friction removed, chambers and lines at the null pressure 0.8 P_s), so
that every part a set has (lines, a leaking valve, a second-order spool) is in it. It is a
:class:`~phact.analysis.linear.passivity.PortModel`, the same object the linear model's
``actuator_port`` gives, so the passivity tests, Z-width maps and the datasheet's figures
read either alike. Moved here from chapter 6's figures of merit so that the datasheet can
use it too.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import matrix_balance

from phact.analysis.linear.passivity import PortModel, check_force_loop
from phact.analysis.testbench.small_signal import rest_jacobian
from phact.control import Controller, ImpedanceController
from phact.loads import ShakenPayload
from phact.model import actuator as model
from phact.parameters import ActuatorParameters
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.validation import non_negative, positive

__all__ = ["closed_port", "numerical_port", "rest_simulation"]

_PUSH_STEP = 1.0
"""N: the central-difference step of the port force (the Jacobian is linear well beyond)."""


def rest_simulation(actuator: ActuatorParameters, controller: Controller,
                    payload: float, push: float = 0.0) -> Simulation:
    """The ram centred and at rest carrying ``payload`` [kg], chambers at the null pressure,
    pushed along +x by a steady ``push`` [N] (a ``ShakenPayload``: the port's input)."""
    non_negative("payload", payload, "must be a payload mass >= 0 in kg")
    return Simulation(actuator, ShakenPayload(mass=payload, force_offset=push), controller,
                      InitialState.at_null(actuator))


def _scale(simulation: Simulation) -> np.ndarray:
    scale = simulation.state_scale()
    return np.where(scale > 0.0, scale, 1.0)


def _rhs_at_rest(simulation: Simulation) -> np.ndarray:
    free = Simulation(simulation.actuator.without_friction(), simulation.load,
                      simulation.controller, simulation.initial)
    modes = np.zeros(model.N_MODES)
    modes[model.MODE_DIRECTION] = 1.0
    rates = np.empty(free.n_states)
    free.kernels.rhs(0.0, free.state_vector(), modes, free.parameter_vector(), rates)
    return rates


def _column(actuator, controller_pair, payload, pushes=(0.0, 0.0)) -> np.ndarray:
    """(rhs(second) - rhs(first)) at rest for two controllers or two pushes."""
    first, second = controller_pair
    return (_rhs_at_rest(rest_simulation(actuator, second, payload, pushes[1]))
            - _rhs_at_rest(rest_simulation(actuator, first, payload, pushes[0])))


def _outputs(n: int) -> np.ndarray:
    C = np.zeros((2, n))
    C[0, 0] = C[1, 1] = 1.0  # the state vector starts [x, v, ...] (Simulation.state_vector)
    return C


NEUTRAL = 1e-9
"""A pole under this fraction of the Jacobian's spectral radius is neutral, a pole at 0."""
UNSEEN = 1e-3
"""A neutral mode that sees each input at under this fraction of the input's own size does not
see it: the columns are central differences of the rates, which leave a mode no input reaches
(the common pressure of the rig with its spool closed) at about 7e-5 of them, where a reached
one (the ram's position under force feedback) sees them at order 1."""


def _unreached_neutral(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """An orthonormal basis (columns) of the left null vectors w of ``A`` with w B = 0."""
    poles = np.abs(np.linalg.eigvals(A))
    count = int(np.sum(poles <= NEUTRAL * max(poles.max(), 1e-300)))
    if count == 0:
        return np.zeros((A.shape[0], 0))
    left_null = np.linalg.svd(A)[0][:, -count:]
    # The combinations w = N c of the left null vectors that see no input: (N^T B)^T c = 0,
    # each input measured against its own size.
    sizes = np.maximum(np.linalg.norm(B, axis=0), 1e-300)
    directions, seen, _ = np.linalg.svd(left_null.T @ (B / sizes), full_matrices=True)
    reached = int(np.sum(seen > UNSEEN))
    return left_null @ directions[:, reached:]


def _reachable(A: np.ndarray, B: np.ndarray, scale: np.ndarray,
               name: str) -> PortModel:
    """The port without its neutral modes that no input reaches.

    The full state may have a mode no port input reaches: the chambers' common pressure (the
    critically lapped valve at null and the leak across the piston change P_L - P_R only),
    neutral (a pole at 0) and unseen at the port, which would make every loop look marginal.
    Such a mode is a left null vector w of A with w B = 0 (the PBH test); the states
    orthogonal to every such w are invariant under A and hold B, so the port restricted to
    them has the same Z(jw) and every other pole. Only those are removed: a slow mode weakly
    reached beside a line's fast ones (a valve leaking at null restores the common pressure
    slowly) is the port's, and a Krylov rank test that dropped it turned thesis1983_rig's
    static stiffness negative."""
    # The test in the states' own scales (positions in m beside pressures in Pa would swamp
    # it); the port then balanced (scipy's matrix_balance), since a line's states have no
    # declared scale.
    first = np.diag(scale)
    Af, Bf = np.linalg.solve(first, A @ first), np.linalg.solve(first, B)
    Cf = _outputs(A.shape[0]) @ first
    unreached = _unreached_neutral(Af, Bf)
    if unreached.shape[1]:
        basis = np.linalg.svd(unreached, full_matrices=True)[0][:, unreached.shape[1]:]
        Af, Bf, Cf = basis.T @ Af @ basis, basis.T @ Bf, Cf @ basis
    _, (balance, _) = matrix_balance(Af, permute=False, separate=True)
    return PortModel(Af * (1.0 / balance)[:, None] * balance[None, :], Bf / balance[:, None],
                     Cf * balance[None, :], name)


def _external_column(actuator: ActuatorParameters, controller: Controller,
                     payload: float) -> np.ndarray:
    return _column(actuator, (controller, controller), payload,
                   (-_PUSH_STEP, _PUSH_STEP)) / (2.0 * _PUSH_STEP)


def numerical_port(actuator: ActuatorParameters, force_gain: float,
                   payload: float) -> PortModel:
    """The impedance law's port (inputs the desired force F_d and F_ext [N], outputs x [m] and
    v [m/s]) from the compiled system's Jacobian at rest, the outer law off (K = B = 0).

    The F_d column is the rates' change with the law's velocity set-point under a unit
    damping (F_d = -B (v - v_set) = v_set at rest), so every part the set has (lines, a
    leaking valve, a second-order spool) is in it. ``phact.analysis.linear.passivity``
    takes it as it takes the linear model's ``actuator_port``."""
    positive("force_gain", force_gain, "must be a positive K_aK_F in A/N")
    law = ImpedanceController(Step(0.0), 0.0, force_gain)
    rest = rest_simulation(actuator, law, payload)
    A = rest_jacobian(rest)
    # The same actuator under a vanishing force loop: its own fastest pole, for scale.
    own = rest_jacobian(rest_simulation(actuator, ImpedanceController(Step(0.0), 0.0, 1e-12),
                                        payload))
    check_force_loop(A, max(float(np.max(np.abs(np.linalg.eigvals(own)))), 1.0), force_gain)
    h = 1e-3  # m/s of v_set: the law is linear in it, so any small step is exact
    desired = _column(actuator, (
        ImpedanceController(Step(0.0), 0.0, force_gain, 1.0, velocity_setpoint=-h),
        ImpedanceController(Step(0.0), 0.0, force_gain, 1.0, velocity_setpoint=h),
    ), payload) / (2.0 * h)
    B = np.column_stack([desired, _external_column(actuator, law, payload)])
    return _reachable(A, B, _scale(rest), f"{actuator.name}, K_aK_F = {force_gain:g} A/N")


def closed_port(actuator: ActuatorParameters, controller: Controller,
                payload: float) -> PortModel:
    """Any closed loop's port from the Jacobian at rest: F_ext the only input (the F_d
    column zero), so ``passivity.continuous_margin(port, 0, 0)`` judges the loop as it is."""
    rest = rest_simulation(actuator, controller, payload)
    A = rest_jacobian(rest)
    external = _external_column(actuator, controller, payload)
    B = np.column_stack([np.zeros_like(external), external])
    return _reachable(A, B, _scale(rest), f"{actuator.name}, {type(controller).__name__}")
