"""Tests of scenario files: examples run, values reach SI, every mistake names its key."""

from __future__ import annotations

import copy
import math
import shutil
import tomllib
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from phact.control import OpenLoop, PositionFeedback, PositionVelocityForceFeedback
from phact.elements.orifice import NULL_PRESSURE_FRACTION
from phact.errors import ParameterError, PhactError, ScenarioError
from phact.loads import Immobilized, RigidPayload
from phact.parameters import (
    dimensionless_position_gain,
    dimensionless_velocity_gain,
    load_parameter_set,
    reference_variables,
)
from phact.scenario import Scenario, load_scenario, parse_scenario
from phact.signals import Pulse, Sine, Step

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
EXAMPLE_FILES = sorted(EXAMPLES.glob("*.toml"))
SET_FILE = ROOT / "src" / "phact" / "parameters" / "sets" / "thesis1983.toml"

PSI = 6894.757293168361  # Pa
SLUG = 14.593902937206364  # kg
INCH = 0.0254  # m

# The issue's example: the ram immobilized, a 10 mA step, both chambers at 100 psi.
ISSUE_EXAMPLE = """
duration = "0.3 s"
[actuator]
parameters = "thesis1983"
[load]
kind = "immobilized"
position = "0 in"
[control]
kind = "open_loop"
[control.current]
kind = "step"
amplitude = "10 mA"
start = "0 s"
[initial]
pressure_left = "100 psi"
pressure_right = "100 psi"
"""


def base() -> dict[str, Any]:
    """A fresh copy of the issue's example, to mutate."""
    return tomllib.loads(ISSUE_EXAMPLE)


def position_base(**control: Any) -> dict[str, Any]:
    """A closed-loop scenario with the thesis payload and the given [control] keys."""
    data = base()
    data["load"] = {"kind": "mass", "mass": "thesis"}
    data["control"] = {"kind": "position", "command": "1 in", **control}
    del data["initial"]
    return data


def error_for(data: dict[str, Any]) -> ScenarioError:
    with pytest.raises(ScenarioError) as info:
        parse_scenario(data)
    return info.value


# --- the example files -------------------------------------------------------------------------


def test_the_issue_examples_are_there() -> None:
    names = {path.name for path in EXAMPLE_FILES}
    assert names >= {
        "immobilized_force_step.toml",
        "open_loop_pulse_payload.toml",
        "closed_loop_position_step.toml",
        "closed_loop_velocity_feedback.toml",
        "sine_position_tracking.toml",
    }


@pytest.mark.parametrize("path", EXAMPLE_FILES, ids=lambda p: p.stem)
def test_example_loads_and_runs(path: Path) -> None:
    scenario = load_scenario(path)
    assert isinstance(scenario, Scenario)
    assert scenario.source == path
    assert scenario.duration > 0.0
    # A short run of the same composition: compilation, not simulated time, is the cost.
    data = tomllib.loads(path.read_text())
    data["duration"] = "20 ms"
    data.pop("record_interval", None)
    short = parse_scenario(data, base_dir=path.parent)
    assert short.simulation == scenario.simulation
    result = short.run()
    assert result.time[-1] == pytest.approx(0.02, rel=0.05)
    for name in ("pressure_left", "pressure_right", "position", "sensor_force", "current"):
        assert all(math.isfinite(v) for v in result[name]), name


