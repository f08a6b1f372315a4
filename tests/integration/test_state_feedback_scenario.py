"""Full-state feedback from a scenario file: ``observer_state_feedback`` and
``state_feedback_impedance`` designed on the scenario's linear model as the file is read.

The scenario must build the very controller Python builds from the same design (the same
packed gains, so the same run to the last bit), the design must be the one ``phact design
place`` and chapter 6's item 1 make, and every bad input is refused naming its key.
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from phact.analysis.linear.linearize import linearize
from phact.analysis.linear.state_feedback import impedance_design, observer_gain, place_design
from phact.control import ObserverStateFeedback, StateFeedbackImpedance
from phact.errors import ScenarioError
from phact.experiments.chapter6.state_feedback import StateFeedbackLoop
from phact.loads import RigidPayload
from phact.parameters import Payload, load_parameter_set, load_payload
from phact.scenario import load_scenario, parse_scenario
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.units import convert

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "state_feedback_push.toml"
POLES = ["-30+30j", "-30-30j", -120.0, -900.0]
"""A pair at 42 rad/s (zeta 0.7), the load pressure and spool beyond it: rad/s."""


@pytest.fixture(scope="module")
def design_model():
    """thesis1983 with its [payload] (0.32 slug, b_L = 0), linearized at rest."""
    payload = load_payload("thesis1983")
    return linearize(load_parameter_set("thesis1983"), Payload(payload.mass, payload.damping))


def _document(control: dict, parameters: str = "thesis1983") -> dict:
    return {"duration": "0.2 s", "actuator": {"parameters": parameters},
            "load": {"kind": "mass", "mass": "thesis", "external_force": "10 lbf"},
            "control": control}


def test_the_example_runs_the_controller_python_builds(design_model):
    scenario = load_scenario(EXAMPLE)
    stiffness = convert(300.0, "lbf/ft", "N/m")
    damping = convert(5.0, "lbf*s/ft", "N*s/m")
    built = StateFeedbackImpedance.designed(Step(0.0), design_model, stiffness, damping)
    assert type(scenario.simulation.controller) is ObserverStateFeedback
    assert np.array_equal(scenario.simulation.controller.parameters(), built.parameters())
    # The design is chapter 6's item 1 (StateFeedbackLoop on the set's own linearization).
    loop_design, loop_observer = StateFeedbackLoop().design(
        load_parameter_set("thesis1983"), stiffness, damping)
    assert np.allclose(built.gain, loop_design.gain, rtol=1e-12, atol=0.0)
    assert np.allclose(built.observer_gain, loop_observer, rtol=1e-12, atol=0.0)

    actuator = load_parameter_set("thesis1983")
    python = Simulation(actuator, RigidPayload(mass=design_model.payload_mass,
                                               external_force=convert(10.0, "lbf", "N")),
                        built, InitialState.at_null(actuator))
    ours, theirs = scenario.simulation.run(0.3), python.run(0.3)
    for channel in ("position", "velocity", "pressure_left", "current"):
        assert np.array_equal(np.asarray(ours[channel]), np.asarray(theirs[channel])), channel
    # The 10 lbf push moves the ram along +x about the 0.4 in the rendered spring holds; a
    # damped spring stepped by a force never swings past twice its static deflection.
    position = np.asarray(ours["position"])
    assert np.all(position > -1e-6) and np.max(position) < 2.0 * convert(0.4, "in", "m")
    assert np.max(position) > convert(0.2, "in", "m")


def test_the_impedance_design_renders_its_static_stiffness(design_model):
    """The bisection stops within 1 % of K_t (14 halvings of a factor-1000 bracket in w):
    the static port stiffness of the design model with the observer in the loop."""
    from phact.model.linear import open_loop

    stiffness = convert(300.0, "lbf/ft", "N/m")
    design, observer = impedance_design(design_model, stiffness, 0.0)
    plant = open_loop(design_model, spool_dynamics=True, with_position=True)
    A, B, n = plant.A, plant.B, plant.A.shape[0]
    C = np.eye(n)[0]
    closed = np.block([[A, -np.outer(B[:, 0], design.gain)],
                       [np.outer(observer, C),
                        A - np.outer(B[:, 0], design.gain) - np.outer(observer, C)]])
    deflection = -np.linalg.solve(closed, np.concatenate([B[:, 1], np.zeros(n)]))[0]
    assert 1.0 / deflection == pytest.approx(stiffness, rel=0.01)
    assert np.max(design.closed_loop_poles.real) < 0.0


def test_poles_or_gain_give_phact_design_place(design_model):
    control = {"kind": "observer_state_feedback", "command": "0 in", "poles": POLES}
    placed = parse_scenario(_document(control)).simulation.controller
    expected = place_design(design_model, [complex(p) for p in POLES])
    assert np.allclose(placed.gain, expected.gain, rtol=1e-9, atol=0.0)
    # Observer default: the closed loop's poles, 4 times farther out.
    assert np.allclose(placed.observer_gain, observer_gain(expected), rtol=1e-9, atol=0.0)
    by_gain = dict(control, gain=list(expected.gain))
    del by_gain["poles"]
    again = parse_scenario(_document(by_gain)).simulation.controller
    assert np.allclose(again.parameters(), placed.parameters(), rtol=1e-9, atol=0.0)
    eig = np.sort_complex(np.linalg.eigvals(
        np.reshape(again.state_matrix, (4, 4))
        - np.outer(again.input_vector, again.gain)))
    assert np.allclose(eig, np.sort_complex([complex(p) for p in POLES]), rtol=1e-6)


@pytest.mark.parametrize(("change", "field", "words"), [
    ({"poles": ["-30+30j", "-30-30j", 5.0, -900.0]}, "control.poles", "negative real part"),
    ({"poles": POLES[:3]}, "control.poles", "list of 4 numbers"),
    ({"poles": None, "gain": [1.0, 2.0, 3.0]}, "control.gain", "list of 4 numbers"),
    ({"poles": None, "gain": [-1e3, 0.0, 0.0, 0.0]}, "control.gain", "unstable"),
    ({"gain": [1.0, 2.0, 3.0, 4.0]}, "control.poles", "exactly one"),
    ({"observer_poles": [-1.0, -2.0, 0.0, -4.0]}, "control.observer_poles", "negative"),
    ({"poles": ["-30+30j", "-30-30j", "fast", -900.0]}, "control.poles", "'fast'"),
    ({"poles": ["-30+30j", -30.0, -120.0, -900.0]}, "control.poles", "conjugate"),
])
def test_bad_state_feedback_input_is_refused_by_name(change, field, words):
    control = {"kind": "observer_state_feedback", "command": "0 in", "poles": POLES}
    control.update(change)
    control = {k: v for k, v in control.items() if v is not None}
    with pytest.raises(ScenarioError) as error:
        parse_scenario(_document(control))
    assert error.value.field == field and words in str(error.value)


def test_bad_impedance_targets_and_sets_are_refused_by_name():
    control = {"kind": "state_feedback_impedance", "command": "0 in",
               "stiffness": "-300 lbf/ft"}
    with pytest.raises(ScenarioError) as error:
        parse_scenario(_document(control))
    assert error.value.field == "control.stiffness"
    # The rig set's lines and two-stage valve are not the linear model's: refused at the kind.
    rig = dict(control, stiffness="300 lbf/ft")
    with pytest.raises(ScenarioError) as error:
        parse_scenario(_document(copy.deepcopy(rig), parameters="thesis1983_rig"))
    assert error.value.field == "control.kind" and "linear model" in str(error.value)
    locked = _document(dict(rig))
    locked["load"] = {"kind": "immobilized"}
    with pytest.raises(ScenarioError) as error:
        parse_scenario(locked)
    assert error.value.field == "control.kind" and "payload mass" in str(error.value)


def test_a_sweep_designs_the_law_again_for_every_run(design_model):
    """Swept over its target stiffness (or the actuator), the law must be placed again per
    run: the quick path of a sweep (fields replaced on the base run's objects) would keep
    the base run's gains."""
    from phact.sweeps.runs import sweep_plan

    plan, builder = sweep_plan(EXAMPLE, ["control.stiffness=values(300 lbf/ft, 900 lbf/ft)"])
    assert not builder.quick
    for row, target in zip(plan.values(), (300.0, 900.0), strict=True):
        run = builder.build(row)
        expected = StateFeedbackImpedance.designed(
            Step(0.0), design_model, convert(target, "lbf/ft", "N/m"),
            convert(5.0, "lbf*s/ft", "N*s/m"))
        assert np.array_equal(run.controller.parameters(), expected.parameters())
