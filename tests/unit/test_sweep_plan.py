"""A sweep's plan: the SPEC grammar with units, what a NAME sets, grids, draws and seeds."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from phact.errors import MissingDependencyError, ParameterError
from phact.extras import require
from phact.sweeps.plan import plan_sweep, vary_items
from phact.sweeps.spec import parse_spec
from phact.sweeps.targets import resolve_target
from phact.units import LENGTH, PRESSURE, RATIO, convert

ROOT = Path(__file__).resolve().parents[2]
POSITION_STEP = ROOT / "examples" / "closed_loop_position_step.toml"


@pytest.fixture(scope="module")
def document() -> dict:
    """The closed-loop position step of Fig. 3-14 (kx = 1.7, a thesis payload)."""
    return tomllib.loads(POSITION_STEP.read_text())


# ----- the SPEC grammar ----------------------------------------------------------------------


def test_each_law_reads_its_arguments_into_si() -> None:
    psi = convert(1.0, "psi", "Pa")
    uniform = parse_spec("uniform(90 psi, 110 psi)", PRESSURE, "f")
    assert uniform.random and uniform.arguments == pytest.approx((90 * psi, 110 * psi))
    normal = parse_spec(" normal( 100 psi , 5 psi ) ", PRESSURE, "f")
    assert normal.law == "normal" and normal.arguments[1] == pytest.approx(5 * psi)
    grid = parse_spec("grid(1 in, 3 in, 3)", LENGTH, "f")
    assert not grid.random
    assert grid.points() == pytest.approx([0.0254, 0.0508, 0.0762])
    assert parse_spec("values(25 mm, 1 in)", LENGTH, "f").points() == pytest.approx(
        [0.025, 0.0254]
    )
    assert parse_spec("values(1.3)", RATIO, "f").points() == pytest.approx([1.3])


def test_a_grid_keeps_its_ends_exactly() -> None:
    points = parse_spec("grid(0.1 m, 0.3 m, 7)", LENGTH, "f").points()
    assert points[0] == 0.1 and points[-1] == 0.3 and points.size == 7


def test_a_loggrid_spaces_its_points_by_ratio() -> None:
    """loggrid(1 psi, 100 psi, 5): ratios of sqrt(10), ends exact (in SI)."""
    points = parse_spec("loggrid(1 psi, 100 psi, 5)", PRESSURE, "f").points()
    psi = convert(1.0, "psi", "Pa")
    assert points[0] == pytest.approx(psi) and points[-1] == pytest.approx(100 * psi)
    assert np.diff(np.log10(points)) == pytest.approx([0.5] * 4)


@pytest.mark.parametrize(
    ("spec", "words"),
    [
        ("uniform(90, 110 psi)", "argument 1 of uniform(...): has no unit"),
        ("uniform(90 psi, 110 in)", "argument 2 of uniform(...): has dimension"),
        ("uniform(90 psi, 90 psi)", "needs low < high"),
        ("uniform(90 psi)", "uniform takes 2 arguments"),
        ("normal(100 psi, 0 psi)", "sd of normal(mean, sd) must be > 0"),
        ("grid(1 psi, 2 psi, 1)", "whole number >= 2"),
        ("grid(1 psi, 2 psi, 2.5)", "whole number >= 2"),
        ("grid(1 psi, 2 psi)", "grid takes 3 arguments"),
        ("values()", "values takes at least one value"),
        ("unifrom(1 psi, 2 psi)", "did you mean 'uniform'?"),
        ("100 psi", "must be one of uniform | normal | grid | loggrid | values"),
        ("loggrid(0 psi, 2 psi, 5)", "both ends of a loggrid must be > 0"),
        ("loggrid(1 psi, 2 psi)", "loggrid takes 3 arguments"),
        ("uniform(90 psi, 110 wibbles)", "unknown unit"),
    ],
)
def test_a_wrong_spec_says_what_is_wrong_and_how_to_write_it(spec: str, words: str) -> None:
    with pytest.raises(ParameterError, match=r"^vary\[supply_pressure\]") as caught:
        parse_spec(spec, PRESSURE, "vary[supply_pressure]")
    assert words in caught.value.allowed


def test_a_bare_number_is_enough_where_the_key_is_dimensionless() -> None:
    assert parse_spec("uniform(1, 2)", RATIO, "f").arguments == (1.0, 2.0)


# ----- what a NAME sets ----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "key", "column"),
    [
        ("supply_pressure", "actuator.supply_pressure", "supply_pressure_pa"),
        ("actuator.piston_area", "actuator.piston_area", "actuator_piston_area_m2"),
        ("load.mass", "load.mass", "load_mass_kg"),
        ("control.gain", "control.gain", "control_gain_a_per_m"),
        ("control.kx", "control.kx", "control_kx"),
        ("control.command.amplitude", "control.command.amplitude",
         "control_command_amplitude_m"),
        ("control.command.start", "control.command.start", "control_command_start_s"),
        ("initial.pressure_left", "initial.pressure_left", "initial_pressure_left_pa"),
        ("load.position", "load.position", "load_position_m"),
    ],
)
def test_a_name_is_a_parameter_or_a_scenario_key(document, name, key, column) -> None:
    target = resolve_target(name, document)
    assert target.key == key
    assert target.column == column


def test_a_gain_and_its_dimensionless_form_replace_each_other(document) -> None:
    assert resolve_target("control.gain", document).replaces == "kx"
    kx = resolve_target("control.kx", document)
    assert kx.replaces == "gain" and kx.ratio is not None


@pytest.mark.parametrize(
    ("name", "words"),
    [
        ("supply_presure", "did you mean 'supply_pressure'?"),
        ("load.mas", "is not a key of [load] with kind = 'mass'; did you mean 'mass'?"),
        ("control.command.amplitud", "did you mean 'amplitude'?"),
        ("control.command", "is a signal table: sweep one of its keys"),
        ("duration", "one for the whole sweep"),
        ("damper_installed", "a boolean: only numbers are swept"),
        ("initial.position", "the ram's position and velocity are load.position"),
        ("load", "names the table [load]"),
        ("motor.mass", "is not a table of a scenario"),
        ("control.gain.amplitude", "is a value, not a table"),
    ],
)
def test_an_unknown_or_unsweepable_name_is_refused(document, name: str, words: str) -> None:
    with pytest.raises(ParameterError, match=r"^vary\[") as caught:
        resolve_target(name, document)
    assert words in caught.value.allowed


def test_a_signal_written_as_a_value_is_swept_as_a_whole(document) -> None:
    open_loop = {**document, "control": {"kind": "open_loop", "current": "10 mA"}}
    target = resolve_target("control.current", open_loop)
    assert target.unit == "A" and target.part == ("controller", "signal")
    with pytest.raises(ParameterError, match="written as a step value"):
        resolve_target("control.current.amplitude", open_loop)


def test_a_value_reads_back_to_the_same_float(document) -> None:
    from phact.units import parse_quantity

    target = resolve_target("supply_pressure", document)
    rng = np.random.default_rng(3)
    for value in rng.uniform(1e5, 1e7, 200):
        assert parse_quantity(target.written(value), "[pressure]", "x") == value


# ----- the plan: grids, draws, seeds ---------------------------------------------------------


def test_grids_combine_as_a_product_the_first_slowest(document) -> None:
    plan = plan_sweep(document, {"load.mass": "values(1 kg, 2 kg)",
                                 "control.gain": "grid(0.1 A/m, 0.3 A/m, 3)"})
    assert len(plan) == 6 and plan.draws == 1
    np.testing.assert_allclose(
        plan.values(), [[1, 0.1], [1, 0.2], [1, 0.3], [2, 0.1], [2, 0.2], [2, 0.3]]
    )


def test_draws_are_reproducible_from_the_seed(document) -> None:
    vary = {"supply_pressure": "uniform(90 psi, 110 psi)", "load.mass": "normal(3 kg, 1 kg)"}
    once = plan_sweep(document, vary, 50, seed=7).values()
    again = plan_sweep(document, vary, 50, seed=7).values()
    other = plan_sweep(document, vary, 50, seed=8).values()
    assert np.array_equal(once, again)
    assert not np.array_equal(once, other)
    # Column by column from one Generator: the first variable's draws are its own.
    alone = plan_sweep(document, {"supply_pressure": vary["supply_pressure"]}, 50, 7).values()
    assert np.array_equal(alone[:, 0], once[:, 0])
    low, high = convert(90.0, "psi", "Pa"), convert(110.0, "psi", "Pa")
    assert np.all((once[:, 0] >= low) & (once[:, 0] < high))
    assert abs(np.mean(once[:, 1]) - 3.0) < 0.5


def test_the_same_draws_run_at_every_grid_point(document) -> None:
    plan = plan_sweep(document, {"load.mass": "uniform(1 kg, 2 kg)",
                                 "control.gain": "values(0.1 A/m, 0.2 A/m)"}, 4, seed=1)
    rows = plan.values()
    assert len(plan) == 8
    assert rows[:4, 1].tolist() == [0.1] * 4 and rows[4:, 1].tolist() == [0.2] * 4
    assert np.array_equal(rows[:4, 0], rows[4:, 0])


@pytest.mark.parametrize(
    ("vary", "n", "field", "words"),
    [
        ({"load.mass": "uniform(1 kg, 2 kg)"}, None, "n", "give the number of random draws"),
        ({"load.mass": "uniform(1 kg, 2 kg)"}, 0, "n", "whole number >= 1"),
        ({"load.mass": "values(1 kg)"}, 10, "n", "counts random draws"),
        ({"supply_pressure": "values(90 psi)", "actuator.supply_pressure": "values(1 bar)"},
         None, "vary[actuator.supply_pressure]", "as supply_pressure does"),
        ({"control.gain": "values(1 A/m)", "control.kx": "values(1)"}, None,
         "vary[control.kx]", "as control.gain does"),
        ({}, None, "vary", "give at least one NAME=SPEC"),
    ],
)
def test_a_plan_that_cannot_run_is_refused(document, vary, n, field, words) -> None:
    with pytest.raises(ParameterError) as caught:
        plan_sweep(document, vary, n)
    assert caught.value.field == field
    assert words in caught.value.allowed


def test_vary_is_a_mapping_or_name_equals_spec_strings() -> None:
    assert vary_items(["load.mass=uniform(1 kg, 2 kg)", " a = b "]) == [
        ("load.mass", "uniform(1 kg, 2 kg)"), ("a", "b")
    ]
    with pytest.raises(ParameterError, match="must be NAME=SPEC"):
        vary_items(["load.mass uniform(1 kg, 2 kg)"])


def test_a_missing_extra_names_the_pip_install(monkeypatch) -> None:
    monkeypatch.setitem(__import__("sys").modules, "pyarrow", None)
    with pytest.raises(MissingDependencyError, match=r'pip install "phact\[parquet\]"'):
        require("parquet")