def test_examples_cover_the_required_cases() -> None:
    loaded = {path.stem: load_scenario(path) for path in EXAMPLE_FILES}
    force = loaded["immobilized_force_step"].simulation
    assert isinstance(force.load, Immobilized)
    assert isinstance(force.controller, OpenLoop)
    assert isinstance(force.controller.signal, Step)

    pulse = loaded["open_loop_pulse_payload"].simulation
    assert isinstance(pulse.load, RigidPayload)
    assert pulse.load.mass == pytest.approx(0.32 * SLUG)
    assert isinstance(pulse.controller.signal, Pulse)
    assert pulse.actuator.damper_opening == pytest.approx(0.63)

    step = loaded["closed_loop_position_step"].simulation
    assert isinstance(step.controller, PositionFeedback)
    gain = dimensionless_position_gain(step.actuator, step.controller.gain)
    assert gain == pytest.approx(1.7)

    velocity = loaded["closed_loop_velocity_feedback"].simulation
    assert isinstance(velocity.controller, PositionVelocityForceFeedback)
    assert velocity.actuator.damper_installed is False
    assert dimensionless_position_gain(velocity.actuator, velocity.controller.position_gain) == (
        pytest.approx(1.7)
    )
    assert dimensionless_velocity_gain(velocity.actuator, velocity.controller.velocity_gain) == (
        pytest.approx(0.5)
    )
    assert velocity.controller.force_gain == 0.0

    sine = loaded["sine_position_tracking"].simulation
    assert isinstance(sine.controller.signal, Sine)
    assert sine.controller.signal.frequency == pytest.approx(1.0)
    assert loaded["sine_position_tracking"].solver.step == pytest.approx(20e-6)


# --- values reach SI ---------------------------------------------------------------------------


def test_issue_example_converts_to_si() -> None:
    scenario = parse_scenario(base())
    sim = scenario.simulation
    assert scenario.duration == pytest.approx(0.3)
    assert scenario.source is None
    assert scenario.solver.step is None  # the simulation chooses its default step
    assert scenario.recording.interval is None
    assert sim.initial.pressure_left == pytest.approx(689475.7, abs=0.05)
    assert sim.initial.pressure_right == pytest.approx(689475.7, abs=0.05)
    assert sim.initial.position == 0.0
    assert sim.initial.spool_position == 0.0
    assert isinstance(sim.load, Immobilized)
    assert isinstance(sim.controller, OpenLoop)
    signal = sim.controller.signal
    assert isinstance(signal, Step)
    assert signal.amplitude == pytest.approx(0.01)
    assert signal.start == 0.0
    assert sim.actuator == load_parameter_set("thesis1983")


def test_issue_example_file_matches_the_inline_document(tmp_path: Path) -> None:
    path = tmp_path / "issue.toml"
    path.write_text(ISSUE_EXAMPLE)
    assert load_scenario(path).simulation == parse_scenario(base()).simulation
    assert load_scenario(str(path)).source == path


def test_solver_values_and_defaults() -> None:
    data = base()
    data["step"] = "20 us"
    data["record_interval"] = "0.1 ms"
    del data["initial"]
    scenario = parse_scenario(data)
    assert scenario.solver.step == pytest.approx(20e-6)
    assert scenario.recording.interval == pytest.approx(1e-4)
    supply = scenario.simulation.actuator.supply_pressure
    assert scenario.simulation.initial.pressure_left == pytest.approx(
        NULL_PRESSURE_FRACTION * supply
    )
    assert scenario.simulation.initial.pressure_right == pytest.approx(0.8 * supply)


def test_actuator_overrides_reach_the_parameters() -> None:
    data = base()
    data["actuator"].update(
        supply_pressure="100 psi", damper_installed=False, damper_opening=0.63
    )
    params = parse_scenario(data).simulation.actuator
    assert params.supply_pressure == pytest.approx(100 * PSI)
    assert params.damper_installed is False
    assert params.damper_opening == pytest.approx(0.63)
    assert params.sources["supply_pressure"] == "override"


def test_position_gain_dimensional() -> None:
    controller = parse_scenario(position_base(gain="28 mA/ft")).simulation.controller
    assert isinstance(controller, PositionFeedback)
    assert controller.gain == pytest.approx(0.0918635, rel=1e-6)
    assert isinstance(controller.signal, Step)
    assert controller.signal.amplitude == pytest.approx(INCH)
    assert controller.signal.start == 0.0


def test_position_gain_dimensionless_matches_from_dimensionless() -> None:
    sim = parse_scenario(position_base(kx=1.3)).simulation
    ref = reference_variables(sim.actuator)
    expected = PositionFeedback.from_dimensionless(Step(INCH), 1.3, ref.position, ref.current)
    assert sim.controller.gain == pytest.approx(expected.gain, rel=1e-12)
    # The thesis: k_x = 1.3 is 28 mA/ft (Section 3.3.5.4).
    assert sim.controller.gain * 0.3048 * 1e3 == pytest.approx(28.0, rel=0.02)


