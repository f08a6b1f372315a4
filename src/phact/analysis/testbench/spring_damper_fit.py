"""The mass-spring-damper fitted to an impedance test's transient (Section 5.5.1).

A step force F on the payload from rest moves a mass-spring-damper M x'' + B x' + K x = F as

    d(t) = d_f s(t) + v_c r(t),

where s is the unit step response of omega^2 / (s^2 + 2 zeta omega s + omega^2) (omega^2 =
K/M, 2 zeta omega = B/M), r its integral (the unit ramp response: the creep v_c t that the open
loop's leakage adds), d_f the final deflection. Given omega and zeta the best d_f and v_c
follow by linear least squares, so only (log omega, log zeta) are searched
(scipy.optimize.leastsq, variable projection). The search starts where a second-order
linear recurrence fitted to the samples puts the poles (a sampled second-order response obeys
one exactly), so one start finds the minimum that several starts in each damping regime
would; the responses are compiled, since an impedance map fits thousands.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy.optimize import leastsq

__all__ = [
    "FIT_POINTS",
    "MAX_DAMPING_RATIO",
    "MAX_RATE",
    "MIN_DAMPING_RATIO",
    "MIN_RATE",
    "RESYNC",
    "SpringDamperFit",
    "fit_spring_damper",
    "pole_estimate",
    "step_and_ramp",
]

FIT_POINTS = 600
"""Samples the fit reads (the record is decimated to about this many)."""

MIN_RATE, MAX_RATE = 0.1, 1e4
"""Bounds of the fitted natural frequency sqrt(K/M), rad/s."""

MIN_DAMPING_RATIO, MAX_DAMPING_RATIO = 1e-3, 20.0
"""Bounds of the fitted damping ratio B / (2 sqrt(K M)): beyond 20 the response is a first-order
creep that no spring and damper describe (the fit error says so)."""

FALLBACK_DAMPING_RATIOS = (0.1, 0.5, 1.5)
"""Starts, one per damping regime, where the recurrence gives no poles of a spring and damper
(a record that a second-order recurrence does not fit at all)."""


RESYNC = 64
"""Samples between closed-form evaluations of the free response in :func:`step_and_ramp`; the
ones between are stepped by its exact one-sample transition, so rounding cannot accumulate
over more than this many products."""


@njit(error_model="numpy", cache=True)
def _free_parts(t, decay, damped_squared):
    """(C, S) of the free response at ``t``: e^{-zeta omega t} cos(omega_d t) and e^{-zeta omega
    t} sin(omega_d t)/omega_d (cosh and sinh/mu past critical damping, written with the slow
    root factored out so that nothing overflows)."""
    if damped_squared > 0.0:
        damped = math.sqrt(damped_squared)
        envelope = math.exp(-decay * t)
        phase = damped * t
        return (envelope * math.cos(phase),
                envelope * (t if phase == 0.0 else math.sin(phase) / damped))
    mu = math.sqrt(-damped_squared)
    slow = math.exp(-(decay - mu) * t)
    growth = 2.0 * mu * t
    return (slow * 0.5 * (1.0 + math.exp(-growth)),
            slow * (t if growth < 1e-12 else -t * math.expm1(-growth) / growth))


@njit(error_model="numpy", cache=True)
def step_and_ramp(time, omega, zeta, step, ramp):
    """Unit step response s(t) and unit ramp response r(t) of omega^2/(s^2 + 2 zeta omega s +
    omega^2) from rest, into ``step`` and ``ramp``, for any damping ratio ``zeta`` > 0.

    Each is its particular solution plus the free response that starts it at rest,
    x_free(X_0, V_0) = e^{-zeta omega t} [X_0 C + (V_0 + zeta omega X_0) S] with C and S of
    :func:`_free_parts`: s = 1 + x_free(-1, 0) and, with the lag 2 zeta/omega,
    r = t - lag + x_free(lag, -1).

    (C, S) obey d/dt (C, S) = (-zeta omega C - omega_d^2 S, C - zeta omega S), so where a
    sample follows the last by the first spacing h of ``time`` it follows by that equation's
    exact transition over h, [[C(h), -omega_d^2 S(h)], [S(h), C(h)]]: a few products a sample
    instead of an exponential and a sine, evaluated in closed form again every ``RESYNC``
    samples and at any sample after a different spacing (a record's last, shorter interval
    ends it at the test's end time).
    """
    decay = zeta * omega
    lag = 2.0 * zeta / omega
    damped_squared = omega * omega * (1.0 - zeta * zeta)
    spacing = time[1] - time[0] if time.size > 1 else 0.0
    hold_cos = hold_sin = hold_coupling = 0.0
    if spacing > 0.0:
        hold_cos, hold_sin = _free_parts(spacing, decay, damped_squared)
        hold_coupling = -damped_squared * hold_sin
    cos_part = sin_part = 0.0
    for i in range(time.size):
        t = time[i]
        stepped = (i % RESYNC != 0 and spacing > 0.0
                   and abs((t - time[i - 1]) - spacing) <= 1e-9 * spacing)
        if stepped:
            cos_part, sin_part = (hold_cos * cos_part + hold_coupling * sin_part,
                                  hold_sin * cos_part + hold_cos * sin_part)
        else:
            cos_part, sin_part = _free_parts(t, decay, damped_squared)
        step[i] = 1.0 - cos_part - decay * sin_part
        ramp[i] = t - lag + lag * cos_part + (decay * lag - 1.0) * sin_part


def pole_estimate(time: np.ndarray, deflection: np.ndarray) -> tuple[float, float] | None:
    """(omega rad/s, zeta) of the second-order recurrence d[n+1] = a_1 d[n] + a_2 d[n-1] + c
    that best fits uniformly spaced samples (its poles z = exp(s h)), or None where its poles
    are not those of a stable spring and damper."""
    if deflection.size < 8:
        return None
    spacing = float(time[1] - time[0])
    rows = np.column_stack([deflection[1:-1], deflection[:-2], np.ones(deflection.size - 2)])
    (a1, a2, _), *_ = np.linalg.lstsq(rows, deflection[2:], rcond=None)
    poles = np.roots([1.0, -a1, -a2]).astype(complex)
    if poles.size != 2 or np.any(np.abs(poles) == 0.0) or np.any(np.abs(poles) >= 1.0):
        return None
    if np.all(np.abs(poles.imag) <= 1e-12) and np.any(poles.real <= 0.0):
        return None  # a real pole at negative z is no continuous-time pole
    rates = np.log(poles) / spacing
    omega = math.sqrt(abs((rates[0] * rates[1]).real))
    if not omega > 0.0:
        return None
    zeta = -float((rates[0] + rates[1]).real) / (2.0 * omega)
    if not (math.isfinite(omega) and math.isfinite(zeta) and zeta > 0.0):
        return None
    return omega, zeta


@dataclass(frozen=True)
class SpringDamperFit:
    """The fitted M x'' + B x' + K x = K (d_f + v_c t), SI; NaN K and B where the fit is
    pinned at a bound (a first-order creep, or nothing, that no spring and damper describe)."""

    stiffness: float
    """K, N/m."""
    damping: float
    """B, N s/m."""
    final_deflection: float
    """d_f, m."""
    creep_velocity: float
    """v_c, m/s (0 without the creep term)."""
    error: float
    """RMS misfit over the peak deflection."""


@njit(error_model="numpy", cache=True)
def _coefficients(step, ramp, deflection, creep):
    """(d_f, v_c) that best fit ``deflection`` with ``step`` (and ``ramp``, with ``creep``):
    the normal equations of the linear part."""
    a11 = a12 = a22 = b1 = b2 = 0.0
    for i in range(step.size):
        a11 += step[i] * step[i]
        a12 += step[i] * ramp[i]
        a22 += ramp[i] * ramp[i]
        b1 += step[i] * deflection[i]
        b2 += ramp[i] * deflection[i]
    only_step = b1 / a11 if a11 > 0.0 else 0.0
    if not creep:
        return only_step, 0.0
    determinant = a11 * a22 - a12 * a12
    if not determinant > 1e-12 * a11 * a22:
        return only_step, 0.0
    return (b1 * a22 - b2 * a12) / determinant, (a11 * b2 - a12 * b1) / determinant


@njit(error_model="numpy", cache=True)
def _misfit(theta, time, deflection, peak, creep, low, high, step, ramp, out):
    """(data - fit)/peak into ``out`` at (log omega, log zeta) = ``theta`` (clipped to
    [``low``, ``high``]: beyond a bound the misfit is flat); returns (d_f, v_c)."""
    log_omega = min(max(theta[0], low[0]), high[0])
    log_zeta = min(max(theta[1], low[1]), high[1])
    step_and_ramp(time, math.exp(log_omega), math.exp(log_zeta), step, ramp)
    final, drift = _coefficients(step, ramp, deflection, creep)
    for i in range(time.size):
        out[i] = (final * step[i] + drift * ramp[i] - deflection[i]) / peak
    return final, drift


def fit_spring_damper(
    time: np.ndarray, deflection: np.ndarray, mass: float, force: float, creep: bool
) -> SpringDamperFit:
    """Least-squares fit of d(t) = d_f s(t) + v_c r(t) to a test's deflection record (m, at
    uniformly spaced ``time`` s from the step), for ``mass`` kg moved by ``force`` N.

    Free: K, B and d_f, and with ``creep`` the drift v_c (the open-loop air spring leaks).
    """
    every = max(1, time.size // FIT_POINTS)
    t, d = np.ascontiguousarray(time[::every]), np.ascontiguousarray(deflection[::every])
    peak = float(np.max(np.abs(d)))
    step, ramp = np.empty_like(t), np.empty_like(t)

    low = np.log([MIN_RATE, MIN_DAMPING_RATIO])
    high = np.log([MAX_RATE, MAX_DAMPING_RATIO])
    out = np.empty_like(t)

    def residual(theta: np.ndarray) -> np.ndarray:
        _misfit(theta, t, d, peak, creep, low, high, step, ramp, out)
        return out.copy()

    # MINPACK's Levenberg-Marquardt (leastsq: its differences are taken in Fortran, a
    # fraction of least_squares' cost per iteration), unbounded: the misfit is clipped.
    best, best_cost = None, math.inf
    for start in _starts(t, d, mass, force, creep):
        theta, _ = leastsq(residual, np.clip(np.log(start), low + 1e-6, high - 1e-6))
        cost = float(np.sum(residual(theta) ** 2))
        if cost < best_cost:
            best, best_cost = theta, cost
    final, drift = _misfit(best, t, d, peak, creep, low, high, step, ramp, out)
    error = float(np.sqrt(np.mean(out**2)))
    omega, zeta = np.exp(np.clip(best, low, high))
    if not (MIN_RATE * (1.0 + 1e-6) < omega < MAX_RATE * (1.0 - 1e-6)
            and MIN_DAMPING_RATIO * (1.0 + 1e-6) < zeta < MAX_DAMPING_RATIO * (1.0 - 1e-6)):
        # Pinned at a bound: say so with NaN rather than report the bound.
        omega = zeta = math.nan
    return SpringDamperFit(
        stiffness=mass * omega**2, damping=2.0 * zeta * omega * mass,
        final_deflection=final, creep_velocity=drift, error=error,
    )


def _starts(t: np.ndarray, d: np.ndarray, mass: float, force: float, creep: bool):
    """Where the search starts: the recurrence's poles, else one start per damping regime at
    the stiffness F / (settled deflection)."""
    estimate = pole_estimate(t, d)
    if estimate is not None:
        return [estimate]
    late = t >= 0.7 * t[-1]
    settled = float(np.mean(d[late])) if not creep else 0.5 * float(d[np.argmax(np.abs(d))])
    peak = float(np.max(np.abs(d)))
    stiffness = abs(force / settled) if settled != 0.0 else abs(force) / peak
    omega = float(np.clip(math.sqrt(stiffness / mass), 2 * MIN_RATE, MAX_RATE / 2))
    return [(omega, zeta) for zeta in FALLBACK_DAMPING_RATIOS]
