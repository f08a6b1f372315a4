"""Full-state feedback with an observer (Section 6.3.2.2): pole placement, LQR, a position observer.

On the linear model of eqs. 4.3-4.5 (:func:`phact.model.linear.open_loop`), states in the
order of ``phact linearize``: position x [m], velocity v [m/s], load pressure P_L - P_R [Pa]
and, with spool dynamics, the spool position z [m]; input the servo current I [A]. The law
I = -K (x - x_ref), x_ref = [x_set, 0, 0, 0], puts the closed-loop poles at eig(A - B K):
where asked (``place``, python-control's ``place``) or where the quadratic cost
integral (x' Q x + R I^2) dt is least (``lqr``). The rig measures the position only, so the
other states come from a Luenberger observer x_hat' = A x_hat + B I + L (x - x_hat_1), its
poles placed (``place`` on the dual) or L the steady Kalman gain (``lqe``).

As an impedance controller (:func:`impedance_design`), the law is asked for a target
stiffness K_t and damping B_t at the port: the pair of the ram and payload M at w and damping
ratio zeta = B_t / (2 sqrt(K_t M)) (0.7 where no damping is asked), the load pressure's pole
at -3 w and the spool's at -(1/T + 3 w), the observer's poles 4 times the controller's; w is
found (bisection in log w) so that the model's static port stiffness with the observer in the
loop is K_t (pole placement alone fixes the free response, not the port's static stiffness).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
from scipy.linalg import matrix_balance

from phact.errors import ParameterError
from phact.model.linear import open_loop
from phact.parameters.linear import LinearParameters
from phact.validation import non_negative, positive

__all__ = [
    "DEFAULT_DAMPING_RATIO",
    "OBSERVER_SPEEDUP",
    "PLACEMENT_SCALES",
    "PRESSURE_POLE",
    "StateFeedbackDesign",
    "ackermann",
    "impedance_design",
    "lqr_design",
    "observer_gain",
    "place_design",
]

OBSERVER_SPEEDUP = 4.0
"""Default observer poles: the controller's, this many times farther from the origin (the
usual rule that the estimate must settle several times faster than the loop it serves)."""


@dataclass(frozen=True)
class StateFeedbackDesign:
    """A state-feedback gain on the linear model, SI.

    ``gain`` K [A per unit of each state: A/m, A/(m/s), A/Pa, A/m]; ``states`` their names;
    ``closed_loop_poles`` eig(A - B K) [rad/s]; ``A``, ``B`` the model it was designed on
    (B the current column).
    """

    gain: np.ndarray
    states: tuple[str, ...]
    closed_loop_poles: np.ndarray
    A: np.ndarray
    B: np.ndarray

    def instability(self) -> str | None:
        """What is wrong with the designed loop, in words, if it is not asymptotically stable
        (a closed-loop pole on or right of the imaginary axis); None if it is."""
        poles = np.sort_complex(self.closed_loop_poles)
        scale = max(float(np.max(np.abs(poles))), 1.0)
        # Within rounding of the axis (relative to the fastest pole) counts as on it.
        right = [p for p in poles if p.real >= -1e-9 * scale]
        if not right:
            return None
        listed = ", ".join(f"{p.real:.4g}{p.imag:+.4g}j" if p.imag else f"{p.real:.4g}"
                           for p in right)
        unstable = any(p.real > 1e-9 * scale for p in right)
        return (f"the designed loop is {'unstable' if unstable else 'not asymptotically stable'}"
                f": closed-loop pole{'s' if len(right) > 1 else ''} {listed} rad/s "
                f"{'right of' if unstable else 'on'} the imaginary axis")

    def as_dict(self) -> dict:
        """JSON-ready: ``gain`` (list, SI), ``states``, ``closed_loop_poles`` as [re, im]."""
        poles = np.sort_complex(self.closed_loop_poles)
        return {"gain": self.gain.tolist(), "states": list(self.states),
                "closed_loop_poles": [[float(p.real), float(p.imag)] for p in poles]}


def _plant(lp: LinearParameters, spool_dynamics: bool) -> tuple[np.ndarray, np.ndarray, tuple]:
    plant = open_loop(lp, spool_dynamics=spool_dynamics, with_position=True)
    return plant.A, plant.B[:, [0]], tuple(plant.state_labels)


def _as_poles(poles, size: int, field: str) -> np.ndarray:
    values = np.asarray(poles, complex).reshape(-1)
    if values.size != size:
        raise ParameterError(field, poles, f"must give {size} poles, one per state")
    if not np.all(np.isfinite(values)):
        raise ParameterError(field, poles, "must be finite poles in rad/s")
    for p in values:
        if p.imag != 0.0 and not np.any(np.isclose(values, np.conj(p))):
            raise ParameterError(field, poles, f"{p} needs its conjugate: a real law's poles pair")
    return values


def _design(A, B, states, gain) -> StateFeedbackDesign:
    gain = np.asarray(gain, float).reshape(-1)
    return StateFeedbackDesign(gain, states, np.linalg.eigvals(A - B @ gain[None, :]), A, B)


def place_design(
    lp: LinearParameters, poles, spool_dynamics: bool = True
) -> StateFeedbackDesign:
    """The gain that puts the closed-loop poles at ``poles`` [rad/s, one per state]."""
    A, B, states = _plant(lp, spool_dynamics)
    wanted = _as_poles(poles, A.shape[0], "poles")
    try:
        gain = control.place(A, B, wanted)
    except (ValueError, np.linalg.LinAlgError) as error:
        raise ParameterError("poles", poles, f"cannot be placed: {error}") from error
    design = _design(A, B, states, gain)
    _check_placed(design, wanted, poles)
    return design


PLACE_TOLERANCE = 1e-4
"""How near (relative to each pole) the gain found must put the poles asked for; a gain that
misses by more is refused rather than reported as if it met them."""


def _check_placed(design: StateFeedbackDesign, wanted: np.ndarray, poles: object) -> None:
    """ParameterError if the gain's closed-loop poles are not the poles asked for: poles too
    far from the model's own (1e10 rad/s beside its 1e2) leave rounding as the answer."""
    got = np.sort_complex(design.closed_loop_poles)
    asked = np.sort_complex(wanted)
    miss = np.abs(got - asked) > PLACE_TOLERANCE * np.abs(asked) + 1e-9
    if np.any(miss):
        own = float(np.max(np.abs(np.linalg.eigvals(design.A))))
        raise ParameterError(
            "poles", poles,
            f"cannot be placed on this model in double precision: the gain found puts them "
            f"at {', '.join(f'{p:.4g}' for p in got)} rad/s; poles this far from the "
            f"model's own (up to {own:.3g} rad/s) leave rounding as the answer: ask for "
            "poles within a few decades of them",
        )


