"""The page's exports: the run shown as a scenario file, the tuned set as a parameter file.

Each is loaded back the way a user would (``phact simulate``, ``phact parameters``,
``load_scenario``, ``load_parameter_set``): the scenario runs the page's very run, sample for
sample, and the set carries the page's supply pressure and damper with sources saying so.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from typer.testing import CliRunner

from phact.app import SCENARIOS, evaluate, load_page_set, read_uploaded_set, scenario_settings
from phact.app.export import TUNED_SOURCE, parameter_set_export, scenario_export
from phact.cli import app
from phact.parameters import load_parameter_set, load_payload
from phact.parameters.export import parameter_set_toml
from phact.scenario import load_scenario
from phact.units import convert

runner = CliRunner()


@pytest.fixture(scope="module")
def thesis_set():
    return load_page_set("thesis1983")


def _tuned(page_set, name: str):
    """The scenario's own setting at 100 psia with the damper fitted at 0.6 of its opening:
    every field the page can change, changed."""
    return dataclasses.replace(scenario_settings(name, convert(100.0, "psi", "Pa")),
                               damper_installed=True, damper_opening=0.6)


@pytest.mark.parametrize("name", [n for n in SCENARIOS if n != "step force"])
def test_the_exported_scenario_runs_the_run_shown(name, thesis_set, tmp_path):
    settings = _tuned(thesis_set, name)
    outcome = evaluate(thesis_set, settings)
    filename, text = scenario_export(thesis_set, settings, shipped=True)
    assert filename == f"{name.replace(' ', '_')}.toml"
    path = tmp_path / filename
    path.write_text(text)
    run = load_scenario(path).run()
    # The same Simulation, every value written in SI to 17 figures: the same samples.
    np.testing.assert_array_equal(np.asarray(run.time), outcome.time)
    np.testing.assert_array_equal(np.asarray(run["position"]), outcome.position)
    np.testing.assert_array_equal(np.asarray(run["sensor_force"]), outcome.sensor_force)


def test_the_exported_step_force_is_the_tests_run(thesis_set, tmp_path):
    # The page's step-force run is the impedance test's batch record (every second step);
    # the file runs the same Simulation at the scenario's own step and recording, which
    # differ by a fraction of the step: within 0.1 % of the peak deflection.
    settings = _tuned(thesis_set, "step force")
    outcome = evaluate(thesis_set, settings)
    filename, text = scenario_export(thesis_set, settings, shipped=True)
    (tmp_path / filename).write_text(text)
    result = runner.invoke(app, ["simulate", str(tmp_path / filename), "--out",
                                 str(tmp_path / "run.csv")])
    assert result.exit_code == 0, result.output
    run = load_scenario(tmp_path / filename).run()
    again = np.interp(outcome.time, np.asarray(run.time), np.asarray(run["position"]))
    peak = np.max(np.abs(outcome.position))
    assert np.max(np.abs(again - outcome.position)) < 1e-3 * peak


def test_the_exported_parameter_set_carries_the_tuned_settings(thesis_set, tmp_path):
    settings = _tuned(thesis_set, "hold a mass")
    filename, text = parameter_set_export(thesis_set, settings)
    assert filename == "thesis1983_tuned.toml"
    path = tmp_path / filename
    path.write_text(text)
    result = runner.invoke(app, ["parameters", str(path)])
    assert result.exit_code == 0, result.output
    tuned = load_parameter_set(path)
    assert tuned.name == "thesis1983_tuned"  # named after its file
    assert tuned.supply_pressure == pytest.approx(settings.supply_pressure, rel=1e-9)
    # P_av and rho_av keep their fractions of the supply (Table 3-IV's p_av, r_rho).
    ratio = settings.supply_pressure / thesis_set.actuator.supply_pressure
    assert tuned.average_pressure == pytest.approx(
        thesis_set.actuator.average_pressure * ratio, rel=1e-8)
    assert tuned.damper_installed and tuned.damper_opening == pytest.approx(0.6)
    said = TUNED_SOURCE.format(label="thesis1983")
    assert tuned.sources["supply_pressure"] == said
    assert tuned.sources["damper_opening"] == said
    assert tuned.sources["piston_area"] == thesis_set.actuator.sources["piston_area"]
    assert load_payload(path).mass == pytest.approx(thesis_set.payload.mass, rel=1e-8)
    # The tuned set on the page is the page's setting: the same reached stiffness.
    page = evaluate(thesis_set, settings)
    again = evaluate(read_uploaded_set(text.encode(), filename), dataclasses.replace(
        settings, supply_pressure=tuned.supply_pressure))
    assert again.measurement.static_stiffness == pytest.approx(
        page.measurement.static_stiffness, rel=1e-6)


def test_an_uploaded_sets_scenario_names_its_file(tmp_path):
    text = parameter_set_toml(load_parameter_set("thesis1983"), load_payload("thesis1983"))
    uploaded = read_uploaded_set(text.encode(), "my actuator.toml")
    settings = _tuned(uploaded, "hold a mass")
    filename, scenario = scenario_export(uploaded, settings, shipped=False)
    assert 'parameters = "my_actuator.toml"' in scenario
    (tmp_path / "my_actuator.toml").write_text(text)
    (tmp_path / filename).write_text(scenario)
    run = load_scenario(tmp_path / filename).run()
    np.testing.assert_array_equal(np.asarray(run["position"]),
                                  evaluate(uploaded, settings).position)
