"""Sweeps: each run is its document as the scenario reads it; one row of figures per run."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import phact
from phact.engine import RK4
from phact.scenario import parse_scenario
from phact.simulation import summarize_batch
from phact.sweeps import sweep, sweep_plan
from phact.sweeps.build import same_runs
from phact.sweeps.output import (
    check_destination,
    figure_ranges,
    read_table,
    status_counts,
    write_table,
)

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"


def _document(name: str, duration: str = "0.2 s") -> dict:
    document = tomllib.loads((EXAMPLES / name).read_text())
    document["duration"] = duration
    return document


@pytest.fixture(scope="module")
def position_step() -> dict:
    """Fig. 3-14's closed loop (kx = 1.7, chamber pressures at their default), 0.2 s."""
    return _document("closed_loop_position_step.toml")


@pytest.mark.parametrize(
    "vary",
    [
        # the actuator: the gain written as kx and the default chamber pressures follow it
        {"supply_pressure": "uniform(90 psi, 110 psi)"},
        {"supply_pressure": "uniform(90 psi, 110 psi)", "actuator_mass": "uniform(1 lb, 2 lb)"},
        {"control.kx": "uniform(1, 2)"},
        {"control.gain": "uniform(20 mA/ft, 40 mA/ft)", "supply_pressure": "values(100 psi)"},
        {"load.mass": "uniform(0.2 slug, 0.4 slug)",
         "load.damping": "uniform(0 lbf*s/ft, 1 lbf*s/ft)"},
        {"control.command.amplitude": "uniform(0.1 in, 0.6 in)",
         "control.command.start": "uniform(0 ms, 20 ms)"},
        {"initial.pressure_left": "uniform(70 psi, 90 psi)",
         "load.position": "uniform(-1 in, 1 in)", "load.velocity": "uniform(0 m/s, 1 m/s)"},
    ],
)
def test_a_run_built_quickly_is_its_document_parsed(position_step, vary) -> None:
    plan, builder = sweep_plan(position_step, vary, 12, seed=4)
    for values in plan.values():
        quick = builder.replaced(values)
        parsed = builder.parsed(values)
        assert same_runs(quick, parsed), values
        assert quick == parsed


def _held_ram(current: str = "10 mA") -> dict:
    """Fig. 3-12's immobilized ram, its current a step at t = 0 written as a value."""
    document = _document("immobilized_force_step.toml", "0.3 s")
    document["control"] = {"kind": "open_loop", "current": current}
    return document


def test_a_signal_written_as_a_value_is_built_the_same_both_ways() -> None:
    document = _held_ram()
    plan, builder = sweep_plan(document, {"control.current": "grid(-5 mA, 5 mA, 3)"})
    for values in plan.values():
        assert same_runs(builder.replaced(values), builder.parsed(values))


def test_the_document_of_a_run_holds_its_values_with_units(position_step) -> None:
    plan, builder = sweep_plan(position_step, {"control.gain": "values(0.2 A/m)",
                                               "initial.pressure_left": "values(5e5 Pa)"})
    document = builder.document_for(plan.values()[0])
    assert document["control"]["gain"] == "0.2 A/m" and "kx" not in document["control"]
    assert document["initial"] == {"pressure_left": "500000.0 Pa"}
    assert "kx" in position_step["control"] and "initial" not in position_step  # untouched


def test_the_quick_build_is_checked_against_the_parse_first(position_step, monkeypatch) -> None:
    plan, builder = sweep_plan(position_step, {"load.mass": "uniform(1 kg, 2 kg)"}, 3)
    wrong = builder.replaced(plan.values()[1])  # another run's simulation
    monkeypatch.setattr(builder, "replaced", lambda values: wrong)
    first = builder.build(plan.values()[0])
    assert not builder.quick  # it disagreed with the parse: every run is parsed from now on
    assert same_runs(first, builder.parsed(plan.values()[0]))