def lqr_design(
    lp: LinearParameters, q, r: float, spool_dynamics: bool = True
) -> StateFeedbackDesign:
    """The LQR gain for state weights ``q`` (the diagonal, SI: 1/m^2, s^2/m^2, 1/Pa^2, 1/m^2)
    and current weight ``r`` [1/A^2]."""
    A, B, states = _plant(lp, spool_dynamics)
    weights = np.asarray(q, float).reshape(-1)
    if weights.size != A.shape[0] or not np.all(np.isfinite(weights)) or np.any(weights < 0):
        raise ParameterError("q", q, f"must be {A.shape[0]} finite weights >= 0, one per state")
    if not (np.isfinite(r) and r > 0.0):
        raise ParameterError("r", r, "must be a positive weight on the current, 1/A^2")
    try:
        gain, _, _ = control.lqr(A, B, np.diag(weights), np.array([[r]]))
    except (ValueError, ArithmeticError, np.linalg.LinAlgError) as error:
        raise ParameterError("r", r, f"with q = {weights.tolist()}: the Riccati equation of "
                             f"the LQR cannot be solved ({error}): weights this far apart "
                             "are beyond double precision; bring q and r nearer") from error
    design = _design(A, B, states, gain)
    if np.any(design.closed_loop_poles.real > 0.0) or not np.all(np.isfinite(design.gain)):
        # An LQR gain stabilizes whatever it can reach; one that does not was lost to rounding.
        raise ParameterError("r", r, f"with q = {weights.tolist()}: the LQR gain came out "
                             "unstable, lost to rounding: weights this far apart are beyond "
                             "double precision; bring q and r nearer")
    return design


