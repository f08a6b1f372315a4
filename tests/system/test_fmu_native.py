"""The native FMU: the compiled system's machine code in a C FMI layer, with no Python.

What `phact simulate` gives is the reference (issue 23): run by fmpy (co-simulation and model
exchange, FMI 2.0 and 3.0) and by a plain C importer started with an empty environment
(`env -i`, so no Python, no PYTHONHOME, no LD_PRELOAD can help it), the FMU reproduces it
within 0.1 % of the stroke (and 1 % of the peak forces in co-simulation, where it takes the
very steps of `phact simulate`: there it agrees to rounding). Its tunable parameters (the
gains, the set-points, the payload) give the scenario with that value written in; its state
can be saved, serialized and restored; fmpy and fmu-manipulation-toolbox find nothing to
object to in its model description; and a scenario file whose name is hostile text builds an
FMU that works, with nothing of that text run.

Building compiles C (and, on an empty kernel cache, emits the machine code once): one FMU of
each kind is built per module and shared.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pytest
from typer.testing import CliRunner

from phact.cli import app
from phact.fmu.c_source import c_double, c_string
from phact.fmu.machine_code import NUMBA_VERSIONS
from phact.fmu.model_description import xml_safe
from phact.fmu.native import native_identifier
from phact.scenario import parse_scenario, read_scenario_document

fmpy = pytest.importorskip("fmpy")

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
HOLD = "impedance_hold_mass"
"""Fig. 5-6's held mass, released 1 in from its set-point: the ram moves 35 mm, and the FMU
has every kind of tunable parameter (K_x, K_v, K_aK_F, x_set and v_set, the payload's mass)
and of input (set-points, an external force)."""
HEADERS = (Path(__file__).resolve().parents[2]
           / "src/phact/fmu/csource/vendor/reference_fmus/include")
LBF_PER_FT = 4.4482216152605 / 0.3048


def _document(name: str) -> dict:
    return read_scenario_document(EXAMPLES / f"{name}.toml")


def _reference(document: dict, record_interval: str | None = None):
    if record_interval is not None:
        document = {**document, "record_interval": record_interval}
    return parse_scenario(document, EXAMPLES).run()


def _stroke(document: dict) -> float:
    return 2.0 * parse_scenario(document, EXAMPLES).simulation.actuator.half_stroke


def _build(scenario: Path, out: Path, *options: str) -> Path:
    result = CliRunner().invoke(app, ["fmu", str(scenario), "-o", str(out), *options])
    assert result.exit_code == 0, result.output
    return out


def _assert_agrees(result, reference, stroke: float, forces: tuple[str, ...] = (
        "sensor_force", "piston_force")) -> None:
    """Position within 0.1 % of the stroke; the forces within 1 % of their peak.

    At times between the reference's samples (one per record interval) the position is
    interpolated; a force may jump there (a stick, a contact), so it must lie between the two
    samples about each time, within the tolerance.
    """
    time = np.asarray(reference.time)
    # `phact simulate` keeps whole record intervals; the FMU runs on to the duration
    kept = np.asarray(result["time"]) <= time[-1] + 1e-9
    assert np.count_nonzero(~kept) <= 1
    at = np.asarray(result["time"])[kept]
    assert at[-1] == pytest.approx(time[-1])
    position = np.interp(at, time, reference["position"])
    assert np.max(np.abs(np.asarray(result["position"])[kept] - position)) <= 1e-3 * stroke
    after = np.clip(np.searchsorted(time, at - 1e-9), 1, len(time) - 1)
    for name in forces:
        values = np.asarray(reference[name])
        peak = np.max(np.abs(values))
        low = np.minimum(values[after - 1], values[after]) - 0.01 * peak
        high = np.maximum(values[after - 1], values[after]) + 0.01 * peak
        ours = np.asarray(result[name])[kept]
        assert np.all((ours >= low) & (ours <= high)), name


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> dict[str, Path]:
    """The held mass's native FMU, FMI 2.0 and 3.0."""
    folder = tmp_path_factory.mktemp("native")
    scenario = EXAMPLES / f"{HOLD}.toml"
    return {"2": _build(scenario, folder / "hold2.fmu"),
            "3": _build(scenario, folder / "hold3.fmu", "--fmi-version", "3")}


# ----- what is inside ------------------------------------------------------------------------


@pytest.mark.slow
def test_the_binary_needs_only_the_c_library_and_exports_the_fmi_functions(built, tmp_path):
    readelf, nm = shutil.which("readelf"), shutil.which("nm")
    if readelf is None or nm is None:
        pytest.skip("needs binutils (readelf, nm)")
    for version, fmu in built.items():
        names = zipfile.ZipFile(fmu).namelist()
        binary = next(n for n in names if n.startswith("binaries/") and n.endswith(".so"))
        assert binary == ("binaries/linux64/phact_impedance_hold_mass.so" if version == "2"
                          else "binaries/x86_64-linux/phact_impedance_hold_mass.so")
        assert "documentation/licenses/Reference-FMUs.txt" in names
        library = Path(zipfile.ZipFile(fmu).extract(binary, tmp_path / version))
        dynamic = subprocess.run([readelf, "-d", str(library)], capture_output=True, text=True,
                                 check=True).stdout
        needed = sorted(line.split("[")[1].rstrip("]") for line in dynamic.splitlines()
                        if "(NEEDED)" in line)
        # the C library, its maths and the dynamic loader (of the thread-local error flag)
        assert {"libc.so.6", "libm.so.6"} <= set(needed)
        assert all(name.startswith(("libc.so", "libm.so", "ld-linux")) for name in needed)
        symbols = subprocess.run([nm, "-D", str(library)], capture_output=True, text=True,
                                 check=True).stdout.split("\n")
        undefined = [line.split()[-1] for line in symbols if " U " in line]
        assert not [name for name in undefined if name.startswith(("Py", "_Py", "numba", "NRT"))]
        exported = {line.split()[-1] for line in symbols if " T " in line}
        # Only the FMI functions: nothing of numba's or phact's own can clash with another FMU.
        assert exported and all(name.startswith(f"fmi{version}") for name in exported)
        wanted = ({"fmi2Instantiate", "fmi2DoStep", "fmi2GetDerivatives", "fmi2GetFMUstate",
                   "fmi2SerializeFMUstate", "fmi2NewDiscreteStates"} if version == "2" else
                  {"fmi3InstantiateCoSimulation", "fmi3InstantiateModelExchange", "fmi3DoStep",
                   "fmi3GetContinuousStateDerivatives", "fmi3GetFMUState",
                   "fmi3UpdateDiscreteStates"})
        assert wanted <= exported


def test_the_numba_it_reads_is_in_the_pinned_range() -> None:
    # machine_code reads numba's private cfunc._library._final_module: pyproject.toml pins
    # numba to the range it is known in, and the running one must be inside it.
    import numba
    from numba import cfunc, types

    low, high = NUMBA_VERSIONS
    assert low <= tuple(int(p) for p in numba.__version__.split(".")[:2]) < high
    twice = cfunc(types.float64(types.float64))(lambda x: 2.0 * x)
    assert "define" in str(twice._library._final_module)


# ----- co-simulation and model exchange, FMI 2.0 and 3.0 -----------------------------------


@pytest.mark.slow
@pytest.mark.parametrize("version", ["2", "3"])
def test_fmpy_validates_and_its_co_simulation_is_phact_simulate(built, version) -> None:
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(built[version])) == []
    result = fmpy.simulate_fmu(str(built[version]))  # the default experiment: the scenario's
    reference = _reference(_document(HOLD))
    # the very steps of phact simulate: the same numbers to rounding
    assert result["time"] == pytest.approx(reference.time, abs=1e-9)
    assert np.max(np.abs(result["position"] - reference["position"])) <= 1e-12
    _assert_agrees(result, reference, _stroke(_document(HOLD)))
    # released 1 in from its set-point, the mass is pulled back by K_x = 300 lbf/ft
    assert np.ptp(result["position"]) > 0.03


