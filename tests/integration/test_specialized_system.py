"""The system specialized to the thesis's own composition: chosen for exactly that
composition, and bit for bit the one system's trajectory, alone and in a batch.

The specialized module is the one system's template with only the thesis's kinds' branches,
so every operation is the same in the same order: any difference at all, to the last bit, is
a fault (a branch of another kind taken, or the layout read otherwise).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from phact.control import PositionFeedback, PositionVelocityForceFeedback
from phact.engine import RK4, Recording
from phact.friction import LuGreFriction
from phact.loads import FreeMass
from phact.parameters.reference import reference_variables
from phact.signals import Sine, Step
from phact.simulation import InitialState, Simulation, run_batch
from phact.system import (
    compiled_system,
    is_thesis_composition,
    specialized_system,
    system_for,
    unspecialized,
)


@pytest.fixture(scope="module")
def fig3_14(thesis, payload) -> Simulation:
    """Fig. 3-14's closed loop (k_x = 1.7): stick/slip through a limit cycle about the
    command, so events are located on both systems."""
    ref = reference_variables(thesis)
    controller = PositionFeedback.from_dimensionless(
        Step(0.1 * ref.position, start=0.01), 1.7, ref.position, ref.current
    )
    return Simulation(thesis, payload, controller, InitialState.at_null(thesis))


def test_only_the_thesis_composition_is_specialized(thesis, payload, fig3_14) -> None:
    assert is_thesis_composition(fig3_14.actuator, fig3_14.load, fig3_14.controller)
    assert fig3_14.kernels is specialized_system()
    others = [
        dataclasses.replace(fig3_14, controller=dataclasses.replace(
            fig3_14.controller, signal=Sine(amplitude=0.01, frequency=2.0))),
        dataclasses.replace(fig3_14, load=FreeMass(
            mass=1.0, position=0.01, velocity=0.0, contact_stiffness=1e5)),
        dataclasses.replace(fig3_14, controller=PositionVelocityForceFeedback(
            Step(0.01), position_gain=fig3_14.controller.gain)),
        dataclasses.replace(fig3_14, actuator=dataclasses.replace(
            thesis, friction=LuGreFriction(bristle_stiffness=1e6, bristle_damping=300.0))),
    ]
    for other in others:
        assert not is_thesis_composition(other.actuator, other.load, other.controller)
        assert other.kernels is compiled_system()
    rows = np.stack([fig3_14.parameter_vector(), fig3_14.parameter_vector()])
    assert system_for(rows) is specialized_system()
    mixed = [fig3_14.parameter_vector(), others[0].parameter_vector()]
    width = max(row.size for row in mixed)
    assert system_for(np.stack([np.pad(r, (0, width - r.size)) for r in mixed])) is (
        compiled_system())


def test_the_specialized_trajectory_is_the_one_systems_bit_for_bit(fig3_14) -> None:
    solver = RK4().for_run(fig3_14.default_step(), 0.5, Recording())
    recording = Recording(interval=solver.step)  # every step kept
    arrays = (fig3_14.state_vector(), fig3_14.mode_vector(), fig3_14.parameter_vector())
    runs = [solver.integrate(kernels, *arrays, 0.5, recording)
            for kernels in (specialized_system(), compiled_system())]
    special, generic = runs
    assert np.array_equal(special.outputs, generic.outputs)
    assert np.array_equal(special.final_state, generic.final_state)
    assert np.array_equal(special.final_modes, generic.final_modes)
    # The ram stuck and slipped: the stick/slip events were located on both.
    velocity = special.outputs[:, 2]
    assert np.count_nonzero(velocity == 0.0) > 10 and np.max(np.abs(velocity)) > 1e-3


def test_a_batch_of_the_thesis_composition_is_its_single_runs_on_the_one_system(
    fig3_14,
) -> None:
    members = [
        dataclasses.replace(fig3_14, actuator=fig3_14.actuator.with_supply_pressure(
            fig3_14.actuator.supply_pressure * scale))
        for scale in (0.9, 1.0, 1.1)
    ]
    solver, recording = RK4(step=fig3_14.default_step() / 2), Recording(interval=1e-3)
    batch = run_batch(members, 0.3, solver, recording=recording)
    for member, result in zip(members, batch, strict=True):
        raw = solver.integrate(compiled_system(), member.state_vector(), member.mode_vector(),
                               member.parameter_vector(), 0.3, recording)
        assert np.array_equal(result["position"], raw.outputs[:, 1])
        assert np.array_equal(result["current"], raw.outputs[:, 6])
    assert batch[0]["position"][-1] != batch[2]["position"][-1]


def test_unspecialized_work_runs_the_thesis_composition_in_the_one_system(fig3_14) -> None:
    rows = fig3_14.parameter_vector()[None, :]
    with unspecialized():
        assert fig3_14.kernels is compiled_system()
        assert system_for(rows) is compiled_system()
    assert fig3_14.kernels is specialized_system()
    assert system_for(rows) is specialized_system()
