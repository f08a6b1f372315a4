"""Stored validation traces: every example scenario's trajectory against its stored reference.

The traces (``tests/validation/*.csv``, one per example, hence one per kind of scenario the
examples hold: open loop, position and velocity feedback, impedance control holding, catching
and tracking, an immobilized ram) were made by the tight SciPy reference (LSODA, rtol 1e-9,
events located by root finding) and carry their provenance in their comment lines; they are
regenerated only on purpose (``python tests/validation/regenerate.py``, which prints the
change of each channel). Two comparisons, each channel's error as a fraction of its range over
the trace:

* the SciPy reference today against the stored trace, within 1e-5: a change to the model's
  equations, a parameter set or the event handling moves a trajectory far more than that,
  while a new SciPy or numpy (rounding in another order) moves it by ~1e-8;
* the default solver (RK4 at its default step, sampled at the same instants) against the
  stored trace, within 1 % for every channel but the spool's, within 5 % for the spool: the
  default step keeps the global error of the ram and the chambers at a fraction of a percent
  (0.53 % at most when the traces were made, at the stick/slip instants of the position
  loops), and the spool, whose 2-3 ms lag follows every jump of the current at those
  instants, within 2.3 %; so a worse default step fails here.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parents[1]
_SPEC = importlib.util.spec_from_file_location("regenerate", TESTS / "validation" / "regenerate.py")
traces = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(traces)

EXAMPLES = sorted(traces.EXAMPLES.glob("*.toml"))
REFERENCE_TOLERANCE = 1e-5
DEFAULT_SOLVER_TOLERANCE = {"spool_position": 5e-2}
"""Of each channel's range; 1e-2 for the channels not named."""


def test_every_example_has_a_stored_trace_with_its_provenance() -> None:
    assert len(EXAMPLES) >= 8
    for example in EXAMPLES:
        path = traces.trace_path(example)
        assert path.exists(), f"no trace for {example.name}: run tests/validation/regenerate.py"
        comments = [line for line in path.read_text().splitlines() if line.startswith("#")]
        assert any("ScipyReference" in line and "rtol=1e-09" in line for line in comments)
        assert any("made by phact" in line and "git" in line for line in comments)
        stored = traces.read(path)
        assert stored["time"].size == traces.TRACE_SAMPLES + 1
        assert stored["time"][0] == 0.0


@pytest.mark.parametrize("example", EXAMPLES, ids=[e.stem for e in EXAMPLES])
def test_the_reference_solver_still_gives_the_stored_trace(example) -> None:
    stored = traces.read(traces.trace_path(example))
    changes = traces.differences(stored, traces.compute(example))
    assert max(changes.values()) < REFERENCE_TOLERANCE, changes


@pytest.mark.parametrize("example", EXAMPLES, ids=[e.stem for e in EXAMPLES])
def test_the_default_solver_follows_the_stored_trace(example) -> None:
    from phact.engine import RK4

    stored = traces.read(traces.trace_path(example))
    result = traces.compute(example, RK4())
    assert result["time"] == pytest.approx(stored["time"], rel=1e-12, abs=1e-15)
    changes = traces.differences(stored, result)
    for name, change in changes.items():
        assert change < DEFAULT_SOLVER_TOLERANCE.get(name, 1e-2), (name, changes)


def test_a_changed_model_is_caught(thesis) -> None:
    # The guard must be able to fail: 2 % more supply pressure, well inside the parameter's
    # range, moves the open-loop pulse's trajectory by far more than the reference tolerance.
    import dataclasses

    from phact.engine import Recording, ScipyReference
    from phact.scenario import load_scenario

    example = traces.EXAMPLES / "open_loop_pulse_payload.toml"
    stored = traces.read(traces.trace_path(example))
    duration, interval = traces.span(example)
    simulation = load_scenario(example).simulation
    actuator = dataclasses.replace(simulation.actuator,
                                   supply_pressure=1.02 * simulation.actuator.supply_pressure)
    changed = dataclasses.replace(simulation, actuator=actuator).run(
        duration, ScipyReference(rtol=traces.RTOL),
        Recording(interval=interval, channels=traces.CHANNELS[1:]))
    assert max(traces.differences(stored, changed).values()) > 100 * REFERENCE_TOLERANCE