@pytest.mark.slow
@pytest.mark.parametrize("name", ["immobilized_force_step", "impedance_catch",
                                  "open_loop_pulse_payload", "force_feedback_lines"])
def test_the_examples_co_simulated_are_phact_simulate(name, tmp_path) -> None:
    fmu = _build(EXAMPLES / f"{name}.toml", tmp_path / "a.fmu")
    result = fmpy.simulate_fmu(str(fmu))
    _assert_agrees(result, _reference(_document(name)), _stroke(_document(name)))


@pytest.mark.slow
@pytest.mark.parametrize("version", ["2", "3"])
def test_model_exchange_integrated_by_fmpy_is_phact_simulate(built, version) -> None:
    # fmpy's own CVode integrates the compiled rates; the guards are its event indicators and
    # post_step its events. Sensor force jumps at a stick, whose instant the two integrators
    # place a little apart, so only the position and the piston force are compared.
    result = fmpy.simulate_fmu(str(built[version]), fmi_type="ModelExchange", stop_time=0.5,
                               relative_tolerance=1e-6)
    reference = _reference({**_document(HOLD), "duration": "0.5 s"})
    _assert_agrees(result, reference, _stroke(_document(HOLD)), forces=("piston_force",))


@pytest.mark.slow
def test_fmu_manipulation_toolbox_finds_the_fmi_3_description_compliant(built) -> None:
    pytest.importorskip("fmu_manipulation_toolbox")
    for fmu in built.values():
        run = subprocess.run([sys.executable, "-m", "fmu_manipulation_toolbox", "-input",
                              str(fmu), "-check"], capture_output=True, text=True, timeout=300)
        text = run.stdout + run.stderr
        assert run.returncode == 0, text
        assert "seems to be compliant with FMI-" in text
        assert "No semantic error" in text