def test_objects_without_a_swept_field_give_way_to_the_parse(position_step, monkeypatch):
    plan, builder = sweep_plan(position_step, {"load.mass": "uniform(1 kg, 2 kg)"}, 3)

    def refused(values):
        raise TypeError("RigidPayload.__init__() got an unexpected keyword argument")

    monkeypatch.setattr(builder, "replaced", refused)
    runs = [builder.build(values) for values in plan.values()]
    assert not builder.quick
    assert all(same_runs(run, builder.parsed(v)) for run, v in zip(runs, plan.values(),
                                                                   strict=True))


def test_a_sweep_is_a_row_per_run_with_the_figures_of_each(position_step) -> None:
    vary = {"supply_pressure": "values(90 psi, 110 psi)", "load.mass": "uniform(3 kg, 5 kg)"}
    frame = sweep(position_step, vary, n=3, seed=2)
    assert len(frame) == 6
    assert list(frame.columns[:2]) == ["supply_pressure_pa", "load_mass_kg"]
    for column in ("final_position_m", "peak_abs_position_m", "peak_sensor_force_n",
                   "settling_time_s", "status"):
        assert column in frame.columns
    assert set(frame["status"]) == {"ok"}
    assert frame["steps"].dtype == np.int64 and frame["end_stop"].dtype == bool
    # Each row is its own document parsed and summarized at the batch's step.
    plan, builder = sweep_plan(position_step, vary, 3, seed=2)
    runs = [builder.parsed(values) for values in plan.values()]
    step = min(run.default_step() for run in runs)
    solver = RK4().for_run(step, 0.2, phact.Recording(samples=1000))
    alone = summarize_batch(runs, 0.2, solver).to_dataframe()
    figures = [c for c in alone.columns]
    pd.testing.assert_frame_equal(frame[figures], alone, check_exact=True)
    assert np.array_equal(frame["supply_pressure_pa"].to_numpy(), plan.values()[:, 0])


def test_a_value_the_scenario_refuses_is_a_row_saying_why(position_step) -> None:
    frame = sweep(position_step, {"load.mass": "normal(0.5 kg, 2 kg)"}, n=40, seed=1)
    invalid = frame["load_mass_kg"] < 0
    assert invalid.any() and (~invalid).any()
    for status in frame.loc[invalid, "status"]:
        assert status.startswith("invalid: load.mass = '-")
        assert "non-negative" in status
    assert np.isnan(frame.loc[invalid, "peak_abs_position_m"]).all()
    assert (frame.loc[invalid, "steps"] == 0).all()
    assert set(frame.loc[~invalid, "status"]) <= {"ok", "end stop"}
    assert status_counts(frame)["invalid: load.mass"] == int(invalid.sum())


def test_a_value_the_parameter_set_refuses_is_that_runs_status() -> None:
    frame = sweep(_held_ram(), {"spool_time_constant": "values(8 ms, -1 s)"})
    assert frame["status"][1].startswith("invalid: actuator.spool_time_constant = '-1.0 s'")
    assert frame["status"][0] == "ok"


def test_a_run_shorter_than_its_default_step_is_one_step() -> None:
    """1 ms with a 1 s spool lag (default step 0.2 s): one step of 1 ms, not an error."""
    document = {**_held_ram(), "duration": "1 ms"}
    frame = sweep(document, {"spool_time_constant": "values(8 ms, 1 s)"})
    assert frame["status"].tolist() == ["ok", "ok"]
    assert frame["final_time_s"].tolist() == pytest.approx([1e-3, 1e-3], rel=1e-12)


