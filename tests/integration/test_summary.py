"""Summaries: a run's figures of merit reduced inside the compiled loop, not stored and cut."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from phact.control import OpenLoop, PositionFeedback, PositionVelocityForceFeedback
from phact.engine import RK4, Recording, ScipyReference, Summary
from phact.errors import ParameterError
from phact.loads import RigidPayload
from phact.parameters.reference import reference_variables
from phact.signals import Step
from phact.simulation import InitialState, Simulation, summarize_batch


def _closed_loop(thesis, payload, kv: float = 0.0) -> Simulation:
    ref = reference_variables(thesis)
    command = Step(0.1 * ref.position, 0.01)
    controller = PositionVelocityForceFeedback.from_dimensionless(
        command, 1.7, kv, reference=ref
    ) if kv else PositionFeedback.from_dimensionless(command, 1.7, ref.position, ref.current)
    return Simulation(thesis, payload, controller, InitialState.at_null(thesis))


def test_a_summary_is_what_the_trajectory_says(thesis, payload) -> None:
    sim = _closed_loop(thesis, payload)
    solver = RK4(step=sim.default_step())
    # Record every step, so that the trajectory's extrema are the loop's own.
    full = sim.run(1.0, solver, Recording(interval=solver.step))
    found = sim.summarize(1.0, solver)
    assert found["final_position_m"] == full["position"][-1]
    assert found["final_sensor_force_n"] == full["sensor_force"][-1]
    assert found["peak_abs_position_m"] == np.max(np.abs(full["position"]))
    assert found["peak_sensor_force_n"] == np.max(np.abs(full["sensor_force"]))
    assert found["min_chamber_pressure_pa"] == min(
        full["pressure_left"].min(), full["pressure_right"].min()
    )
    assert found["peak_abs_current_a"] == np.max(np.abs(full["current"]))
    assert found["steps"] == round(1.0 / solver.step)
    assert found["status"] == "ok"
    # Fig. 3-14's stiction limit cycle (Section 3.3.5.4) never settles to 2 %.
    assert np.isnan(found["settling_time_s"])


def test_the_settling_time_is_the_last_exit_from_the_band(thesis, payload) -> None:
    """With enough velocity feedback (k_v = 2, no damper) stiction holds the ram near the
    command: the time is the last sample outside 2 % of the final displacement, to one
    sample (``Summary.samples`` over the run)."""
    sim = _closed_loop(thesis.with_overrides(damper_installed=False), payload, kv=2.0)
    summary = Summary(samples=2000)
    found = sim.summarize(2.0, summary=summary)
    run = sim.run(2.0, recording=summary.as_recording())
    x, final = run["position"], run["position"][-1]
    outside = np.nonzero(np.abs(x - final) > 0.02 * abs(final - x[0]))[0]
    expected = run.time[outside[-1] + 1]
    assert 0.0 < found["settling_time_s"] < 1.8
    assert found["settling_time_s"] == pytest.approx(expected, abs=2.0 / 2000)


def test_a_batch_of_summaries_is_each_runs_own(thesis, payload) -> None:
    base = _closed_loop(thesis, payload)
    members = [
        dataclasses.replace(base, actuator=thesis.with_supply_pressure(thesis.supply_pressure * s))
        for s in (0.9, 1.0, 1.1)
    ]
    solver = RK4(step=min(m.default_step() for m in members))
    table = summarize_batch(members, 0.5, solver, chunk=2)
    assert len(table) == 3
    for index, member in enumerate(members):
        alone = member.summarize(0.5, solver)
        assert table.statuses[index] == alone["status"]
        for name in (n for n in table.columns if n != "status"):
            assert table[name][index] == alone[name] or (
                np.isnan(table[name][index]) and np.isnan(alone[name])
            ), name


def test_a_failed_run_is_a_row_with_its_failure(thesis, payload) -> None:
    calm = Simulation(thesis, payload, OpenLoop(Step(0.0)), InitialState.at_pressure(5e5))
    flung = dataclasses.replace(
        calm, initial=InitialState(pressure_left=2e5, pressure_right=2e5, velocity=-30.0)
    )
    table = summarize_batch([calm, flung], 0.05, RK4(step=1e-5))
    assert table.statuses == ["ok", "pressure_right fell to vacuum"]
    assert table["steps"][1] < table["steps"][0] == 5000
    frame = table.to_dataframe()
    assert list(frame["status"]) == ["ok", "pressure_right fell to vacuum"]


def test_the_reference_summarizes_the_same_run(thesis, payload) -> None:
    sim = _closed_loop(thesis, RigidPayload(mass=payload.mass))
    fast = sim.summarize(0.5)
    tight = sim.summarize(0.5, ScipyReference(rtol=1e-10), Summary(samples=5000))
    stroke = 2.0 * thesis.half_stroke
    assert abs(fast["final_position_m"] - tight["final_position_m"]) < 1e-3 * stroke
    assert fast["peak_abs_position_m"] == pytest.approx(tight["peak_abs_position_m"], rel=1e-3)


@pytest.mark.parametrize(
    ("make", "field"),
    [(lambda: Summary(settling_band=0.0), "settling_band"),
     (lambda: Summary(samples=1), "samples")],
)
def test_bad_summary_settings_are_named(make, field) -> None:
    with pytest.raises(ParameterError, match=field):
        make()


def test_a_chunk_must_be_a_whole_number(thesis, payload) -> None:
    with pytest.raises(ParameterError, match="chunk"):
        summarize_batch([_closed_loop(thesis, payload)], 0.1, chunk=0)