def observer_gain(design: StateFeedbackDesign, poles=None,
                  measure_pressure: bool = False) -> np.ndarray:
    """L of the position observer [1/s, 1/s^2, Pa/(m s), 1/s]: its error poles eig(A - L C)
    at ``poles`` [rad/s], by default the controller's times :data:`OBSERVER_SPEEDUP`.

    With ``measure_pressure`` the observer also reads the load pressure P_L - P_R from two
    chamber pressure sensors (Section 6.4.2-2): C has a second row, and L is n x 2 (its second
    column per Pa of pressure innovation), placed by python-control's multi-output ``place``;
    ``phact.control.ObserverStateFeedback.from_design`` takes either shape."""
    A = design.A
    C = np.zeros((2 if measure_pressure else 1, A.shape[0]))
    C[0, 0] = 1.0
    if measure_pressure:
        C[1, 2] = 1.0
    wanted = (OBSERVER_SPEEDUP * design.closed_loop_poles if poles is None
              else _as_poles(poles, A.shape[0], "observer_poles"))
    if measure_pressure:
        return _two_output_gain(A, C, wanted, poles)
    try:
        gain = control.place(A.T, C.T, wanted)
    except (ValueError, np.linalg.LinAlgError) as error:
        raise ParameterError("observer_poles", poles, f"cannot be placed: {error}") from error
    return np.asarray(gain, float).reshape(-1)


PLACEMENT_SCALES = (1e-3, 1e-2, 1e4, 1e-5)
"""Typical sizes of the states (1 mm, 1 cm/s, 10 kPa, 10 um of spool) in which the two-output
observer is placed: in SI the load pressure is 10^7 times the position, and the multi-output
placement (Yang-Tits, python-control's ``place``) then fails to converge and returns a gain
that meets the poles but amplifies the model's error (a 1 mm release overshoots to 4 mm on the
non-linear model); scaled, it settles as designed."""


def _two_output_gain(A, C, wanted, poles) -> np.ndarray:
    n = A.shape[0]
    scale = np.diag(PLACEMENT_SCALES[:n] if n == 4 else PLACEMENT_SCALES[:3])
    measured = np.diag([PLACEMENT_SCALES[0], PLACEMENT_SCALES[2]])
    A_s = np.linalg.solve(scale, A @ scale)
    C_s = np.linalg.solve(measured, C @ scale)
    try:
        gain = control.place(A_s.T, C_s.T, wanted)
    except (ValueError, np.linalg.LinAlgError) as error:
        raise ParameterError("observer_poles", poles, f"cannot be placed: {error}") from error
    # place gives L_s' for the dual; back to SI: L = S L_s M^-1 (n x 2).
    return scale @ np.asarray(gain, float).T @ np.linalg.inv(measured)


# ----- as an impedance controller: a target stiffness and damping at the port ---------------

ITERATIONS = 14
"""Bisections of the pair's frequency: a factor 1000 bracket to 0.4 % in w, about 1 % in the
static stiffness."""
DEFAULT_DAMPING_RATIO = 0.7
PRESSURE_POLE = 3.0
"""The load pressure's pole at -3 w, the spool's at -(1/T + 3 w): well beyond the pair."""


