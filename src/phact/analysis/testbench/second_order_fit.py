"""The mass-spring-damper that best matches a recorded free response (Fig. 5-6, Section 5.5.2).

The thesis's claim for its impedance controller is that it "makes the high order, non-linear
system look very nearly like a simple second order spring-mass-damper with tunable stiffness
and damping". This module puts a number on "very nearly": it fits

    x(t) = x_rest + exp(-zeta omega_n t) [X_0 cos(omega_d t) + (V_0 + zeta omega_n X_0)
           sin(omega_d t)/omega_d],   omega_d = omega_n sqrt(1 - zeta^2),

the free response of M x'' + B x' + K x = K x_rest from x(0) = x_rest + X_0, v(0) = V_0, to a
recorded position by least squares (scipy.optimize.least_squares), and reports the relative
RMS misfit. The same expression holds past critical damping, where cos and sin/omega_d
become cosh and sinh/|omega_d| (omega_d imaginary): every zeta >= 0 is fitted by one model.

A free response fixes only omega_n = sqrt(K/M) and zeta = B/(2 sqrt(K M)): scaling M, B and K
together leaves it unchanged. So one of them must be known. Give ``mass`` (the environment's
mass, which eq. 5.13 says is all that is left as the force gain grows) to get K and B, or
``stiffness`` (the commanded static stiffness K_x) to get the apparent moving mass M and B.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from phact.errors import ParameterError
from phact.validation import positive

__all__ = ["SecondOrderFit", "fit_free_response", "free_response"]

_DAMPING_GUESSES = (0.05, 0.3, 0.8, 1.5)
"""Starting damping ratios: the misfit has a local minimum per regime, so start in each."""


def free_response(
    time: np.ndarray,
    natural_frequency: float,
    damping_ratio: float,
    initial_displacement: float,
    initial_velocity: float,
    rest_position: float = 0.0,
) -> np.ndarray:
    """x(t) [m] of M x'' + B x' + K x = K x_rest from x(0) - x_rest = X_0, v(0) = V_0.

    ``time`` [s] from the release; ``natural_frequency`` omega_n [rad/s]; ``damping_ratio``
    zeta [-] (any value >= 0: under-, critically or over-damped); ``initial_displacement``
    X_0 [m] and ``initial_velocity`` V_0 [m/s]; ``rest_position`` x_rest [m].
    """
    t = np.asarray(time, float)
    decay = damping_ratio * natural_frequency
    slope = initial_velocity + decay * initial_displacement
    if damping_ratio < 1.0:
        damped = natural_frequency * math.sqrt(1.0 - damping_ratio**2)
        oscillation = initial_displacement * np.cos(damped * t) + slope * t * np.sinc(
            damped * t / np.pi
        )
        return rest_position + np.exp(-decay * t) * oscillation
    # Over-damped: cosh and sinh/mu times exp(-decay t), written with the slow root
    # exp(-(decay - mu) t) factored out so that nothing overflows; the sinh term as
    # t (1 - exp(-2 mu t))/(2 mu t) stays exact at critical damping (mu = 0).
    mu = natural_frequency * math.sqrt(damping_ratio**2 - 1.0)
    slow = np.exp(-(decay - mu) * t)
    fast_ratio = np.exp(-2.0 * mu * t)
    growth = 2.0 * mu * t
    sinh_over_mu = t * np.where(growth > 1e-12, -np.expm1(-growth) / np.where(
        growth > 1e-12, growth, 1.0), 1.0)
    return rest_position + slow * (
        initial_displacement * 0.5 * (1.0 + fast_ratio) + slope * sinh_over_mu
    )


@dataclass(frozen=True)
class SecondOrderFit:
    """The equivalent M x'' + B x' + K x = K x_rest of a free response, SI.

    ``relative_rms_error`` is the RMS of (data - fit) over the fitted window divided by the
    response's amplitude, max |x - x_rest| over the window: 0.01 means the fitted second
    order stays within about 1 % of the motion.
    """

    stiffness: float
    """K [N/m]."""
    damping: float
    """B [N s/m]."""
    mass: float
    """M [kg] (the one given, or fitted from a given stiffness)."""
    natural_frequency: float
    """omega_n = sqrt(K/M) [rad/s]."""
    damping_ratio: float
    """zeta = B/(2 sqrt(K M)) [-]."""
    rest_position: float
    """x_rest, where the motion settles [m]."""
    initial_displacement: float
    """X_0 = x(0) - x_rest of the fitted curve [m]."""
    initial_velocity: float
    """V_0 of the fitted curve [m/s]."""
    start: float
    """Time of the window's first sample, the fit's t = 0 [s]."""
    relative_rms_error: float
    """RMS misfit over the amplitude [-]."""

    def response(self, time: np.ndarray) -> np.ndarray:
        """The fitted x(t) [m] at the absolute times ``time`` [s] (zero before ``start``
        is not special: the curve is extended backwards)."""
        return free_response(
            np.asarray(time, float) - self.start, self.natural_frequency, self.damping_ratio,
            self.initial_displacement, self.initial_velocity, self.rest_position,
        )


def _check_record(time: np.ndarray, position: np.ndarray) -> None:
    if time.ndim != 1 or time.shape != position.shape:
        raise ParameterError(
            "position", position.shape,
            f"must be a 1-D array as long as time ({time.shape}), one sample per time",
        )
    if time.size < 8:
        raise ParameterError("time", time.size, "needs at least 8 samples in the fitted window")
    if not (np.all(np.isfinite(time)) and np.all(np.isfinite(position))):
        raise ParameterError("position", "NaN/inf", "time and position must be finite")
    if np.any(np.diff(time) <= 0.0):
        raise ParameterError("time", "not increasing", "must increase strictly")


def _known(mass: float | None, stiffness: float | None) -> tuple[str, float]:
    if (mass is None) == (stiffness is None):
        raise ParameterError(
            "mass/stiffness", (mass, stiffness),
            "give exactly one: a free response fixes only omega_n = sqrt(K/M) and zeta, so "
            "either the mass M [kg] (to fit K and B) or the stiffness K [N/m] (to fit M and "
            "B) must be known",
        )
    name, value = ("mass", mass) if mass is not None else ("stiffness", stiffness)
    unit = "kg" if name == "mass" else "N/m"
    positive(name, value, f"must be a positive {name} in {unit}")
    return name, value


def _frequency_guess(t: np.ndarray, x: np.ndarray) -> float:
    """omega from the mean spacing of crossings of the final value, else from the span."""
    centred = x - x[-1]
    crossings = np.nonzero(np.diff(np.signbit(centred)))[0]
    if crossings.size >= 2:
        return math.pi / float(np.mean(np.diff(t[crossings])))
    return 2.0 * math.pi / (t[-1] - t[0])


def fit_free_response(
    time: np.ndarray,
    position: np.ndarray,
    mass: float | None = None,
    stiffness: float | None = None,
    start: float | None = None,
    end: float | None = None,
) -> SecondOrderFit:
    """Fit a second-order free response to ``position`` [m] sampled at ``time`` [s].

    Exactly one of ``mass`` [kg] and ``stiffness`` [N/m] must be given (see the module
    docstring). ``start`` and ``end`` [s] bound the window (default: the whole record);
    ``start`` is the release, t = 0 of the fitted curve. Raises ParameterError for bad input.
    """
    known, value = _known(mass, stiffness)
    time, position = np.asarray(time, float), np.asarray(position, float)
    _check_record(time, position)
    lo = time[0] if start is None else start
    hi = time[-1] if end is None else end
    window = (time >= lo) & (time <= hi)
    t, x = time[window] - lo, position[window]
    _check_record(t, x)
    span = float(np.ptp(x))
    if span == 0.0:
        raise ParameterError("position", "constant", "does not move in the window: nothing to fit")
    omega = _frequency_guess(t, x)
    rest = float(x[-1])
    velocity = float((x[1] - x[0]) / (t[1] - t[0]))

    def residual(q: np.ndarray) -> np.ndarray:
        # Scaled unknowns: omega_n/omega, zeta, X_0/span, V_0/(span omega), x_rest/span.
        return (free_response(t, q[0] * omega, q[1], q[2] * span, q[3] * span * omega,
                              q[4] * span) - x) / span

    best = None
    for zeta in _DAMPING_GUESSES:
        guess = [1.0, zeta, (x[0] - rest) / span, velocity / (span * omega), rest / span]
        fit = least_squares(residual, guess, bounds=([1e-3, 0.0, -np.inf, -np.inf, -np.inf],
                                                     [1e3, 50.0, np.inf, np.inf, np.inf]))
        if best is None or fit.cost < best.cost:
            best = fit
    q = best.x
    natural_frequency, zeta = q[0] * omega, q[1]
    rest_position = q[4] * span
    amplitude = float(np.max(np.abs(x - rest_position)))
    rms = float(np.sqrt(np.mean(best.fun**2))) * span / amplitude
    if known == "mass":
        fitted_mass, fitted_stiffness = value, value * natural_frequency**2
    else:
        fitted_mass, fitted_stiffness = value / natural_frequency**2, value
    return SecondOrderFit(
        stiffness=fitted_stiffness,
        damping=2.0 * zeta * math.sqrt(fitted_stiffness * fitted_mass),
        mass=fitted_mass,
        natural_frequency=natural_frequency,
        damping_ratio=zeta,
        rest_position=rest_position,
        initial_displacement=q[2] * span,
        initial_velocity=q[3] * span * omega,
        start=lo,
        relative_rms_error=rms,
    )