# ----- a host that is not Python --------------------------------------------------------------


@pytest.mark.slow
def test_a_c_host_with_an_empty_environment_runs_it_as_phact_simulate(built, tmp_path) -> None:
    # What Simulink or OpenModelica do with the binary, by tests/system/fmi_host.c, started by
    # `env -i`: no variable at all (no PATH, no PYTHONHOME, no LD_PRELOAD), so nothing but the
    # FMU's own code can run it.
    compiler, env = shutil.which("gcc") or shutil.which("cc"), shutil.which("env")
    if compiler is None or env is None:
        pytest.skip("needs a C compiler and env")
    host = tmp_path / "fmi_host"
    subprocess.run([compiler, "-O1", "-o", str(host), str(Path(__file__).with_name("fmi_host.c")),
                    f"-I{HEADERS}", "-ldl"], check=True)
    unzipped = tmp_path / "unzipped"
    zipfile.ZipFile(built["2"]).extractall(unzipped)
    description = fmpy.read_model_description(str(built["2"]))
    reference_of = {v.name: v.valueReference for v in description.modelVariables}
    experiment = description.defaultExperiment
    run = subprocess.run(
        [env, "-i", str(host),
         str(unzipped / "binaries" / "linux64" / "phact_impedance_hold_mass.so"),
         (unzipped / "resources").as_uri(), description.guid, str(experiment.stopTime),
         repr(float(experiment.stepSize)),
         *(str(reference_of[name]) for name in ("position", "sensor_force", "piston_force"))],
        capture_output=True, text=True, timeout=120,
    )
    assert run.returncode == 0, run.stderr[-2000:]
    assert "freed" in run.stderr
    rows = np.loadtxt(run.stdout.splitlines())
    result = {"time": rows[:, 0], "position": rows[:, 1], "sensor_force": rows[:, 2],
              "piston_force": rows[:, 3]}
    reference = _reference(_document(HOLD))
    _assert_agrees(result, reference, _stroke(_document(HOLD)))
    assert rows[-1, 0] == pytest.approx(1.5)


# ----- inputs, tunable parameters, state ------------------------------------------------------