def test_mass_load_values() -> None:
    data = base()
    data["load"] = {
        "kind": "mass",
        "mass": "10.3 lb",
        "damping": "2 lbf*s/ft",
        "external_force": "-1 lbf",
        "position": "-2.5 in",
        "velocity": "1 in/s",
    }
    sim = parse_scenario(data).simulation
    assert sim.load.mass == pytest.approx(10.3 * 0.45359237)
    assert sim.load.damping == pytest.approx(2 * 4.4482216152605 / 0.3048)
    assert sim.load.external_force == pytest.approx(-4.4482216152605)
    assert sim.initial.position == pytest.approx(-2.5 * INCH)
    assert sim.initial.velocity == pytest.approx(INCH)


def test_thesis_payload_keyword() -> None:
    data = base()
    data["load"] = {"kind": "mass", "mass": "thesis", "damping": "thesis"}
    load = parse_scenario(data).simulation.load
    assert load.mass == pytest.approx(0.32 * SLUG)
    assert load.damping == 0.0


def test_signal_tables() -> None:
    data = base()
    data["control"]["current"] = {
        "kind": "sine", "amplitude": "2 mA", "frequency": "5 Hz", "phase": "90 deg",
        "offset": "1 mA", "start": "10 ms",
    }
    signal = parse_scenario(data).simulation.controller.signal
    assert signal == Sine(0.002, 5.0, phase=math.pi / 2, offset=0.001, start=0.01)
    data["control"]["current"] = {
        "kind": "pulse", "amplitude": "5 mA", "start": "10 ms", "width": "150 ms",
    }
    assert parse_scenario(data).simulation.controller.signal == Pulse(0.005, 0.01, 0.15)
    data["control"]["current"] = "-3 mA"
    assert parse_scenario(data).simulation.controller.signal == Step(-0.003)
    data = position_base(kx=1.0)
    data["control"]["command"] = {"kind": "step", "amplitude": "25.4 mm", "start": "10 ms"}
    assert parse_scenario(data).simulation.controller.signal == Step(INCH, start=0.01)


def test_relative_parameter_path_is_taken_from_the_scenario_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    (tmp_path / "sets").mkdir()
    shutil.copy(SET_FILE, tmp_path / "sets" / "mine.toml")
    data = base()
    data["actuator"]["parameters"] = "sets/mine.toml"
    (tmp_path / "run.toml").write_text(
        ISSUE_EXAMPLE.replace('"thesis1983"', '"sets/mine.toml"')
    )
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    scenario = load_scenario(tmp_path / "run.toml")
    assert scenario.simulation.actuator.supply_pressure == pytest.approx(125 * PSI)
    assert parse_scenario(data, base_dir=tmp_path).simulation == scenario.simulation
    with pytest.raises(ScenarioError) as info:
        parse_scenario(data)  # no base_dir: relative to the working directory, not there
    assert info.value.field == "actuator.parameters"


# --- every mistake is a ScenarioError naming its key -------------------------------------------


def _set(path: str, value: Any) -> Any:
    def mutate(data: dict[str, Any]) -> None:
        *tables, last = path.split(".")
        target = data
        for name in tables:
            target = target.setdefault(name, {})
        target[last] = value

    return mutate


def _delete(path: str) -> Any:
    def mutate(data: dict[str, Any]) -> None:
        *tables, last = path.split(".")
        target = data
        for name in tables:
            target = target[name]
        del target[last]

    return mutate