def _static_stiffness(A: np.ndarray, B: np.ndarray, gain: np.ndarray,
                      observer: np.ndarray) -> float:
    """F_ext over the deflection it holds [N/m] of the plant under the observer-based law
    (the observer does not see F_ext, so its estimate is biased and the full-state law's
    static stiffness would be wrong); inf where the deflection is not positive."""
    n = A.shape[0]
    C = np.zeros(n)
    C[0] = 1.0
    current = B[:, 0]
    closed = np.block([
        [A, -np.outer(current, gain)],
        [np.outer(observer, C), A - np.outer(current, gain) - np.outer(observer, C)],
    ])
    disturbance = np.concatenate([B[:, 1], np.zeros(n)])
    deflection = -np.linalg.solve(closed, disturbance)[0]
    return 1.0 / deflection if deflection > 0.0 else math.inf


def ackermann(A: np.ndarray, b: np.ndarray, poles) -> np.ndarray:
    """The single-input gain k with eig(A - b k) = ``poles`` (Ackermann's formula), in
    balanced coordinates so that states in m and Pa side by side stay well conditioned.

    What :func:`place_design` gives through python-control's ``place`` (the tests check it),
    at a hundredth of the cost: an impedance design is searched over the pair's frequency."""
    n = A.shape[0]
    _, (scale, _) = matrix_balance(A, permute=False, separate=True)
    At = A * (1.0 / scale)[:, None] * scale[None, :]
    bt = b / scale
    reach = np.column_stack([np.linalg.matrix_power(At, i) @ bt for i in range(n)])
    coefficients = np.real(np.poly(poles))
    polynomial = sum(c * np.linalg.matrix_power(At, n - i) for i, c in enumerate(coefficients))
    last = np.zeros(n)
    last[-1] = 1.0
    return (np.linalg.solve(reach.T, last) @ polynomial) / scale


def impedance_design(lp: LinearParameters, stiffness: float,
                     damping: float = 0.0) -> tuple[StateFeedbackDesign, np.ndarray]:
    """(the design with spool dynamics, its position observer's gain L) rendering the
    target stiffness ``stiffness`` K_t [N/m] and damping ``damping`` B_t [N s/m] at the port
    of ``lp`` (module docstring); B_t = 0 asks for zeta = 0.7."""
    positive("stiffness", stiffness,
             "must be a positive target stiffness in N/m (state feedback renders a spring)")
    non_negative("damping", damping, "must be a target damping >= 0 in N s/m")
    plant = open_loop(lp, spool_dynamics=True, with_position=True)
    mass, lag = lp.total_mass, lp.spool_time_constant
    zeta = (damping / (2.0 * math.sqrt(stiffness * mass)) if damping > 0.0
            else DEFAULT_DAMPING_RATIO)
    current = plant.B[:, 0]
    position = np.zeros(plant.A.shape[0])
    position[0] = 1.0

    def placed(omega: float) -> tuple[StateFeedbackDesign, np.ndarray]:
        root = math.sqrt(abs(zeta * zeta - 1.0))
        if zeta < 1.0:
            pair = [complex(-zeta * omega, omega * root), complex(-zeta * omega, -omega * root)]
        else:  # overdamped: two real poles (apart, for the formula's sake)
            pair = [-omega * (zeta - root), -omega * (zeta + root) * 1.001]
        poles = [*pair, -PRESSURE_POLE * omega, -(1.0 / lag + PRESSURE_POLE * omega)]
        gain = ackermann(plant.A, current, poles)
        design = StateFeedbackDesign(gain, tuple(plant.state_labels),
                                     np.linalg.eigvals(plant.A - np.outer(current, gain)),
                                     plant.A, plant.B[:, [0]])
        return design, ackermann(plant.A.T, position, OBSERVER_SPEEDUP * np.asarray(poles))

    def static(omega: float) -> float:
        design, observer = placed(omega)
        return _static_stiffness(plant.A, plant.B, design.gain, observer)

    low, high = 0.05 * math.sqrt(stiffness / mass), 50.0 * math.sqrt(stiffness / mass)
    for _ in range(ITERATIONS):  # the static stiffness grows with w
        middle = math.sqrt(low * high)
        low, high = (middle, high) if static(middle) < stiffness else (low, middle)
    return placed(math.sqrt(low * high))
