"""Identification (phact identify): known parameters recovered from synthetic records with
noise, within their stated uncertainty; the fitted set written and loaded back; bad data
answered clearly; the tabulated signal that replays a record's drive."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from phact.analysis.identify import (
    RecordSetup,
    identify,
    read_time_series,
    time_series_experiment,
)
from phact.analysis.identify.records import MeasuredRecord
from phact.analysis.linear.frf_data import FrequencyResponseData
from phact.analysis.testbench.frequency_test import simulate_frequency_response
from phact.cli import app
from phact.control import OpenLoop
from phact.engine import RK4, Recording
from phact.errors import ParameterError, ScenarioError
from phact.loads import Immobilized, RigidPayload
from phact.parameters import ActuatorParameters, load_parameter_set, load_payload
from phact.scenario import parse_scenario
from phact.signals import Tabulated
from phact.simulation import InitialState, Simulation

SAMPLE = 1e-3
"""Record interval, s (1 kHz, a plain data-acquisition rate)."""

NOISE = 0.05
"""Gaussian noise added to each channel, as a fraction of that channel's standard deviation:
a 5 % noise floor, coarser than any transducer of the thesis's rig."""

CHANNELS = ("position", "velocity", "pressure_left", "pressure_right")
COLUMNS = {"position": "position_m", "velocity": "velocity_m_per_s",
           "pressure_left": "pressure_left_pa", "pressure_right": "pressure_right_pa"}


def _drive(duration: float) -> tuple[np.ndarray, np.ndarray]:
    """(times, current A): 20 ms at rest, then three sines of 2.5, 6 and 13 Hz (1.6 mA peak
    together, 16 % of rated current) that span the payload's air-spring resonance (about
    4.5 Hz: omega_n* = 76 rad/s scaled by sqrt(m / (m + M_L)), Table 3-II and 4-I)."""
    t = np.arange(0.0, duration + SAMPLE / 2, SAMPLE)
    current = 1e-3 * (0.8 * np.sin(2 * np.pi * 2.5 * t) + 0.5 * np.sin(2 * np.pi * 6 * t + 1)
                      + 0.3 * np.sin(2 * np.pi * 13 * t + 2))
    current[t < 0.02] = 0.0
    return t, current


def _record(truth: ActuatorParameters, load, duration: float, seed: int,
            channels=CHANNELS) -> tuple[np.ndarray, np.ndarray, dict, dict]:
    """(times, current, noisy channels, each channel's noise std): the truth's open-loop
    response to :func:`_drive` from rest at the null pressure, sampled at SAMPLE."""
    t, current = _drive(duration)
    run = Simulation(truth, load, OpenLoop(Tabulated(t, current)),
                     InitialState.at_null(truth)).run(t[-1], recording=Recording(SAMPLE))
    rng = np.random.default_rng(seed)
    noisy, sigma = {}, {}
    for name in channels:
        sigma[name] = NOISE * float(np.std(run[name]))
        noisy[name] = run[name] + rng.normal(0.0, sigma[name], t.size)
    return t, current, noisy, sigma


