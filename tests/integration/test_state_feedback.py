"""Full-state feedback with a position observer (Section 6.3.2.2): pole placement and LQR on
the linear model, and the observer-based controller run on the non-linear model."""

import dataclasses

import numpy as np
import pytest
from scipy.linalg import expm, solve_continuous_are

from phact.analysis.linear.source import linear_source
from phact.analysis.linear.state_feedback import lqr_design, observer_gain, place_design
from phact.control import ObserverStateFeedback
from phact.errors import ParameterError
from phact.loads import RigidPayload
from phact.parameters import load_linear_parameters, load_parameter_set
from phact.signals import Step
from phact.simulation import InitialState, Simulation

POLES = [-15.0, -25.0 + 25.0j, -25.0 - 25.0j, -300.0]  # rad/s


@pytest.fixture(scope="module")
def table():
    return load_linear_parameters("thesis1983_linear", "no_damper")


@pytest.mark.parametrize("spool", [True, False])
def test_place_puts_the_poles_where_asked(table, spool):
    poles = POLES if spool else POLES[:3]
    design = place_design(table, poles, spool_dynamics=spool)
    np.testing.assert_allclose(np.sort_complex(design.closed_loop_poles),
                               np.sort_complex(np.array(poles)), rtol=1e-6)
    assert design.states[:3] == ("position", "velocity", "load_pressure")


def test_lqr_gain_solves_the_riccati_equation(table):
    q, r = [1e4, 1.0, 0.0, 0.0], 1e4
    design = lqr_design(table, q, r)
    # K = R^-1 B' P with P the stabilizing solution of the algebraic Riccati equation.
    P = solve_continuous_are(design.A, design.B, np.diag(q), np.array([[r]]))
    np.testing.assert_allclose(design.gain, (design.B.T @ P / r).ravel(), rtol=1e-6)
    assert np.all(design.closed_loop_poles.real < 0.0)


def test_observer_poles_are_four_times_the_controller_s(table):
    design = place_design(table, POLES)
    L = observer_gain(design)
    C = np.array([1.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(design.A - np.outer(L, C))),
                               np.sort_complex(4.0 * np.array(POLES)), rtol=1e-6)


def test_bad_designs_are_named(table):
    with pytest.raises(ParameterError, match="poles"):
        place_design(table, [-1.0, -2.0])
    with pytest.raises(ParameterError, match="poles"):
        place_design(table, [-1.0, -2.0 + 1j, -3.0, -4.0])
    with pytest.raises(ParameterError, match="r"):
        lqr_design(table, [1.0, 1.0, 0.0, 0.0], 0.0)


def test_observer_controller_on_the_non_linear_model_settles_as_designed():
    # The thesis actuator linearized at rest (its payload 4.67 kg), the ram released 1 mm off
    # its set-point with the observer's estimate at 0. Coulomb friction is taken out: eqs.
    # 4.3-4.5 hold only its viscous part, and at 1 mm the 5.9 lbf breakaway force holds the
    # ram still under these gains. The non-linear position follows the linear plant +
    # observer loop within 2 % of the offset throughout (it does to 0.4 %).
    found = linear_source("thesis1983")
    lp = found.parameters
    design = place_design(lp, POLES)
    L = observer_gain(design)
    params = dataclasses.replace(
        load_parameter_set("thesis1983"), stiction_with_damper=0.0, slip_with_damper=0.0,
        stiction_without_damper=0.0, slip_without_damper=0.0,
    )
    offset = 1e-3
    controller = ObserverStateFeedback.from_design(Step(amplitude=0.0), design, L)
    simulation = Simulation(
        params, RigidPayload(mass=lp.payload_mass, damping=lp.payload_damping), controller,
        InitialState.at_null(params, position=offset),
    )
    result = simulation.run(0.6)
    t, x = np.asarray(result.time), np.asarray(result["position"])
    A, B, K = design.A, design.B, design.gain[None, :]
    C = np.array([[1.0, 0.0, 0.0, 0.0]])
    loop = np.block([[A, -B @ K], [L[:, None] @ C, A - B @ K - L[:, None] @ C]])
    start = np.array([offset, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    linear = np.array([(expm(loop * ti) @ start)[0] for ti in t[::20]])
    assert np.max(np.abs(x[::20] - linear)) < 0.02 * offset
    # Settled: the slowest pole, -15 rad/s, leaves e^-9 = 1e-4 of the offset by 0.6 s.
    assert abs(x[-1]) < 0.01 * offset


def test_design_place_json_gives_the_gain_and_the_asked_poles(cli_json, table):
    doc = cli_json(["design", "place", "thesis1983_linear", "--case", "no_damper",
                    "--poles", "-15, -25+25j, -25-25j, -300", "--json"])
    assert doc["states"] == ["position", "velocity", "load_pressure", "spool_position"]
    np.testing.assert_allclose(doc["gain"], place_design(table, POLES).gain, rtol=1e-9)
    poles = [complex(re, im) for re, im in doc["closed_loop_poles"]]
    np.testing.assert_allclose(np.sort_complex(poles), np.sort_complex(np.array(POLES)),
                               rtol=1e-6)


def test_design_lqr_json_without_spool_has_three_gains(cli_json, table):
    doc = cli_json(["design", "lqr", "thesis1983_linear", "--case", "no_damper", "--no-spool",
                    "--q", "1e4,1,0", "--r", "1e4", "--json"])
    expected = lqr_design(table, [1e4, 1.0, 0.0], 1e4, spool_dynamics=False).gain
    np.testing.assert_allclose(doc["gain"], expected, rtol=1e-9)
    # With Q = diag(q_x, ...) and R, the position gain of LQR is sqrt(q_x/R) = 1 A/m: the
    # position is an integrator of the loop and the Riccati equation's (1,1) balance.
    assert doc["gain"][0] == pytest.approx(1.0, rel=1e-6)


def test_design_bad_poles_name_the_option():
    from typer.testing import CliRunner

    from phact.cli import app

    result = CliRunner().invoke(app, ["design", "place", "thesis1983_linear", "--poles", "-1,x"])
    assert result.exit_code != 0 and "--poles" in result.output