@pytest.mark.slow
def test_inputs_at_another_communication_step_are_the_scenario_with_them_written_in(built):
    # 20 N pushed and v_set = 0.01 m/s from t = 0 at a 0.7 ms communication step (between RK4
    # steps: partial steps, back onto the grid), against the scenario with both in its file.
    signal = np.array([(0.0, 20.0, 0.01), (1.5, 20.0, 0.01)],
                      dtype=[("time", float), ("external_force", float),
                             ("velocity_setpoint", float)])
    result = fmpy.simulate_fmu(str(built["2"]), step_size=0.7e-3, output_interval=0.7e-3,
                               input=signal)
    document = _document(HOLD)
    document["load"]["external_force"] = "20 N"
    document["control"]["velocity_setpoint"] = "0.01 m/s"
    reference = _reference(document, record_interval="0.1 ms")
    stroke = _stroke(document)
    position = np.interp(result["time"], reference.time, reference["position"])
    assert np.max(np.abs(result["position"] - position)) <= 1e-3 * stroke
    # the push moves the rest point by F/K_x = 20 N / 4378 N/m = 4.6 mm
    unpushed = _reference(_document(HOLD))
    assert abs(result["position"][-1] - unpushed["position"][-1]) > 3e-3


@pytest.mark.slow
def test_tunable_gains_set_point_and_payload_are_the_scenario_with_them_written_in(built):
    # K_x 300 -> 450 lbf/ft, K_v 5 -> 3 lbf s/ft, x_set 0 -> 0.2 in, payload 0.32 -> 0.5 slug
    stiffness, damping = 450 * LBF_PER_FT, 3 * 4.4482216152605 / 0.3048
    mass, command = 0.5 * 14.593902937206364, 0.2 * 0.0254
    starts = {"control.stiffness": stiffness, "control.damping": damping,
              "control.command.offset": command, "load.mass": mass}
    description = fmpy.read_model_description(str(built["2"]))
    variability = {v.name: (v.causality, v.variability) for v in description.modelVariables}
    assert all(variability[name] == ("parameter", "tunable") for name in starts)
    result = fmpy.simulate_fmu(str(built["2"]), start_values=starts)
    document = _document(HOLD)
    document["control"].update(stiffness="450 lbf/ft", damping="3 lbf*s/ft",
                               command={"kind": "step", "amplitude": "0 in",
                                        "offset": "0.2 in"})
    document["load"]["mass"] = "0.5 slug"
    reference = _reference(document)
    stroke = _stroke(document)
    position = np.interp(result["time"], reference.time, reference["position"])
    assert np.max(np.abs(result["position"] - position)) <= 1e-3 * stroke
    # and it is another run: released at 1 in, it settles near x_set = 0.2 in (short of it
    # by the static error of the inner force loop's finite gain), not near 0
    untuned = _reference(_document(HOLD))
    assert abs(untuned["position"][-1]) < 1e-3
    assert 0.8 * command < result["position"][-1] < command


@pytest.mark.slow
def test_a_tunable_parameter_is_checked_as_phact_checks_it(built, capfd) -> None:
    from fmpy.fmi1 import FMICallException

    for name, value, said in (("control.force_gain", 0.0, "must be > 0"),
                              ("load.mass", -1.0, "must be >= 0"),
                              ("control.stiffness", float("nan"), "must be a finite number")):
        with pytest.raises(FMICallException):
            fmpy.simulate_fmu(str(built["2"]), start_values={name: value})
        logged = capfd.readouterr().out  # the importer's log names it, and what it must be
        assert f"{name} = " in logged and said in logged
    description = fmpy.read_model_description(str(built["2"]))
    minimum = {v.name: v.min for v in description.modelVariables}
    assert minimum["control.force_gain"] == "0.0" and minimum["load.mass"] == "0.0"
    assert minimum["control.command.offset"] is None  # any set-point


@pytest.mark.slow
@pytest.mark.parametrize("interface", ["CoSimulation", "ModelExchange"])
def test_a_run_that_leaves_its_physical_range_fails_with_the_reason(built, capfd, interface):
    # a chamber started below vacuum: the range check of post_step stops it, as phact
    # simulate's run stops, and the importer's log says why
    from fmpy.fmi1 import FMICallException

    with pytest.raises(FMICallException):
        fmpy.simulate_fmu(str(built["2"]), fmi_type=interface,
                          start_values={"state.pressure_left": -1.0e5})
    assert "the run left its physical range at t = 0 s" in capfd.readouterr().out


