"""The integrators: RK4 against the SciPy reference, its order, batch equal to single runs."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from phact.control import OpenLoop, PositionFeedback
from phact.engine import RK4, Recording, ScipyReference
from phact.errors import ParameterError, PhysicalRangeError
from phact.loads import FreeMass, Immobilized
from phact.parameters.reference import reference_variables
from phact.signals import Step
from phact.simulation import InitialState, Simulation, run_batch


def _moving(frictionless, payload, velocity=0.05):
    """A smooth, friction-free case: the ram already sliding, the valve half open."""
    ref = reference_variables(frictionless)
    return Simulation(
        frictionless, payload, OpenLoop(Step(0.5 * ref.current)),
        InitialState.at_pressure(0.8 * frictionless.supply_pressure, velocity=velocity),
    )


def _max_error(result, reference, channel):
    n = min(len(result.time), len(reference.time))
    assert np.allclose(result.time[:n], reference.time[:n])
    return float(np.max(np.abs(result[channel][:n] - reference[channel][:n])))


def test_rk4_matches_scipy_reference_without_friction(frictionless, payload) -> None:
    sim = _moving(frictionless, payload)
    reference = sim.run(0.15, ScipyReference(rtol=1e-10), Recording(interval=1e-3))
    result = sim.run(0.15, RK4(step=5e-5), Recording(interval=1e-3))
    assert _max_error(result, reference, "position") < 1e-7 * frictionless.half_stroke * 2
    assert _max_error(result, reference, "pressure_left") < 1e-6 * frictionless.supply_pressure


def test_rk4_error_falls_at_fourth_order(frictionless, payload) -> None:
    sim = _moving(frictionless, payload)
    reference = sim.run(0.05, ScipyReference(rtol=1e-12), Recording(interval=1e-3))
    errors = []
    for step in (1e-3, 5e-4, 2.5e-4):
        result = sim.run(0.05, RK4(step=step), Recording(interval=1e-3))
        errors.append(_max_error(result, reference, "velocity"))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    # Fourth order: halving the step divides the error by 2^4 = 16.
    assert np.all(orders > 3.5), (errors, orders)


def test_immobilized_rk4_matches_reference(thesis) -> None:
    ref = reference_variables(thesis)
    sim = Simulation(
        thesis, Immobilized(), OpenLoop(Step(0.6 * ref.current)),
        InitialState.at_pressure(0.8 * thesis.supply_pressure, position=0.05),
    )
    reference = sim.run(0.1, ScipyReference(rtol=1e-10), Recording(interval=1e-3))
    result = sim.run(0.1, RK4(), Recording(interval=1e-3))
    assert _max_error(result, reference, "sensor_force") < 1e-4 * thesis.piston_area * (
        thesis.supply_pressure
    )


def test_rk4_with_stick_slip_stays_close_to_event_located_reference(thesis, payload) -> None:
    """With stiction, the closed loop of Fig. 3-14 limit-cycles; RK4 (events located within
    steps) follows the adaptive solver (events located by root finding) to 0.1 % of stroke."""
    ref = reference_variables(thesis)
    controller = PositionFeedback.from_dimensionless(
        Step(0.1 * ref.position, 0.01), 1.7, ref.position, ref.current
    )
    sim = Simulation(
        thesis, payload, controller, InitialState.at_pressure(0.8 * thesis.supply_pressure)
    )
    reference = sim.run(2.0, ScipyReference(rtol=1e-10), Recording(interval=1e-3))
    result = sim.run(2.0, RK4(), Recording(interval=1e-3))
    assert _max_error(result, reference, "position") < 1e-3 * 2 * thesis.half_stroke
    # It is a limit cycle, not a rest: the ram keeps jumping across the command.
    late = result.time > 1.0
    assert np.ptp(result["position"][late]) > 0.01 * ref.position


def test_a_ram_released_at_rest_slides_from_the_first_instant() -> None:
    """Fig. 5-6's release: the held payload is let go under a 25 lbf spring force, well above
    breakaway, so the ram slides from t = 0 (the reference's modes are set at the start). A
    stick held over the whole first step would lag the reference by one step, 5e-5 m at
    0.014 s; with the modes set the two agree to RK4's own error (< 2e-6 m, 0.004 % of the
    stroke) and report the same release force, -M a = -87.9 N."""
    from phact.scenario import load_scenario

    example = Path(__file__).resolve().parents[2] / "examples" / "impedance_hold_mass.toml"
    sim = load_scenario(example).simulation
    recording = Recording(interval=sim.default_step() * 6)
    reference = sim.run(0.1, ScipyReference(rtol=1e-10), recording)
    result = sim.run(0.1, RK4(), recording)
    assert _max_error(result, reference, "position") < 2e-6
    assert result["sensor_force"][0] == pytest.approx(reference["sensor_force"][0], rel=1e-9)
    assert reference["sensor_force"][0] == pytest.approx(-87.9, abs=0.05)


def test_batch_runs_equal_single_runs(thesis, payload) -> None:
    base = _moving(thesis, payload, velocity=0.0)
    sims = [
        dataclasses.replace(
            base, actuator=thesis.with_overrides(supply_pressure=thesis.supply_pressure * s)
        )
        for s in (0.9, 1.0, 1.1)
    ]
    solver, recording = RK4(step=2e-4), Recording(interval=1e-3)
    batch = run_batch(sims, 0.2, solver, recording=recording)
    for sim, result in zip(sims, batch, strict=True):
        single = sim.run(0.2, solver, recording)
        assert np.array_equal(single["position"], result["position"])
    assert batch[0]["position"][-1] != batch[2]["position"][-1]


def test_batch_keeps_a_failed_member_when_asked(thesis, payload) -> None:
    calm = Simulation(
        thesis, payload, OpenLoop(Step(0.0)), InitialState.at_pressure(5e5)
    )
    flung = dataclasses.replace(
        calm, initial=InitialState(pressure_left=2e5, pressure_right=2e5, velocity=-30.0)
    )
    solver = RK4(step=1e-5)
    results = run_batch([calm, flung], 0.05, solver, errors="keep")
    assert isinstance(results[1], PhysicalRangeError)
    assert "pressure_right" in str(results[1])
    assert np.all(results[0]["velocity"] == 0.0)
    with pytest.raises(PhysicalRangeError):
        run_batch([calm, flung], 0.05, solver)


def test_a_batch_of_mixed_compositions_equals_its_single_runs(thesis, payload) -> None:
    """One compiled system runs every composition, so one batch may mix them: a held ram, a
    sliding one and a closed loop with a free mass, each bit for bit its own single run."""
    ref = reference_variables(thesis)
    moving = _moving(thesis, payload)
    held = Simulation(
        thesis, Immobilized(), OpenLoop(Step(0.6 * ref.current)), InitialState.at_pressure(5e5)
    )
    caught = Simulation(
        thesis, FreeMass(mass=2.0, position=0.002, velocity=-0.3, contact_stiffness=1e6),
        PositionFeedback.from_dimensionless(Step(0.0), 1.0, ref.position, ref.current),
        InitialState.at_null(thesis),
    )
    solver, recording = RK4(step=2e-5), Recording(interval=1e-3)
    batch = run_batch([moving, held, caught], 0.05, solver, recording=recording)
    for sim, result in zip((moving, held, caught), batch, strict=True):
        single = sim.run(0.05, solver, recording)
        assert single.channels.keys() == result.channels.keys()
        for name, values in single.channels.items():
            assert np.array_equal(values, result[name]), name
    assert batch[2]["mass_velocity"][-1] != -0.3  # the mass was caught and pushed back


@pytest.mark.parametrize(
    ("make", "field"),
    [(lambda: RK4(step=-1e-5), "step"), (lambda: RK4(step=float("nan")), "step"),
     (lambda: Recording(interval=0.0), "record_interval"),
     (lambda: Recording(samples=1), "samples")],
)
def test_bad_solver_and_recording_settings_are_named(make, field) -> None:
    with pytest.raises(ParameterError, match=field):
        make()


def test_a_run_shorter_than_the_default_step_is_one_step(thesis) -> None:
    """0.1 ms on the immobilized ram (default step 0.8 ms): one step of 0.1 ms, not an error
    about a step the user never chose."""
    sim = Simulation(
        thesis, Immobilized(), OpenLoop(Step(0.0)), InitialState.at_pressure(5e5)
    )
    assert sim.default_step() > 1e-4
    result = sim.run(1e-4)
    assert result.time[-1] == pytest.approx(1e-4, rel=1e-12)


def test_a_run_ends_at_its_duration_whatever_its_record_interval(thesis, payload) -> None:
    """70 steps of 0.1 ms recorded every 0.3 ms (3 steps): 23 samples after the first end at
    6.9 ms, so the last step (7 ms) is kept too (issue 23: `duration = "1 s"` ended at
    0.9996 s). What was recorded before is untouched: the run recorded every step has the
    same samples there, bit for bit, and the same end."""
    sim = _moving(thesis, payload)
    solver = RK4(step=1e-4)
    every_third = sim.run(7e-3, solver, Recording(interval=3e-4))
    every_step = sim.run(7e-3, solver, Recording(interval=1e-4))
    time = np.asarray(every_third.time)
    assert time[-1] == pytest.approx(7e-3, rel=1e-12)
    assert len(time) == 1 + 23 + 1
    np.testing.assert_array_equal(time[:-1], np.asarray(every_step.time)[::3])
    for channel in ("position", "velocity", "pressure_left", "sensor_force"):
        np.testing.assert_array_equal(np.asarray(every_third[channel])[:-1],
                                      np.asarray(every_step[channel])[::3])
        assert every_third[channel][-1] == every_step[channel][-1]
    # A record interval that divides the run gains no row: 7 ms every 0.7 ms, 11 samples.
    assert len(sim.run(7e-3, solver, Recording(interval=7e-4)).time) == 11


def test_bad_duration_and_step_are_named(thesis) -> None:
    sim = Simulation(
        thesis, Immobilized(), OpenLoop(Step(0.0)), InitialState.at_pressure(5e5)
    )
    with pytest.raises(ParameterError, match="duration"):
        sim.run(-1.0)
    with pytest.raises(ParameterError, match="step"):
        sim.run(1e-3, RK4(step=1e-2))


@pytest.mark.parametrize(
    ("initial", "field"),
    [
        ({"pressure_left": -1.0, "pressure_right": 5e5}, "initial.pressure_left"),
        ({"pressure_left": 5e5, "pressure_right": float("nan")}, "initial.pressure_right"),
        ({"pressure_left": 5e5, "pressure_right": 5e5, "position": 1.0}, "initial.position"),
        ({"pressure_left": 5e5, "pressure_right": 5e5, "spool_position": 1.0},
         "initial.spool_position"),
    ],
)
def test_impossible_initial_states_are_named(thesis, payload, initial, field) -> None:
    with pytest.raises(ParameterError, match=field):
        Simulation(thesis, payload, OpenLoop(Step(0.0)), InitialState(**initial))


def test_negative_position_gain_is_refused() -> None:
    with pytest.raises(ParameterError, match=r"control\.gain"):
        PositionFeedback(Step(0.01), gain=-0.1)


def test_a_simulation_builds_its_arrays_once_and_hands_out_copies(thesis, payload) -> None:
    sim = _moving(thesis, payload)
    first = sim.parameter_vector()
    first[:] = np.nan  # a caller's change to its copy reaches nothing else
    assert np.all(np.isfinite(sim.parameter_vector()))
    states = sim.state_vector()
    states[:] = np.nan
    assert np.all(np.isfinite(sim.state_vector()))
    assert sim.output_names() is sim.output_names()  # built once: the same tuple
    assert sim.default_step() == sim._default_step()
    # A replaced field is a new simulation with arrays of its own.
    other = dataclasses.replace(sim, actuator=thesis.with_supply_pressure(
        1.1 * thesis.supply_pressure))
    assert not np.array_equal(other.parameter_vector(), sim.parameter_vector())