def _write(path: Path, columns: dict[str, np.ndarray]) -> Path:
    with path.open("w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(list(columns))
        for row in zip(*columns.values(), strict=True):
            writer.writerow([f"{value:.12g}" for value in row])
    return path


@pytest.fixture(scope="module")
def payload_load() -> RigidPayload:
    """The thesis's payload, 0.32 slug (Table 4-I)."""
    return RigidPayload(mass=load_payload("thesis1983").mass)


@pytest.fixture(scope="module")
def three_changed(thesis: ActuatorParameters) -> ActuatorParameters:
    """The truth: the thesis's set with viscous damping x1.5, port width x1.3 and the
    breakaway friction with the damper x1.4."""
    return thesis.with_overrides(viscous_damping=1.5 * thesis.viscous_damping,
                                 port_width=1.3 * thesis.port_width,
                                 stiction_with_damper=1.4 * thesis.stiction_with_damper)


# ----- the tabulated signal ---------------------------------------------------------------------


def test_a_tabulated_current_is_linear_between_samples_in_the_compiled_run(thesis) -> None:
    """The compiled kernel and np.interp agree to rounding, held flat past the last sample."""
    times, values = (0.0, 0.01, 0.025, 0.03), (0.0, 2e-3, -1e-3, -1e-3)
    signal = Tabulated(times, values)
    run = Simulation(thesis, Immobilized(), OpenLoop(signal), InitialState.at_null(thesis)) \
        .run(0.05, RK4(step=5e-4), Recording(interval=5e-4, channels=("current",)))
    expected = np.interp(run.time, times, values)
    assert np.max(np.abs(run["current"] - expected)) < 1e-15
    assert signal(0.0175) == pytest.approx(0.5e-3, rel=1e-12)  # halfway from 2 mA to -1 mA
    assert run["current"][-1] == -1e-3


def test_tables_of_any_length_run_in_one_batch_beside_other_signals(thesis) -> None:
    """Blocks of no fixed length are zero-padded in a batch; each run is as run alone."""
    from phact.signals import Sine
    from phact.simulation import run_batch

    initial = InitialState.at_null(thesis)
    short = Tabulated((0.0, 0.02), (0.0, 3e-3))
    long = Tabulated(np.linspace(0.0, 0.03, 40), 2e-3 * np.sin(np.linspace(0.0, 9.0, 40)))
    runs = [Simulation(thesis, Immobilized(), OpenLoop(signal), initial)
            for signal in (long, Sine(1e-3, 40.0), short)]
    solver, recording = RK4(step=2e-4), Recording(interval=1e-3)
    for alone, batched in zip([run.run(0.03, solver, recording) for run in runs],
                              run_batch(runs, 0.03, solver, recording=recording), strict=True):
        assert np.array_equal(alone["pressure_left"], batched["pressure_left"])
        assert np.array_equal(alone["current"], batched["current"])


def test_a_tabulated_signal_needs_increasing_times_and_cannot_come_from_a_scenario() -> None:
    with pytest.raises(ParameterError, match=r"times\[2\].*increase strictly"):
        Tabulated((0.0, 1.0, 1.0), (0.0, 1.0, 2.0))
    with pytest.raises(ScenarioError, match="Tabulated"):
        parse_scenario({"duration": "0.1 s", "actuator": {"parameters": "thesis1983"},
                        "load": {"kind": "immobilized"},
                        "control": {"kind": "open_loop", "current": {"kind": "tabulated"}}})


# ----- reading a record -------------------------------------------------------------------------


def test_a_record_reads_both_header_styles_in_the_units_written(tmp_path: Path) -> None:
    rows = {"time [ms]": np.arange(20.0), "current_mA": np.ones(20), "position [in]": np.ones(20),
            "velocity_ft_per_s": np.ones(20), "pressure_left_psi": np.ones(20),
            "force [lbf]": np.ones(20), "piston_force_n": np.ones(20)}
    record = read_time_series(_write(tmp_path / "units.csv", rows))
    assert record.time[1] == pytest.approx(1e-3)
    expected = {"current": 1e-3, "position": 0.0254, "velocity": 0.3048,
                "pressure_left": 6894.757, "sensor_force": 4.448222}  # exact SI definitions
    for name, value in expected.items():
        assert record.columns[name][0] == pytest.approx(value, rel=1e-6), name
    assert record.ignored == ("piston_force_n",)
    assert record.measured == ("position", "velocity", "pressure_left", "sensor_force")


# ----- identification ---------------------------------------------------------------------------


def test_three_parameters_are_recovered_within_three_sigma(thesis, three_changed,
                                                          payload_load) -> None:
    """5 % noise on position, velocity and both pressures over 1 s (1001 samples each): each
    estimate lies within 3 of its standard errors of the truth, each standard error is below
    10 % of its value, and each channel's noise is measured to within 10 % (the standard
    deviation of a 1001-sample estimate of it is 1/sqrt(2 n) = 2.2 %)."""
    t, current, noisy, sigma = _record(three_changed, payload_load, 1.0, seed=0)
    record = MeasuredRecord(t, {"current": current, **noisy}, {}, "synthetic.csv")
    experiment = time_series_experiment(record, thesis, RecordSetup(payload_load))
    names = ["viscous_damping", "port_width", "stiction_with_damper"]
    result = identify(thesis, [experiment], names)
    truth = np.array([getattr(three_changed, name) for name in names])
    assert np.all(np.abs(result.estimate - truth) < 3.0 * result.standard_error), (
        result.estimate, truth, result.standard_error)
    assert np.all(result.standard_error < 0.1 * np.abs(result.estimate))
    assert result.noise == pytest.approx([sigma[name] for name in CHANNELS], rel=0.1)
    assert result.warnings == ()
    assert np.allclose(result.correlation, result.correlation.T)
    assert np.all(np.abs(result.correlation) <= 1.0 + 1e-12)
    # The initial state is fitted too: the record starts at the null pressure, 0.8 P_s.
    pressures = result.state_estimate[1:]
    assert np.all(np.abs(pressures - 0.8 * thesis.supply_pressure)
                  < 3.0 * result.state_error[1:])


def test_parameters_the_data_cannot_tell_apart_are_named(thesis, payload_load) -> None:
    """With the damper fitted, the friction without it changes nothing (infinite variance);
    oil density and the damper valve's discharge coefficient enter only through the damper's
    c = A_h^3 rho_oil / (2 (C_do A_d)^2) (eq. 3.25), so only rho_oil / C_do^2 is seen."""
    t, current, noisy, _ = _record(thesis, payload_load, 0.5, seed=1)
    record = MeasuredRecord(t, {"current": current, **noisy}, {}, "synthetic.csv")
    experiment = time_series_experiment(record, thesis, RecordSetup(payload_load))
    result = identify(thesis, [experiment], ["oil_density", "damper_discharge_coefficient",
                                             "stiction_without_damper"], max_evaluations=10)
    text = " ".join(result.warnings)
    assert "stiction_without_damper is not identifiable from these data: they do not change " \
        "with it" in text
    assert "oil_density and damper_discharge_coefficient are not identifiable from these " \
        "data one by one" in text
    assert not np.any(np.isfinite(result.standard_error))


# ----- the command ------------------------------------------------------------------------------


def test_the_command_writes_a_set_that_loads_with_identified_sources(
    tmp_path: Path, thesis, payload_load, cli_json,
) -> None:
    """The port width x1.3 from a record in the writer's own units (mA, in, psi): the file
    written loads, holds the estimate, says where it comes from and keeps the payload."""
    truth = thesis.with_overrides(port_width=1.3 * thesis.port_width)
    t, current, noisy, sigma = _record(truth, payload_load, 0.6, seed=2,
                                       channels=("position", "pressure_left"))
    data = _write(tmp_path / "run.csv", {
        "time [s]": t, "current [mA]": current * 1e3, "position [in]": noisy["position"] / 0.0254,
        "pressure_left_psi": noisy["pressure_left"] / 6894.757293168361,
    })
    out = tmp_path / "fitted.toml"
    doc = cli_json(["identify", "thesis1983", str(data), "--free", "port_width",
                    "--out", str(out), "--load", "payload:thesis", "--json",
                    "--noise", f"position={sigma['position'] * 1e3} mm"])
    (entry,) = doc["parameters"]
    # The noise given is the noise added: the fit leaves it, rms / scale 1 (to 10 %, as the
    # standard deviation of 601 samples' scatter is 3 %); the pressure's is measured.
    position, pressure = doc["channels"]
    assert position["rms_over_scale"] == pytest.approx(1.0, abs=0.1)
    assert pressure["noise"] == pytest.approx(sigma["pressure_left"], rel=0.1)
    assert abs(entry["estimate"] - truth.port_width) < 3.0 * entry["standard_error"]
    assert entry["standard_error"] < 0.1 * entry["estimate"]
    assert entry["set_unit"] == "ft"
    assert entry["estimate_in_set_unit"] == pytest.approx(entry["estimate"] / 0.3048, rel=1e-12)
    fitted = load_parameter_set(out)
    assert fitted.port_width == pytest.approx(entry["estimate"], rel=1e-8)  # 9 figures written
    assert fitted.viscous_damping == pytest.approx(thesis.viscous_damping, rel=1e-8)
    source = fitted.sources["port_width"]
    assert source.startswith("identified from run.csv (phact identify, ")
    assert source.endswith("m (1 sigma)") and "+- " in source
    assert load_payload(out).mass == pytest.approx(load_payload("thesis1983").mass, rel=1e-8)


def test_a_part_key_is_fitted_from_a_starting_value_and_written_in_its_table(
    tmp_path: Path, thesis, payload_load, cli_json,
) -> None:
    """An underlapped spool, 0.001 in of underlap at each edge, from a start of half that:
    the underlap's null flow shows in the chamber pressures (3 sigma, sigma < 10 %)."""
    from phact.valves import SpoolValve

    truth = thesis.with_parts(valve=SpoolValve(underlap=0.0254e-3))
    t, current, noisy, _ = _record(truth, payload_load, 0.5, seed=5)
    data = _write(tmp_path / "underlap.csv", {"time_s": t, "current_A": current,
                                              **{COLUMNS[n]: noisy[n] for n in CHANNELS}})
    out = tmp_path / "fitted.toml"
    doc = cli_json(["identify", "thesis1983", str(data), "--free", "valve.underlap", "--start",
                    "valve.underlap=0.0005 in", "--load", "payload:thesis", "--out", str(out),
                    "--json"])
    (entry,) = doc["parameters"]
    assert entry["start"] == pytest.approx(0.0127e-3, rel=1e-12)
    assert abs(entry["estimate"] - 0.0254e-3) < 3.0 * entry["standard_error"]
    assert entry["standard_error"] < 0.1 * entry["estimate"]
    fitted = load_parameter_set(out)
    assert fitted.valve.underlap == pytest.approx(entry["estimate"], rel=1e-8)
    assert fitted.sources["valve.underlap"].startswith("identified from underlap.csv")


def test_an_immobilized_ram_is_fitted_from_its_pressures_and_force(thesis, tmp_path,
                                                                   cli_json) -> None:
    """The ram clamped (Fig. 3-12's test), the leakage past the piston x3: the chamber
    pressures and the held force of a 0.5 s record driven by a 2 mA sine (enough for the
    piston force, +-117 N, to exceed the 31 N stiction that holds a stuck ram, so that the
    load cell reads something) give it back, from a start of no leakage at all (on the
    bound: started 1 % of the schema's example inside it); the record's constant position is
    not a channel of a clamped ram."""
    truth = thesis.with_overrides(leakage_coefficient=3.0 * thesis.leakage_coefficient)
    t = np.arange(0.0, 0.5 + SAMPLE / 2, SAMPLE)
    current = 2e-3 * np.sin(2 * np.pi * 3.0 * t)
    run = Simulation(truth, Immobilized(), OpenLoop(Tabulated(t, current)),
                     InitialState.at_null(truth)).run(t[-1], recording=Recording(SAMPLE))
    rng = np.random.default_rng(6)
    columns = {"time_s": t, "current_A": current, "position_m": run["position"]}
    for name, column in (("pressure_left", "pressure_left_pa"),
                         ("pressure_right", "pressure_right_pa"), ("sensor_force", "force_n")):
        columns[column] = run[name] + rng.normal(0.0, NOISE * np.std(run[name]), t.size)
    data = _write(tmp_path / "clamped.csv", columns)
    doc = cli_json(["identify", "thesis1983", str(data), "--free", "leakage_coefficient",
                    "--start", "leakage_coefficient=0 ft**5/(lbf*s)", "--load", "immobilized",
                    "--out", str(tmp_path / "f.toml"), "--json"])
    (entry,) = doc["parameters"]
    assert abs(entry["estimate"] - truth.leakage_coefficient) < 3.0 * entry["standard_error"]
    assert entry["standard_error"] < 0.1 * entry["estimate"]
    assert [c["channel"] for c in doc["channels"]] == [
        "clamped.csv: pressure_left", "clamped.csv: pressure_right", "clamped.csv: sensor_force"]


def test_a_frequency_response_gives_the_port_width(tmp_path: Path, thesis, payload_load,
                                                   cli_json) -> None:
    """The non-linear model's v/I at 2-10 Hz and 2 mA with the port width x1.3, scattered by
    2 % in magnitude and 1 deg in phase: the sine test fitted recovers it within 3 sigma.
    (Above about 11 Hz static friction halts the ram at this amplitude, as the thesis found
    above 20 Hz on its rig, Section 4.3.)"""
    truth = thesis.with_overrides(port_width=1.3 * thesis.port_width)
    frequency = np.array([2.0, 3.0, 4.5, 6.0, 8.0, 10.0])
    simulated = simulate_frequency_response(truth, payload_load, frequency, 2e-3)
    rng = np.random.default_rng(3)
    scatter = rng.normal(0.0, 0.02, frequency.size) + 1j * rng.normal(0.0, math.radians(1.0),
                                                                       frequency.size)
    data = FrequencyResponseData(frequency, simulated.response * np.exp(scatter))
    path = data.to_csv(tmp_path / "frf.csv")
    doc = cli_json(["identify", "thesis1983", str(path), "--free", "port_width", "--amplitude",
                    "2 mA", "--load", "payload:thesis", "--out", str(tmp_path / "f.toml"),
                    "--json"])
    (entry,) = doc["parameters"]
    assert abs(entry["estimate"] - truth.port_width) < 3.0 * entry["standard_error"]
    assert entry["standard_error"] < 0.1 * entry["estimate"]
    assert [c["channel"] for c in doc["channels"]] == ["frf: log_magnitude", "frf: phase"]


def test_a_scenario_gives_the_load_and_controller_whose_command_the_record_replays(
    tmp_path: Path, thesis, payload_load, cli_json,
) -> None:
    """A closed position loop (k_x = 1.7, examples/closed_loop_position_step.toml) driven by
    a recorded command of steps; the viscous damping x1.5 recovered from position alone."""
    from phact.control import PositionFeedback

    truth = thesis.with_overrides(viscous_damping=1.5 * thesis.viscous_damping)
    t = np.arange(0.0, 0.8 + SAMPLE / 2, SAMPLE)
    command = np.where(t < 0.02, 0.0, 0.014) - np.where(t < 0.4, 0.0, 0.021)
    scenario = tmp_path / "loop.toml"
    scenario.write_text('duration = "1 s"\n[actuator]\nparameters = "thesis1983"\n'
                        '[load]\nkind = "mass"\nmass = "thesis"\n'
                        '[control]\nkind = "position"\nkx = 1.7\ncommand = "0 in"\n')
    gain = parse_scenario({"duration": "1 s", "actuator": {"parameters": "thesis1983"},
                           "load": {"kind": "mass", "mass": "thesis"},
                           "control": {"kind": "position", "kx": 1.7, "command": "0 in"}}
                          ).simulation.controller.gain
    run = Simulation(truth, payload_load, PositionFeedback(Tabulated(t, command), gain=gain),
                     InitialState.at_null(truth)).run(t[-1], recording=Recording(SAMPLE))
    rng = np.random.default_rng(4)
    position = run["position"] + rng.normal(0.0, NOISE * np.std(run["position"]), t.size)
    data = _write(tmp_path / "loop.csv", {"time_s": t, "command_m": command,
                                          "position_m": position})
    doc = cli_json(["identify", "thesis1983", str(data), "--free", "viscous_damping",
                    "--scenario", str(scenario), "--out", str(tmp_path / "f.toml"), "--json"])
    (entry,) = doc["parameters"]
    assert abs(entry["estimate"] - truth.viscous_damping) < 3.0 * entry["standard_error"]
    assert entry["standard_error"] < 0.1 * entry["estimate"]


# ----- bad input --------------------------------------------------------------------------------


def _rows(n: int = 30, **changes) -> dict[str, list]:
    columns = {"time_s": [i * 1e-3 for i in range(n)],
               "current_mA": [math.sin(i / 3.0) for i in range(n)],
               "position_m": [1e-4 * i for i in range(n)]}
    columns.update(changes)
    return columns


BAD = {
    "unknown name": ({}, ["--free", "viscous_dampng"], "did you mean 'viscous_damping'"),
    "a switch": ({}, ["--free", "damper_installed"], "is a switch"),
    "a part key at zero": ({}, ["--free", "valve.underlap"], "--start valve.underlap=VALUE"),
    "a part key unknown": ({}, ["--free", "valve.underlapp"],
                           "its keys: valve.underlap, valve.pilot_pressure"),
    "no time column": ({"time_s": None}, [], "no time column"),
    "too short": ({"n": 12}, [], "need at least 20"),
    "no excitation": ({"current_mA": [2.0] * 30}, [], "the drive is constant"),
    "NaN": ({"position_m": [*([1e-4] * 29), "nan"]}, [], "no NaN"),
    "time going back": ({"time_s": [*(i * 1e-3 for i in range(29)), 0.01]}, [],
                        "time must increase strictly"),
    "unit not read": ({"position_m": None, "position [blorps]": [1.0] * 30}, [],
                      "cannot read the unit 'blorps'"),
    "no load": ({}, ["--load", None], "--load"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_input_is_a_clear_error(case: str, tmp_path: Path, assert_user_error) -> None:
    changes, options, expected = BAD[case]
    changes = dict(changes)
    columns = _rows(changes.pop("n", 30))
    for name, values in changes.items():
        if values is None:
            columns.pop(name)
        else:
            columns[name] = values
    path = tmp_path / "bad.csv"
    with path.open("w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(list(columns))
        writer.writerows(zip(*columns.values(), strict=True))
    arguments = {"--free": "viscous_damping", "--load": "payload:thesis"}
    for option, value in zip(options[::2], options[1::2], strict=True):
        arguments[option] = value
    command = ["identify", "thesis1983", str(path), "--out", str(tmp_path / "f.toml")]
    for option, value in arguments.items():
        if value is not None:
            command += [option, value]
    result = CliRunner().invoke(app, command)
    assert_user_error(result, expected)


def test_a_frequency_response_needs_its_amplitude(tmp_path: Path, assert_user_error) -> None:
    data = FrequencyResponseData(np.array([2.0, 3.0, 5.0, 8.0]), np.full(4, 100.0 + 0j))
    path = data.to_csv(tmp_path / "frf.csv")
    result = CliRunner().invoke(app, ["identify", "thesis1983", str(path), "--free",
                                      "port_width", "--load", "payload:thesis", "--out",
                                      str(tmp_path / "f.toml")])
    assert_user_error(result, "--amplitude", "the current amplitude it was measured at")