def _slave(fmu: Path, version: str):
    description = fmpy.read_model_description(str(fmu))
    unzipped = fmpy.extract(str(fmu))
    if version == "2":
        from fmpy.fmi2 import FMU2Slave

        slave = FMU2Slave(guid=description.guid, unzipDirectory=unzipped,
                          modelIdentifier=description.coSimulation.modelIdentifier,
                          instanceName="a")
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
    else:
        from fmpy.fmi3 import FMU3Slave

        slave = FMU3Slave(guid=description.guid, unzipDirectory=unzipped,
                          modelIdentifier=description.coSimulation.modelIdentifier,
                          instanceName="a")
        slave.instantiate()
        slave.enterInitializationMode(startTime=0.0)
        slave.exitInitializationMode()
    position = next(v.valueReference for v in description.modelVariables
                    if v.name == "position")
    return slave, position, unzipped


@pytest.mark.slow
@pytest.mark.parametrize("version", ["2", "3"])
def test_its_state_is_saved_serialized_and_restored(built, version) -> None:
    slave, position, unzipped = _slave(built[version], version)
    read = slave.getReal if version == "2" else slave.getFloat64
    get_state = slave.getFMUstate if version == "2" else slave.getFMUState
    set_state = slave.setFMUstate if version == "2" else slave.setFMUState
    free_state = slave.freeFMUstate if version == "2" else slave.freeFMUState
    serialize = slave.serializeFMUstate if version == "2" else slave.serializeFMUState
    deserialize = slave.deSerializeFMUstate if version == "2" else slave.deserializeFMUState
    try:
        time, step = 0.0, 1.37e-3  # not a multiple of the RK4 step: off the grid
        for _ in range(100):
            slave.doStep(time, step)
            time += step
        saved, mark = get_state(), time
        serialized = serialize(saved)
        first = []
        for _ in range(100):
            slave.doStep(time, step)
            time += step
            first.append(read([position])[0])
        for restore in (saved, deserialize(serialized)):
            set_state(restore)
            time, again = mark, []
            for _ in range(100):
                slave.doStep(time, step)
                time += step
                again.append(read([position])[0])
            assert again == first  # bit for bit: the same steps from the same state
        free_state(saved)
        assert abs(first[-1] - first[0]) > 1e-3  # and the mass moved meanwhile
        slave.terminate()
    finally:
        slave.freeInstance()
        shutil.rmtree(unzipped, ignore_errors=True)


@pytest.mark.slow
def test_a_parameter_tuned_between_steps_acts_from_that_step_on(built) -> None:
    # The load's own force tuned to 20 N at t = 0.5 s is the same element of the parameter
    # array as the external_force input (added to it): the two runs are one, bit for bit, and
    # the push moves the held mass by about F/K_x = 4.6 mm.
    description = fmpy.read_model_description(str(built["2"]))
    reference_of = {v.name: v.valueReference for v in description.modelVariables}
    finals = []
    for name in ("load.external_force", "external_force", None):
        slave, position, unzipped = _slave(built["2"], "2")
        try:
            time, step = 0.0, 1e-3
            while time < 1.5 - 1e-9:
                if name is not None and abs(time - 0.5) < 1e-9:
                    slave.setReal([reference_of[name]], [20.0])
                slave.doStep(time, step)
                time += step
            finals.append(slave.getReal([position])[0])
            slave.terminate()
        finally:
            slave.freeInstance()
            shutil.rmtree(unzipped, ignore_errors=True)
    tuned, pushed, untouched = finals
    assert tuned == pushed
    assert tuned - untouched == pytest.approx(20.0 / (300 * LBF_PER_FT), rel=0.1)


# ----- hostile text --------------------------------------------------------------------------


HOSTILE = 'evil"\'"""{x}\\n$(touch PWNED)`touch PWNED`;rm -rf x\n<a>&amp;é€\u0001'


