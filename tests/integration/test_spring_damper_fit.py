"""The impedance test's mass-spring-damper fit: its responses, its start, what it recovers."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from phact.analysis.testbench.spring_damper_fit import (
    fit_spring_damper,
    pole_estimate,
    step_and_ramp,
)

TIME = np.linspace(0.0, 3.0, 3001)


def _scipy_responses(omega: float, zeta: float) -> tuple[np.ndarray, np.ndarray]:
    """Step and ramp responses of omega^2/(s^2 + 2 zeta omega s + omega^2) by scipy.signal."""
    system = signal.lti([omega**2], [1.0, 2.0 * zeta * omega, omega**2])
    _, step, _ = signal.lsim(system, np.ones_like(TIME), TIME)
    _, ramp, _ = signal.lsim(system, TIME, TIME)
    return step, ramp


@pytest.mark.parametrize("zeta", [0.01, 0.3, 0.999999, 1.0, 1.000001, 3.0, 19.0])
def test_step_and_ramp_are_the_second_order_responses(zeta):
    """Under-, critically and over-damped: the closed forms agree with scipy.signal's
    simulation of the transfer function to its own accuracy."""
    omega = 28.5
    step, ramp = np.empty_like(TIME), np.empty_like(TIME)
    step_and_ramp(TIME, omega, zeta, step, ramp)
    expected_step, expected_ramp = _scipy_responses(omega, zeta)
    np.testing.assert_allclose(step, expected_step, atol=1e-7)
    np.testing.assert_allclose(ramp, expected_ramp, atol=1e-7 * TIME[-1])


def test_the_recurrence_gives_the_poles_of_a_sampled_response():
    """A sampled step response of a second-order system obeys a second-order recurrence
    exactly, so its poles come back to rounding."""
    omega, zeta = 28.5, 0.12
    step, ramp = np.empty_like(TIME), np.empty_like(TIME)
    step_and_ramp(TIME, omega, zeta, step, ramp)
    found_omega, found_zeta = pole_estimate(TIME[::5], 0.004 * step[::5])
    assert found_omega == pytest.approx(omega, rel=1e-6)
    assert found_zeta == pytest.approx(zeta, rel=1e-5)


def test_fit_recovers_an_exact_mass_spring_damper():
    """x = (F/K) s(t) of M x'' + B x' + K x = F, simulated by scipy.signal: K and B to 1e-5."""
    mass, stiffness, damping, force = 5.4, 4378.0, 60.0, 90.0
    omega = math.sqrt(stiffness / mass)
    step, _ = _scipy_responses(omega, damping / (2.0 * omega * mass))
    fit = fit_spring_damper(TIME, force / stiffness * step, mass, force, creep=False)
    assert fit.stiffness == pytest.approx(stiffness, rel=1e-5)
    assert fit.damping == pytest.approx(damping, rel=1e-5)
    assert fit.final_deflection == pytest.approx(force / stiffness, rel=1e-6)
    assert fit.error < 1e-6


def test_fit_separates_the_creep_of_a_leaking_air_spring():
    """The open loop's response: a spring's step plus a leakage drift v_c t (ramp response);
    the fit returns K, B and v_c."""
    mass, stiffness, damping, force, drift = 5.4, 7300.0, 180.0, 30.0, 2e-4
    omega = math.sqrt(stiffness / mass)
    step, ramp = _scipy_responses(omega, damping / (2.0 * omega * mass))
    record = force / stiffness * step + drift * ramp
    fit = fit_spring_damper(TIME, record, mass, force, creep=True)
    assert fit.stiffness == pytest.approx(stiffness, rel=1e-5)
    assert fit.damping == pytest.approx(damping, rel=1e-5)
    assert fit.creep_velocity == pytest.approx(drift, rel=1e-5)


def test_a_first_order_creep_is_no_spring_and_damper():
    """A pure exponential creep (one real pole) drives the damping ratio to its bound: K and
    B are NaN, not the bound's numbers."""
    record = 0.003 * (1.0 - np.exp(-TIME / 40.0))
    fit = fit_spring_damper(TIME, record, 5.4, 30.0, creep=False)
    assert math.isnan(fit.stiffness) and math.isnan(fit.damping)


@pytest.mark.parametrize("omega", [0.1, 28.5, 1e4])
@pytest.mark.parametrize("zeta", [1e-3, 0.5, 1.0, 2.0, 20.0])
@pytest.mark.parametrize("last_interval", [1.0, 0.5])
def test_stepped_responses_equal_the_closed_forms(omega, zeta, last_interval):
    """On uniform samples the free response is stepped by its exact one-sample transition;
    the result is the closed form (each instant evaluated alone) to rounding: 1e-9 of a unit
    step, and of the ramp's size, over 600 samples at the extremes of the fit's bounds. A
    record whose last interval is shorter (a test's end time off the recording grid, as the
    impedance map's records are) is stepped too, its last sample evaluated alone."""
    time = np.arange(600) * (2.0 / 600)
    time[-1] = time[-2] + last_interval * (2.0 / 600)
    step, ramp = np.empty_like(time), np.empty_like(time)
    step_and_ramp(time, omega, zeta, step, ramp)
    alone_step, alone_ramp = np.empty(1), np.empty(1)
    for i, instant in enumerate(time):
        step_and_ramp(np.array([instant]), omega, zeta, alone_step, alone_ramp)
        assert step[i] == pytest.approx(alone_step[0], abs=1e-9)
        assert ramp[i] == pytest.approx(alone_ramp[0], abs=1e-9 * max(1.0, time[-1]))
