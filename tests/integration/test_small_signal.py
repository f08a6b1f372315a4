"""The non-linear model linearized numerically: against the thesis's linear model, and the
force loop's limit that a line sets."""

from __future__ import annotations

import numpy as np
import pytest

from phact.analysis.linear.linearize import linearize
from phact.analysis.testbench.small_signal import rest_poles, stability_limit
from phact.control import ImpedanceController, PositionVelocityForceFeedback
from phact.errors import ParameterError
from phact.lines import LumpedLine
from phact.model.linear import closed_loop
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.units import convert


def _at_rest(actuator, controller, payload):
    rest = 0.8 * actuator.supply_pressure
    return Simulation(actuator, payload, controller,
                      InitialState(pressure_left=rest, pressure_right=rest))


def test_numerical_poles_are_the_linear_models_for_the_thesis_parts(thesis, payload) -> None:
    """At rest at 0.8 P_s with friction removed, the compiled equations' Jacobian has every
    pole of eqs. 4.3-4.5 closed by eq. B.1 (the extra one, the chambers' common pressure,
    sits at the origin: a critically lapped valve at null does not feel it)."""
    controller = PositionVelocityForceFeedback(Step(0.0), position_gain=20.0,
                                               velocity_gain=0.5, force_gain=2e-4)
    simulation = _at_rest(thesis.without_friction(), controller, payload)
    numerical = rest_poles(simulation)
    linear = closed_loop(linearize(thesis.without_friction(), payload),
                         *controller.loop_gains).poles()
    for pole in linear:
        assert np.min(np.abs(numerical - pole)) < 1e-4 * abs(pole) + 1e-6
    assert np.min(np.abs(numerical)) < 1e-6


def _force_loop(actuator, payload):
    def build(gain: float) -> Simulation:
        controller = ImpedanceController(Step(0.0), convert(30.0, "lbf/ft", "N/m"), gain)
        return _at_rest(actuator, controller, payload)
    return build


def test_a_line_sets_the_force_loops_limit_near_its_quarter_wave(thesis, payload) -> None:
    """Without a line the soft impedance loop stays stable to the top of the search (both of
    the thesis's models said so); with 2 m of 4 mm line the rest state goes unstable, the
    crossing pair near the line's first resonance c/(4L) (above it: the chamber is no open
    end), and at a tenth of the supply's gauge pressure only at a far higher gain."""
    low, high = (convert(g, "mA/lbf", "A/N") for g in (1e-3, 1e3))
    assert not stability_limit(_force_loop(thesis, payload), low, high).found
    line = LumpedLine(length=2.0, diameter=4e-3, segments=8)
    lined = thesis.with_parts(line=line)
    limit = stability_limit(_force_loop(lined, payload), low, high)
    quarter = line.sound_speed(thesis.gas_constant, thesis.supply_temperature) / (4 * 2.0)
    assert limit.found
    assert 1.0 < limit.frequency / quarter < 1.3
    low_supply = lined.with_supply_pressure(convert(24.7, "psi", "Pa"))
    assert stability_limit(_force_loop(low_supply, payload), low, high).gain > 5 * limit.gain


def test_stability_limit_refuses_a_range_it_cannot_bracket(thesis, payload) -> None:
    lined = thesis.with_parts(line=LumpedLine(length=2.0, diameter=4e-3))
    with pytest.raises(ParameterError, match="lowest gain"):
        stability_limit(_force_loop(lined, payload), 1.0, 10.0)
    with pytest.raises(ParameterError, match="lowest < highest"):
        stability_limit(_force_loop(lined, payload), 1.0, 0.5)
