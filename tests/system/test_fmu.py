"""The FMU of a scenario: its model stepped at any communication step, its inputs and
parameters, and the FMU file itself checked and simulated by an independent importer (fmpy).

What `phact simulate` gives is the reference: an FMU run on its own at its default
experiment must reproduce it within 0.1 % of the stroke and 1 % of the peak force (the
acceptance of issue 13); at the scenario's own communication step it takes the very same RK4
steps, so it agrees to rounding. Inputs are added to the scenario's own drive and held over
each step, so a constant input is the same run as the scenario with that much more offset,
push or set-point written into its file.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, replace
from itertools import pairwise
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from phact.cli import app
from phact.errors import ParameterError, ScenarioError
from phact.fmu import CoSimulation, check_carried
from phact.scenario import Scenario, parse_scenario, read_scenario_document
from phact.signals import Step

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _document(name: str) -> dict:
    return read_scenario_document(EXAMPLES / f"{name}.toml")


def _reference(document: dict, record_interval: str | None = None):
    """`phact simulate` of ``document`` (optionally recorded at another interval)."""
    if record_interval is not None:
        document = {**document, "record_interval": record_interval}
    return parse_scenario(document, EXAMPLES).run()


def _cosimulate(document: dict, times: np.ndarray, inputs: dict | None = None,
                parameters: dict | None = None) -> dict[str, np.ndarray]:
    """The co-simulation model stepped between ``times`` (its communication points)."""
    model = CoSimulation(document, EXAMPLES)
    for name, value in (parameters or {}).items():
        model.set(name, value)
    for name, value in (inputs or {}).items():
        model.set(name, value)
    model.start(float(times[0]))
    rows = [model.outputs()]
    for start, end in pairwise(times):
        model.do_step(float(start), float(end - start))
        rows.append(model.outputs())
    return {name: np.array([row[name] for row in rows]) for name in rows[0]}


def _stroke(document: dict) -> float:
    return 2.0 * parse_scenario(document, EXAMPLES).simulation.actuator.half_stroke


def _assert_agrees(ours: dict, reference, stroke: float, at=None) -> None:
    """Position within 0.1 % of the stroke, piston and sensor force within 1 % of their peak.

    At times ``at`` between the reference's samples (one per RK4 step), the position is
    interpolated; a force may jump inside a step (a breakaway, a contact), so it must lie
    between the two samples about each time, within the tolerance.
    """
    forces = ("sensor_force", "piston_force")
    if at is None:
        assert np.max(np.abs(ours["position"] - reference["position"])) <= 1e-3 * stroke
        for name in forces:
            peak = np.max(np.abs(reference[name]))
            assert np.max(np.abs(ours[name] - reference[name])) <= 0.01 * peak, name
        return
    time = np.asarray(reference.time)
    position = np.interp(at, time, reference["position"])
    assert np.max(np.abs(ours["position"] - position)) <= 1e-3 * stroke
    after = np.clip(np.searchsorted(time, at - 1e-12), 1, len(time) - 1)
    for name in forces:
        values = np.asarray(reference[name])
        low = np.minimum(values[after - 1], values[after])
        high = np.maximum(values[after - 1], values[after])
        tolerance = 0.01 * np.max(np.abs(values))
        assert np.all(ours[name] >= low - tolerance), name
        assert np.all(ours[name] <= high + tolerance), name


# ----- the model without FMI ------------------------------------------------------------------


@pytest.mark.parametrize("name", ["immobilized_force_step", "impedance_hold_mass",
                                  "open_loop_pulse_payload"])
def test_stepped_at_the_record_interval_it_is_phact_simulate_to_rounding(name: str) -> None:
    # The communication points fall on the RK4 grid: the same steps, the same numbers.
    document = _document(name)
    reference = _reference(document)
    ours = _cosimulate(document, reference.time)
    scale = {"position": _stroke(document), "sensor_force": 1.0, "pressure_left": 1e5}
    for channel, size in scale.items():
        assert np.max(np.abs(ours[channel] - reference[channel])) <= 1e-9 * size, channel


def test_a_communication_step_that_is_not_a_multiple_of_its_step_is_sub_stepped() -> None:
    # 0.37 ms against the pulse's 0.5 ms RK4 step: partial steps reach each point, the grid
    # is resumed after each; the reference is recorded at every step and interpolated.
    document = _document("open_loop_pulse_payload")
    model = CoSimulation(document, EXAMPLES)
    model.start()
    assert model.step_size == pytest.approx(0.5e-3)
    times = np.arange(0.0, 0.6, 0.37e-3)
    reference = _reference(document, record_interval="0.5 ms")
    ours = _cosimulate(document, times)
    _assert_agrees(ours, reference, _stroke(document), at=times)
    # ... and the ram moves, so the check is not of a run at rest: 0.5 in and more of travel.
    assert np.ptp(ours["position"]) > 0.0127


def test_a_constant_servo_current_input_is_the_scenario_with_that_much_more_current() -> None:
    document = _document("immobilized_force_step")
    shifted = copy.deepcopy(document)
    shifted["control"]["current"]["offset"] = "-3 mA"
    reference = _reference(shifted)
    ours = _cosimulate(document, reference.time, inputs={"servo_current": -3e-3})
    assert np.max(np.abs(ours["sensor_force"] - reference["sensor_force"])) <= 1e-9 * 500
    # 10 mA - 3 mA = 7 mA drives the clamped ram: a steady force below the 10 mA one.
    assert 0.0 < ours["current"][-1] == pytest.approx(7e-3)


def test_the_external_force_and_velocity_set_point_inputs_add_to_the_scenario() -> None:
    # A 20 N push on the held mass of Fig. 5-6 (K_x = 300 lbf/ft) moves its rest point by
    # F/K_x = 20 N / 4378 N/m = 4.6 mm: the same run as a scenario with external_force = 20 N.
    document = _document("impedance_hold_mass")
    pushed = copy.deepcopy(document)
    pushed["load"]["external_force"] = "20 N"
    pushed["control"]["velocity_setpoint"] = "0.01 m/s"
    reference = _reference(pushed)
    ours = _cosimulate(document, reference.time,
                       inputs={"external_force": 20.0, "velocity_setpoint": 0.01})
    assert np.max(np.abs(ours["position"] - reference["position"])) <= 1e-9
    unpushed = _reference(document)
    assert abs(ours["position"][-1] - unpushed["position"][-1]) > 3e-3


def test_a_parameter_set_before_the_run_is_the_scenario_with_that_override() -> None:
    document = _document("immobilized_force_step")
    overridden = copy.deepcopy(document)
    overridden["actuator"]["supply_pressure"] = "100 psi"
    reference = _reference(overridden)
    supply = 100 * 6894.757293168361
    ours = _cosimulate(document, reference.time,
                       parameters={"actuator.supply_pressure": supply})
    assert np.max(np.abs(ours["sensor_force"] - reference["sensor_force"])) <= 1e-9 * 500


def test_an_impossible_parameter_is_refused_naming_it() -> None:
    model = CoSimulation(_document("immobilized_force_step"), EXAMPLES)
    model.set("actuator.piston_area", -1.0)
    with pytest.raises(ScenarioError) as error:
        model.start()
    assert error.value.field == "actuator.piston_area"
    with pytest.raises(ParameterError, match="is not a parameter or an input"):
        model.set("actuator.no_such_field", 1.0)


def test_a_step_from_elsewhere_than_the_last_one_ended_is_refused() -> None:
    model = CoSimulation(_document("immobilized_force_step"), EXAMPLES)
    model.do_step(0.0, 0.01)
    with pytest.raises(ParameterError) as error:
        model.do_step(0.0, 0.01)  # a rewind: the FMU keeps no earlier state
    assert error.value.field == "current_time"
    model.do_step(0.01, 0.01)
    assert model.time == pytest.approx(0.02)


def test_the_interface_follows_the_scenario() -> None:
    assert CoSimulation(_document("immobilized_force_step"), EXAMPLES).inputs == (
        "servo_current",)  # the clamp takes any external force: no such input
    assert CoSimulation(_document("impedance_hold_mass"), EXAMPLES).inputs == (
        "position_setpoint", "velocity_setpoint", "external_force")
    assert CoSimulation(_document("closed_loop_position_step"), EXAMPLES).inputs == (
        "position_setpoint", "external_force")
    assert CoSimulation(_document("impedance_catch"), EXAMPLES).inputs == (
        "position_setpoint", "velocity_setpoint")


@dataclass(frozen=True)
class _OutsideStep(Step):
    """A step defined outside phact (no KIND: not registered, so nothing recompiles)."""


def test_a_kind_from_outside_phact_cannot_be_carried() -> None:
    scenario = parse_scenario(_document("immobilized_force_step"), EXAMPLES)
    simulation = scenario.simulation
    outside = replace(simulation, controller=replace(
        simulation.controller, signal=_OutsideStep(amplitude=0.01)))
    with pytest.raises(ScenarioError) as error:
        check_carried(Scenario(outside, scenario.duration, scenario.solver))
    assert error.value.field == "control.signal.kind"
    assert "not by phact" in str(error.value)


# ----- the FMU file, through fmpy -------------------------------------------------------------


def _build(name: str, folder: Path) -> Path:
    out = folder / f"{name}.fmu"
    result = CliRunner().invoke(app, ["fmu", str(EXAMPLES / f"{name}.toml"), "-o", str(out),
                                      "--python"])
    assert result.exit_code == 0, result.output
    return out


@pytest.mark.slow
@pytest.mark.parametrize("name", ["immobilized_force_step", "impedance_catch",
                                  "open_loop_pulse_payload", "force_feedback_lines"])
def test_the_fmu_validates_and_fmpy_reproduces_phact_simulate(name: str, tmp_path) -> None:
    fmpy = pytest.importorskip("fmpy")
    from fmpy.validation import validate_fmu

    fmu = _build(name, tmp_path)
    assert validate_fmu(str(fmu)) == []
    result = fmpy.simulate_fmu(str(fmu))  # its default experiment: the scenario's own
    reference = _reference(_document(name))
    # It runs to the scenario's duration; `phact simulate` keeps whole record intervals.
    duration = parse_scenario(_document(name), EXAMPLES).duration
    assert result["time"][-1] == pytest.approx(duration)
    kept = result["time"] <= reference.time[-1] + 1e-12
    assert np.count_nonzero(~kept) <= 1
    ours = {channel: result[channel][kept]
            for channel in ("position", "sensor_force", "piston_force")}
    _assert_agrees(ours, reference, _stroke(_document(name)), at=result["time"][kept])


@pytest.mark.slow
def test_fmpy_drives_the_inputs_and_parameters_at_its_own_step(tmp_path) -> None:
    fmpy = pytest.importorskip("fmpy")

    fmu = _build("impedance_hold_mass", tmp_path)
    description = fmpy.read_model_description(str(fmu))
    units = {v.name: v.unit for v in description.modelVariables}
    assert units["position"] == "m" and units["velocity"] == "m/s"
    assert units["pressure_left"] == units["actuator.supply_pressure"] == "Pa"
    assert units["sensor_force"] == units["external_force"] == "N"
    assert units["current"] == "A"
    defined = {unit.name for unit in description.unitDefinitions}
    assert {u for u in units.values() if u} <= defined
    # 20 N pushed from t = 0 at a 0.7 ms communication step, the supply at 100 psi.
    signal = np.array([(0.0, 20.0), (1.5, 20.0)],
                      dtype=[("time", float), ("external_force", float)])
    supply = 100 * 6894.757293168361
    result = fmpy.simulate_fmu(str(fmu), step_size=0.7e-3, output_interval=0.7e-3,
                               input=signal, start_values={"actuator.supply_pressure": supply})
    document = _document("impedance_hold_mass")
    document["load"]["external_force"] = "20 N"
    document["actuator"]["supply_pressure"] = "100 psi"
    reference = _reference(document, record_interval="0.1 ms")
    ours = {channel: result[channel] for channel in ("position", "sensor_force", "piston_force")}
    _assert_agrees(ours, reference, _stroke(document), at=result["time"])


def test_bad_input_gets_a_clear_error(tmp_path, assert_user_error) -> None:
    runner = CliRunner()
    missing = runner.invoke(app, ["fmu", str(tmp_path / "none.toml")])
    assert_user_error(missing, "no such scenario file")
    not_toml = tmp_path / "notes.toml"
    not_toml.write_text("this is not TOML\n")
    assert_user_error(runner.invoke(app, ["fmu", str(not_toml)]), "is not a valid TOML file")
    folder = tmp_path / "no" / "such" / "folder" / "a.fmu"
    scenario = str(EXAMPLES / "immobilized_force_step.toml")
    assert_user_error(runner.invoke(app, ["fmu", scenario, "-o", str(folder)]),
                      "does not exist", "--out")
    assert_user_error(runner.invoke(app, ["fmu", scenario, "-o", str(tmp_path / "a.zip")]),
                      'ending in ".fmu"')
    assert not list(tmp_path.glob("*.fmu"))


def _shared_libpython() -> Path | None:
    """The shared libpython of this Python, which a host that is not Python preloads."""
    import sysconfig

    if not sysconfig.get_config_var("Py_ENABLE_SHARED"):
        return None
    library = Path(sysconfig.get_config_var("LIBDIR")) / sysconfig.get_config_var("LDLIBRARY")
    return library if library.exists() else None


@pytest.mark.slow
def test_a_host_that_is_not_python_runs_the_fmu_as_docs_fmu_md_says(tmp_path) -> None:
    # What Simulink or OpenModelica do on Linux, by a C importer (tests/system/fmi_host.c): load the
    # binary with libpython preloaded, no Python environment active; the FMU finds phact in
    # the environment it was built from, and the run is phact simulate's.
    import os
    import shutil
    import subprocess
    import zipfile

    fmpy = pytest.importorskip("fmpy")
    compiler, libpython = shutil.which("gcc") or shutil.which("cc"), _shared_libpython()
    if compiler is None or libpython is None:
        pytest.skip("needs a C compiler and a shared libpython")
    host = tmp_path / "fmi_host"
    headers = Path(fmpy.__file__).parent / "c-code"
    subprocess.run([compiler, "-O1", "-o", str(host), str(Path(__file__).with_name(
        "fmi_host.c")), f"-I{headers}", "-ldl"], check=True)
    fmu = _build("immobilized_force_step", tmp_path)
    unzipped = tmp_path / "unzipped"
    zipfile.ZipFile(fmu).extractall(unzipped)
    description = fmpy.read_model_description(str(fmu))
    reference_of = {v.name: v.valueReference for v in description.modelVariables}
    identifier = description.coSimulation.modelIdentifier
    experiment = description.defaultExperiment
    environment = {k: v for k, v in os.environ.items()
                   if k not in ("VIRTUAL_ENV", "PYTHONPATH", "PYTHONHOME")}
    environment["LD_PRELOAD"] = str(libpython)
    run = subprocess.run(
        [str(host), str(unzipped / "binaries" / "linux64" / f"{identifier}.so"),
         (unzipped / "resources").as_uri(), description.guid, str(experiment.stopTime),
         repr(float(experiment.stepSize)),
         *(str(reference_of[name]) for name in ("position", "sensor_force", "piston_force"))],
        capture_output=True, text=True, env=environment, timeout=600,
    )
    assert run.returncode == 0, run.stderr[-2000:]
    rows = np.loadtxt(run.stdout.splitlines())
    reference = _reference(_document("immobilized_force_step"))
    kept = rows[:, 0] <= reference.time[-1] + 1e-12
    ours = {"position": rows[kept, 1], "sensor_force": rows[kept, 2],
            "piston_force": rows[kept, 3]}
    _assert_agrees(ours, reference, _stroke(_document("immobilized_force_step")),
                   at=rows[kept, 0])
    # The clamped ram's force rises to about 0.82 A_p P* (Fig. 3-12): 494 N here.
    assert rows[-1, 2] == pytest.approx(reference["sensor_force"][-1], rel=1e-9)


def test_without_pythonfmu_the_fmu_extra_is_named(tmp_path, monkeypatch, assert_user_error):
    import phact.extras

    monkeypatch.setitem(phact.extras.EXTRAS, "fmu", ("no_such_module_here", "writing an FMU"))
    result = CliRunner().invoke(app, ["fmu", str(EXAMPLES / "immobilized_force_step.toml"),
                                      "-o", str(tmp_path / "a.fmu"), "--python"])
    assert_user_error(result, 'pip install "phact[fmu]"')
    assert not (tmp_path / "a.fmu").exists()


# ----- no file name becomes code (issue 19) ---------------------------------------------------

HOSTILE_NAMES = [
    'x"""+str(__import__("os").system("touch RAN"))+"""y',
    "a'b\\c{d}e$(touch RAN)`touch RAN`;",
    "ünï\ncödé {0} %s\"'",
]


def _hostile_scenario(folder: Path, name: str) -> Path:
    path = folder / f"{name}.toml"
    path.write_text((EXAMPLES / "immobilized_force_step.toml").read_text(), encoding="utf-8")
    return path


@pytest.mark.parametrize("name", HOSTILE_NAMES, ids=["triple quotes", "shell", "newline"])
def test_a_hostile_scenario_name_is_data_in_the_fmu_never_code(name, tmp_path, monkeypatch):
    """The script an FMU runs carries none of the scenario's name; the name is in its
    resources as data (JSON, a file name), and nothing in it runs while building."""
    pytest.importorskip("pythonfmu")
    import json

    from pythonfmu import FmuBuilder

    from phact.fmu import build_fmu
    from phact.fmu.build import model_identifier

    built: dict = {}

    def capture(script, dest, project_files):
        built["script"] = Path(script).read_text(encoding="utf-8")
        built["files"] = {Path(f).name: Path(f).read_bytes() for f in project_files}
        Path(dest).parent.mkdir(parents=True, exist_ok=True)
        Path(dest).write_bytes(b"an FMU")
        return Path(dest)

    monkeypatch.setattr(FmuBuilder, "build_FMU", staticmethod(capture))
    monkeypatch.chdir(tmp_path)
    scenario = _hostile_scenario(tmp_path, name)
    out = build_fmu(scenario, tmp_path / "out.fmu")
    assert out.read_bytes() == b"an FMU"
    script = built["script"]
    for part in ("RAN", "__import__", "$(", "{d}", "ünï", "{0}"):
        assert part not in script
    compile(script, "the FMU's script", "exec")  # it is valid Python as it stands
    assert model_identifier(scenario).isascii() and model_identifier(scenario).isidentifier()
    meta = json.loads(built["files"]["phact_fmu.json"])
    assert scenario.name in meta["description"]  # the name, as data
    assert f"{scenario.stem}.scenario.toml" in built["files"]
    assert not list(tmp_path.glob("RAN")) and not Path("RAN").exists()


@pytest.mark.slow
def test_an_fmu_of_a_hostile_name_validates_runs_and_runs_nothing_else(tmp_path, monkeypatch):
    fmpy = pytest.importorskip("fmpy")
    from fmpy.validation import validate_fmu

    monkeypatch.chdir(tmp_path)
    scenario = _hostile_scenario(tmp_path, HOSTILE_NAMES[0])
    out = tmp_path / "hostile.fmu"
    result = CliRunner().invoke(app, ["fmu", str(scenario), "-o", str(out), "--python"])
    assert result.exit_code == 0, result.output
    assert validate_fmu(str(out)) == []
    simulated = fmpy.simulate_fmu(str(out))  # the importer runs it: still the scenario
    reference = _reference(_document("immobilized_force_step"))
    assert simulated["time"][-1] == pytest.approx(reference.time[-1], abs=2e-3)
    assert not (tmp_path / "RAN").exists()