ERRORS = [
    # unknown keys, with the closest valid key suggested
    ("unknown signal key", _set("control.current.amplitud", "1 mA"),
     "control.current.amplitud", "'amplitude'"),
    ("unknown top key", _set("duraton", "1 s"), "duraton", "'duration'"),
    ("unknown actuator field", _set("actuator.suply_pressure", "1 psi"),
     "actuator.suply_pressure", "'supply_pressure'"),
    ("unknown load key", _set("load.postion", "0 in"), "load.postion", "'position'"),
    ("key of another kind", _set("load.velocity", "1 in/s"), "load.velocity", "immobilized"),
    ("unknown initial key", _set("initial.pressure_lft", "1 psi"),
     "initial.pressure_lft", "'pressure_left'"),
    ("unknown kind", _set("load.kind", "mas"), "load.kind", "'mass'"),
    ("unknown signal kind", _set("control.current.kind", "ramp"), "control.current.kind",
     "'step'"),
    # units
    ("wrong dimension", _set("load.position", "10 mA"), "load.position", "length"),
    ("unknown unit", _set("duration", "0.3 blorbs"), "duration", "unit"),
    ("unparsable", _set("duration", "a while"), "duration", "time"),
    ("bare number", _set("initial.pressure_left", 100), "initial.pressure_left", "unit"),
    ("gauge pressure", _set("initial.pressure_left", "85 psig"), "initial.pressure_left",
     "gauge"),
    ("frequency in seconds", _set("control.current", {
        "kind": "sine", "amplitude": "1 mA", "frequency": "5 s"}),
     "control.current.frequency", "frequency"),
    # impossible values
    ("negative duration", _set("duration", "-0.3 s"), "duration", "positive"),
    ("zero duration", _set("duration", "0 s"), "duration", "positive"),
    ("step above duration", _set("step", "1 s"), "step", "duration"),
    ("negative step", _set("step", "-20 us"), "step", "positive"),
    ("zero record interval", _set("record_interval", "0 s"), "record_interval", "positive"),
    ("zero frequency", _set("control.current", {
        "kind": "sine", "amplitude": "1 mA", "frequency": "0 Hz"}),
     "control.current.frequency", "positive"),
    ("zero pulse width", _set("control.current", {
        "kind": "pulse", "amplitude": "1 mA", "width": "0 s"}),
     "control.current.width", "positive"),
    ("negative start", _set("control.current.start", "-1 s"), "control.current.start",
     "negative"),
    ("position beyond stroke", _set("load.position", "6 in"), "load.position", "stroke"),
    ("vacuum pressure", _set("initial.pressure_left", "0 psi"), "initial.pressure_left",
     "positive"),
    ("spool beyond travel", _set("initial.spool_position", "1 in"),
     "initial.spool_position", "spool"),
    # deeper parameter-set validation, named by the scenario key
    ("supply below atmosphere", _set("actuator.supply_pressure", "10 psi"),
     "actuator.supply_pressure", "atmospheric"),
    ("opening above one", _set("actuator.damper_opening", 1.5), "actuator.damper_opening",
     "(0, 1]"),
    ("not a boolean", _set("actuator.damper_installed", "maybe"),
     "actuator.damper_installed", "true or false"),
    ("override in wrong unit", _set("actuator.piston_area", "1 in"), "actuator.piston_area",
     "area"),
    ("unknown parameter set", _set("actuator.parameters", "thesis1984"),
     "actuator.parameters", "thesis1983"),
    ("missing parameter file", _set("actuator.parameters", "nowhere/none.toml"),
     "actuator.parameters", "no such"),
    # missing sections and keys
    ("missing duration", _delete("duration"), "duration", "missing"),
    ("missing actuator", _delete("actuator"), "actuator", "missing"),
    ("missing load", _delete("load"), "load", "missing"),
    ("missing control", _delete("control"), "control", "missing"),
    ("missing parameters", _delete("actuator.parameters"), "actuator.parameters", "missing"),
    ("missing load kind", _delete("load.kind"), "load.kind", "missing"),
    ("missing control kind", _delete("control.kind"), "control.kind", "missing"),
    ("missing current", _delete("control.current"), "control.current", "missing"),
    ("missing amplitude", _delete("control.current.amplitude"), "control.current.amplitude",
     "missing"),
    ("missing signal kind", _delete("control.current.kind"), "control.current.kind",
     "missing"),
    ("missing pulse width", _set("control.current.kind", "pulse"), "control.current.width",
     "missing"),
    # wrong types
    ("table for a string", _set("duration", {"value": "0.3 s"}), "duration", "table"),
    ("section as a string", _set("load", "immobilized"), "load", "table"),
    ("initial as a string", _set("initial", "100 psi"), "initial", "table"),
    ("parameters as a number", _set("actuator.parameters", 1983), "actuator.parameters",
     "string"),
    ("override as a table", _set("actuator.supply_pressure", {"value": "1 psi"}),
     "actuator.supply_pressure", "table"),
    ("amplitude as a table", _set("control.current.amplitude", {"v": 1}),
     "control.current.amplitude", "table"),
    ("array value", _set("duration", ["0.3 s"]), "duration", "array"),
    ("current as a number", _set("control.current", 10), "control.current", "number"),
    ("kind as a number", _set("load.kind", 1), "load.kind", "string"),
]