@pytest.mark.slow
def test_a_hostile_scenario_name_builds_an_fmu_that_works_and_runs_nothing(tmp_path) -> None:
    # The scenario file's name and its parameter set's name are text the FMU's model
    # description and C data hold: quotes, triple quotes, backslashes, braces, a newline,
    # shell substitutions, markup, non-ASCII and a control character. Nothing of it may run
    # (no PWNED file appears) and the FMU must validate and simulate.
    folder = tmp_path / "work"
    folder.mkdir()
    parameters = (Path(__file__).resolve().parents[2] / "src/phact/parameters/sets"
                  / "thesis1983.toml").read_text()
    # (json.dumps writes a TOML basic string: its escapes are TOML's)
    parameters = parameters.replace('name = "thesis1983"', f"name = {json.dumps(HOSTILE)}", 1)
    set_file = folder / f"{HOSTILE.replace(chr(1), '')}.params.toml"
    set_file.write_text(parameters)
    document = (EXAMPLES / "closed_loop_position_step.toml").read_text()
    document = document.replace('parameters = "thesis1983"',
                                f"parameters = {json.dumps(set_file.name)}", 1)
    document = document.replace('duration = "2 s"', 'duration = "0.2 s"')
    scenario = folder / f"{HOSTILE.replace(chr(1), '')}.toml"
    scenario.write_text(document)
    assert parse_scenario(read_scenario_document(scenario), folder).simulation.actuator.name \
        == HOSTILE
    out = tmp_path / "hostile.fmu"
    cwd = Path.cwd()
    os.chdir(folder)
    try:
        _build(scenario, out)
    finally:
        os.chdir(cwd)
    assert not list(tmp_path.rglob("PWNED")) and not (cwd / "PWNED").exists()
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(out)) == []
    root = ElementTree.fromstring(zipfile.ZipFile(out).read("modelDescription.xml"))
    assert root.get("modelName") == xml_safe(scenario.stem)
    assert xml_safe(HOSTILE) in root.get("description")
    identifier = root.find("CoSimulation").get("modelIdentifier")
    assert identifier == native_identifier(scenario) and identifier.isascii()
    assert identifier.replace("_", "a").isalnum()
    result = fmpy.simulate_fmu(str(out))
    loaded = parse_scenario(read_scenario_document(scenario), folder)
    _assert_agrees(result, loaded.run(), 2.0 * loaded.simulation.actuator.half_stroke)


def test_the_escapers_produce_only_literals() -> None:
    literal = c_string(HOSTILE)
    assert literal.startswith('"') and literal.endswith('"')
    inside = literal[1:-1]
    assert all(c.isalnum() or c in " _.,:()[]+-\\" for c in inside)
    assert "\\" not in inside.replace("\\", "") and '"' not in inside and "?" not in inside
    # every backslash starts a three-digit octal escape, whose bytes are the text's UTF-8
    escaped = inside.encode().decode("unicode_escape").encode("latin-1")
    assert escaped == HOSTILE.encode("utf-8")
    assert c_double(0.1) == "0x1.999999999999ap-4" and float.fromhex(c_double(-3.5e-7)) == -3.5e-7
    for bad in (float("nan"), float("inf")):
        with pytest.raises(ValueError):
            c_double(bad)
    assert xml_safe("a\u0001b\udcffc\n") == "a\ufffdb\ufffdc\n"


# ----- bad input ------------------------------------------------------------------------------


def test_bad_choices_get_a_clear_error(tmp_path, assert_user_error, monkeypatch) -> None:
    runner = CliRunner()
    scenario = str(EXAMPLES / f"{HOLD}.toml")
    assert_user_error(runner.invoke(app, ["fmu", scenario, "-o", str(tmp_path / "a.fmu"),
                                          "--python", "--fmi-version", "3"]),
                      "FMI 2.0 only")
    monkeypatch.setenv("CC", str(tmp_path / "no-such-compiler"))
    assert_user_error(runner.invoke(app, ["fmu", scenario, "-o", str(tmp_path / "a.fmu")]),
                      "cannot be run", "apt-get install gcc")
    assert not list(tmp_path.glob("*.fmu"))
    out_of_range = runner.invoke(app, ["fmu", scenario, "--fmi-version", "4"])
    assert out_of_range.exit_code == 2 and "Traceback" not in out_of_range.output