def test_a_chamber_emptied_is_a_row_with_that_status(position_step) -> None:
    """Sealed chambers and a ram flung at 30 m/s: the expanding chamber's pressure is driven
    through zero (as in test_model_physics), which stops that run, not the sweep."""
    flung = {
        **position_step, "duration": "0.05 s", "step": "10 us",
        "control": {"kind": "open_loop", "current": "0 mA"},
        "initial": {"pressure_left": "2e5 Pa", "pressure_right": "2e5 Pa"},
    }
    frame = sweep(flung, {"load.velocity": "values(0 m/s, -30 m/s)"})
    assert frame["status"].tolist() == ["ok", "pressure_right fell to vacuum"]
    assert frame["steps"][1] < frame["steps"][0] == 5000


def test_settling_time_is_empty_where_a_run_never_settles(position_step) -> None:
    frame = sweep(position_step, {"control.kx": "values(0.5, 1.7)"})
    assert frame["settling_time_s"].isna().any()


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_a_table_is_written_and_read_back_the_same(position_step, tmp_path, suffix) -> None:
    frame = sweep(position_step, {"load.mass": "normal(0.5 kg, 2 kg)"}, n=12, seed=3)
    assert frame["settling_time_s"].isna().any()  # invalid rows at least
    path = write_table(frame, tmp_path / f"sweep{suffix}")
    back = read_table(path)
    pd.testing.assert_frame_equal(back, frame, check_exact=True)
    if suffix == ".csv":
        row = path.read_text().splitlines()[1 + int(np.argmax(frame["settling_time_s"].isna()))]
        assert ",," in row  # an empty field where a run never settles


def test_a_destination_must_be_csv_or_parquet(tmp_path) -> None:
    with pytest.raises(phact.ParameterError, match=r"must be a file ending in \.csv or \.parquet"):
        check_destination(tmp_path / "sweep.xlsx")


def test_the_figure_ranges_are_over_completed_runs(position_step) -> None:
    frame = sweep(position_step, {"load.mass": "normal(0.5 kg, 2 kg)"}, n=12, seed=3)
    ranges = {r.name: r for r in figure_ranges(frame)}
    done = frame[frame["status"].isin(["ok", "end stop"])]
    peak = ranges["peak_abs_position_m"]
    assert peak.count == len(done)
    assert peak.minimum == done["peak_abs_position_m"].min()
    assert peak.median == done["peak_abs_position_m"].median()
    assert math.isfinite(peak.maximum)


def test_the_public_sweep_takes_a_scenario_file(tmp_path) -> None:
    path = tmp_path / "step.toml"
    text = (EXAMPLES / "closed_loop_position_step.toml").read_text()
    path.write_text(text.replace('duration = "2 s"', 'duration = "0.1 s"'))
    frame = phact.sweep(path, ["load.mass=grid(2 kg, 4 kg, 3)"])
    assert frame["load_mass_kg"].tolist() == [2.0, 3.0, 4.0]
    assert (frame["final_time_s"] == 0.1).all()


def test_a_sweep_goes_through_any_executor_in_chunks(position_step) -> None:
    class Counting:
        def __init__(self) -> None:
            self.chunks = 0

        def map(self, function, chunks):
            for chunk in chunks:
                self.chunks += 1
                yield function(chunk)

    vary = {"load.mass": "uniform(3 kg, 5 kg)"}
    counting = Counting()
    chunked = sweep(position_step, vary, n=7, executor=counting, chunk=3)
    assert counting.chunks == 3
    pd.testing.assert_frame_equal(chunked, sweep(position_step, vary, n=7), check_exact=True)


def test_the_scenario_itself_must_be_valid(position_step) -> None:
    broken = {**position_step, "load": {"kind": "mass", "mass": "-1 kg"}}
    with pytest.raises(phact.ScenarioError, match=r"load\.mass"):
        sweep(broken, {"control.kx": "values(1)"})


def test_the_document_parse_is_the_only_meaning(position_step) -> None:
    """The scenario's parse of the base document is the base run (no sweep values)."""
    _, builder = sweep_plan(position_step, {"control.kx": "values(1.7)"})
    assert same_runs(builder.base.simulation, parse_scenario(position_step).simulation)
