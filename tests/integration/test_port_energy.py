"""The energy check at the port (phact.analysis.testbench.port_energy) on the non-linear model
over the thesis's catch (Fig. 5-8) and hold scenarios."""

import numpy as np
import pytest

from phact.analysis.testbench.energy import mechanical_energy
from phact.analysis.testbench.port_energy import port_energy
from phact.scenario import load_scenario

# Trapezoid error and the recording's resolution: 1 mJ, 0.3 % of the 0.36 J the caught mass
# brings and 0.07 % of the 1.41 J the held spring stores.
TOLERANCE = 1e-3


def _run(path):
    scenario = load_scenario(path)
    return scenario.simulation.run(scenario.duration)


@pytest.fixture(scope="module")
def catch():
    return _run("examples/impedance_catch.toml")


@pytest.fixture(scope="module")
def hold():
    return _run("examples/impedance_hold_mass.toml")


def test_catch_is_passive_at_the_port(catch):
    balance = port_energy(catch)
    # The ram starts at its set-point and at rest: nothing stored.
    assert balance.stored_at_start == 0.0
    assert balance.passive(TOLERANCE)
    # The mass's kinetic energy (1/2)(0.53 slug)(1 ft/s)^2 = 0.359 J all goes into the port
    # before it is thrown back; the environment side (mass, contact spring and its damping)
    # loses at least what the port took in: the mass leaves slower than it came.
    stores = mechanical_energy(catch)
    environment = stores.mass_kinetic + stores.contact
    assert environment[0] == pytest.approx(0.5 * 0.53 * 14.5939 * 0.3048**2, rel=1e-4)
    put_in = -balance.taken_out
    assert np.all(environment[0] - environment >= put_in - TOLERANCE)
    assert environment[-1] < environment[0]


def test_hold_never_gives_back_more_than_its_spring_stored(hold):
    balance = port_energy(hold)
    # (1/2) K_x x_0^2 with K_x = 300 lbf/ft, x_0 = 1 in: 1.412 J.
    stiffness = 300 * 4.448222 / 0.3048
    assert balance.stored_at_start == pytest.approx(0.5 * stiffness * 0.0254**2, rel=1e-6)
    assert balance.passive(TOLERANCE)
    # The payload does take energy out as the spring releases it: a real check, not 0 <= E.
    assert np.max(balance.taken_out) > 0.1 * balance.stored_at_start