@pytest.mark.parametrize(
    ("mutate", "key", "said"), [e[1:] for e in ERRORS], ids=[e[0] for e in ERRORS]
)
def test_mistake_names_its_key(mutate: Any, key: str, said: str) -> None:
    data = base()
    mutate(data)
    error = error_for(data)
    assert error.field == key
    assert str(error).startswith(key)
    assert said.lower() in str(error).lower()


POSITION_ERRORS = [
    ("both gains", {"gain": "28 mA/ft", "kx": 1.3}, "control.kx", "exactly one"),
    ("neither gain", {}, "control.gain", "exactly one"),
    ("negative gain", {"gain": "-28 mA/ft"}, "control.gain", "positive"),
    ("zero kx", {"kx": 0.0}, "control.kx", "positive"),
    ("gain in wrong unit", {"gain": "28 mA"}, "control.gain", "28 mA/ft"),
    ("kx with unit", {"kx": "1.3 mA"}, "control.kx", "dimensionless"),
    ("command as a current", {"kx": 1.3, "command": "10 mA"}, "control.command", "length"),
    ("command table as current", {"kx": 1.3, "command": {"kind": "step", "amplitude": "1 mA"}},
     "control.command.amplitude", "length"),
    ("unknown control key", {"kx": 1.3, "gian": "1 mA/ft"}, "control.gian", "'gain'"),
    ("current with position", {"kx": 1.3, "current": "1 mA"}, "control.current", "position"),
]


@pytest.mark.parametrize(
    ("control", "key", "said"), [e[1:] for e in POSITION_ERRORS],
    ids=[e[0] for e in POSITION_ERRORS],
)
def test_position_control_mistake_names_its_key(
    control: dict[str, Any], key: str, said: str
) -> None:
    error = error_for(position_base(**control))
    assert error.field == key
    assert said.lower() in str(error).lower()


def test_missing_command() -> None:
    data = position_base(kx=1.3)
    del data["control"]["command"]
    assert error_for(data).field == "control.command"


MASS_ERRORS = [
    ("negative mass", {"mass": "-1 kg"}, "load.mass", "negative"),
    ("missing mass", {}, "load.mass", "missing"),
    ("negative damping", {"mass": "1 kg", "damping": "-1 lbf*s/ft"}, "load.damping",
     "negative"),
    ("mass as a length", {"mass": "1 in"}, "load.mass", "mass"),
    ("velocity as a length", {"mass": "1 kg", "velocity": "1 in"}, "load.velocity",
     "velocity"),
]


@pytest.mark.parametrize(
    ("load", "key", "said"), [e[1:] for e in MASS_ERRORS], ids=[e[0] for e in MASS_ERRORS]
)
def test_mass_load_mistake_names_its_key(load: dict[str, Any], key: str, said: str) -> None:
    data = base()
    data["load"] = {"kind": "mass", **load}
    error = error_for(data)
    assert error.field == key
    assert said.lower() in str(error).lower()


def test_thesis_payload_missing_from_the_set(tmp_path: Path) -> None:
    text = SET_FILE.read_text()
    (tmp_path / "bare.toml").write_text(text[: text.index("[payload]")])
    data = base()
    data["actuator"]["parameters"] = "bare.toml"
    data["load"] = {"kind": "mass", "mass": "thesis"}
    error = error_for_dir(data, tmp_path)
    assert error.field == "load.mass"
    assert "[payload]" in str(error)


def error_for_dir(data: dict[str, Any], base_dir: Path) -> ScenarioError:
    with pytest.raises(ScenarioError) as info:
        parse_scenario(data, base_dir=base_dir)
    return info.value


def test_broken_parameter_file_is_named(tmp_path: Path) -> None:
    (tmp_path / "broken.toml").write_text("name = 'x'\n[parameters]\npiston_area = 3\n")
    data = base()
    data["actuator"]["parameters"] = "broken.toml"
    error = error_for_dir(data, tmp_path)
    assert error.field.startswith("actuator.")
    assert "piston_area" in str(error)


def test_not_a_mapping() -> None:
    with pytest.raises(ScenarioError) as info:
        parse_scenario(["duration"])  # type: ignore[arg-type]
    assert info.value.field == "scenario"


def test_file_not_found(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError) as info:
        load_scenario(tmp_path / "absent.toml")
    assert info.value.field == "scenario"
    assert "no such" in str(info.value)


def test_file_is_a_folder(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError) as info:
        load_scenario(tmp_path)
    assert info.value.field == "scenario"


@pytest.mark.parametrize(
    "content",
    [b"duration = 0.3 s\n", b"[load\nkind = 1", b"\xff\xfe\x00junk", b"a = 1\na = 2\n"],
    ids=["bare unit", "unclosed table", "binary", "duplicate key"],
)
def test_file_not_toml(tmp_path: Path, content: bytes) -> None:
    path = tmp_path / "bad.toml"
    path.write_bytes(content)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert info.value.field == "scenario"
    assert str(path) in str(info.value)


def test_file_errors_name_key_and_file(tmp_path: Path) -> None:
    path = tmp_path / "typo.toml"
    path.write_text(ISSUE_EXAMPLE.replace("amplitude", "amplitud"))
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert info.value.field == "control.current.amplitud"
    assert "'amplitude'" in str(info.value)
    assert str(path) in str(info.value)


def test_scenario_errors_are_parameter_errors() -> None:
    # Callers that catch ParameterError (the CLI catches PhactError) see scenario problems too.
    assert issubclass(ScenarioError, ParameterError)
    assert issubclass(ScenarioError, PhactError)


# --- no raw exception type escapes, whatever the document holds -------------------------------

_LEAVES = [
    "duration", "step", "record_interval", "actuator.parameters", "actuator.supply_pressure",
    "actuator.damper_installed", "actuator.damper_opening", "load.kind", "load.position",
    "control.kind", "control.current", "control.current.kind", "control.current.amplitude",
    "control.current.start", "initial.pressure_left", "initial.spool_position", "initial",
    "load", "control", "actuator",
]
_VALUES = st.recursive(
    st.booleans()
    | st.integers(-10**30, 10**30)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=12)
    | st.sampled_from(["1 s", "10 mA", "1e400 psi", "nan psi", "-0 in", "1 in/", "thesis",
                       "step", "mass", "position", "1 degF", "sets/x.toml", "../"]),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=6), inner,
                                                                 max_size=3),
    max_leaves=6,
)


@pytest.mark.slow
@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(st.sampled_from(_LEAVES), _VALUES), min_size=1, max_size=3))
def test_any_document_gives_a_scenario_or_a_scenario_error(
    changes: list[tuple[str, Any]],
) -> None:
    data = copy.deepcopy(base())
    for path, value in changes:
        *tables, last = path.split(".")
        target: Any = data
        for name in tables:
            if not isinstance(target.get(name), dict):
                target[name] = {}
            target = target[name]
        target[last] = value
    try:
        scenario = parse_scenario(data)
    except ScenarioError as error:
        assert error.field
    else:
        assert isinstance(scenario, Scenario)
        assert math.isfinite(scenario.duration) and scenario.duration > 0.0
