"""The chapter 4 commands: linearize, bode, rlocus and fit-frf, against closed-form results."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from phact.cli import app
from phact.parameters import load_linear_parameters, load_parameter_set
from phact.parameters.reference import reference_variables
from phact.units import convert

runner = CliRunner()

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
CLOSED_LOOP = EXAMPLES / "closed_loop_position_step.toml"


@pytest.fixture(scope="module")
def table4_1():
    """Table 4-I's no-damper case, SI."""
    return load_linear_parameters("thesis1983_linear", "no_damper")


def _eq_4_7(lp, frequency_hz: np.ndarray) -> np.ndarray:
    """v/I of eq. 4.7 with C_1 = 0: (G_o/(C_air M_T)) / (s^2 + (B_o/M_T) s + A_p^2/(C_air M_T))."""
    s = 2j * np.pi * frequency_hz
    mass, comp = lp.total_mass, lp.air_compliance
    return (lp.flow_gain / (comp * mass)) / (
        s**2 + lp.damping / mass * s + lp.piston_area**2 / (comp * mass)
    )


def _write_frf(path: Path, frequency_hz: np.ndarray, response: np.ndarray) -> Path:
    with path.open("w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(["frequency [Hz]", "magnitude [m/s/A]", "phase [deg]"])
        for f, h in zip(frequency_hz, response, strict=True):
            writer.writerow([f"{f:.15g}", f"{abs(h):.15g}", f"{math.degrees(np.angle(h)):.15g}"])
    return path


# ----- linearize ---------------------------------------------------------------------------------


def test_linearize_table4_1_poles_are_the_air_spring(table4_1, cli_json):
    doc = cli_json(["linearize", "thesis1983_linear", "--case", "no_damper", "--no-spool",
                    "--json"])
    assert doc["states"] == ["position", "velocity", "load_pressure"]
    assert doc["inputs"] == ["current", "external_force"]
    assert doc["outputs"] == ["position", "velocity", "sensor_force"]
    assert doc["parameters"]["flow_gain"] == pytest.approx(table4_1.flow_gain, rel=1e-12)
    poles = [complex(re, im) for re, im in doc["poles"]]
    assert len(poles) == 3
    # The free position: one pole at the origin.
    assert min(abs(p) for p in poles) == 0.0
    # With C_1 = 0 the pair's |p|^2 is the constant term of s^2 + (B_o/M_T) s + A_p^2/(C M_T).
    lp = table4_1
    omega = math.sqrt(lp.piston_area**2 / (lp.air_compliance * lp.total_mass))
    pair = [p for p in poles if abs(p) > 0.0]
    assert len(pair) == 2 and pair[0] == pair[1].conjugate()
    for p in pair:
        assert abs(p) == pytest.approx(omega, rel=1e-9)
        assert p.real == pytest.approx(-lp.damping / (2.0 * lp.total_mass), rel=1e-9)
    assert doc["closed_loop"] is None


def test_linearize_spool_adds_the_spool_pole(table4_1, cli_json):
    doc = cli_json(["linearize", "thesis1983_linear", "--json"])
    assert doc["states"][-1] == "spool_position"
    poles = [complex(re, im) for re, im in doc["poles"]]
    assert min(abs(p + 1.0 / table4_1.spool_time_constant) for p in poles) < 1e-9


def test_linearize_scenario_reports_closed_loop_poles(cli_json):
    doc = cli_json(["linearize", str(CLOSED_LOOP), "--json"])
    closed = doc["closed_loop"]
    assert closed is not None
    # The scenario's k_x = 1.7 made dimensional with thesis1983's x* and I* (eq. 3.32).
    ref = reference_variables(load_parameter_set("thesis1983"))
    gain = closed["gains"]["position_gain"]
    assert gain == pytest.approx(1.7 * ref.current / ref.position, rel=1e-12)
    assert closed["gains"]["velocity_gain"] == closed["gains"]["force_gain"] == 0.0
    # The closed-loop poles are the eigenvalues of A - b_I K c_x from the reported matrices.
    A, B, C = (np.array(doc[key]) for key in ("A", "B", "C"))
    expected = np.sort_complex(np.linalg.eigvals(A - gain * np.outer(B[:, 0], C[0])))
    got = np.sort_complex(np.array([complex(re, im) for re, im in closed["poles"]]))
    assert len(got) == 4
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9)
    assert closed["stable"] == bool(np.all(got.real < 0.0))
    # Payload from the scenario's load: mass = "thesis" (0.32 slug).
    assert doc["parameters"]["payload_mass"] == pytest.approx(convert(0.32, "slug", "kg"))


def test_linearize_actuator_set_options_reach_the_operating_point(cli_json):
    at_rest = cli_json(["linearize", "thesis1983", "--pressure", "100 psi", "--json"])
    assert "P_L = 100 psia" in at_rest["operating_point"]
    damped = cli_json(["linearize", "thesis1983", "--pressure", "100 psi",
                       "--damping-velocity", "0.88 ft/s", "--json"])
    # Eq. 5.7: the damper linearized about v_ss adds b_h = 2 c |v_ss|.
    actuator = load_parameter_set("thesis1983")
    added = 2.0 * actuator.damper_force_coefficient * convert(0.88, "ft/s", "m/s")
    difference = damped["parameters"]["damping"] - at_rest["parameters"]["damping"]
    assert difference == pytest.approx(added, rel=1e-9)


def test_linearize_prints_both_unit_systems(flat):
    result = runner.invoke(app, ["linearize", "thesis1983_linear", "--no-spool"])
    assert result.exit_code == 0, result.output
    printed = flat(result.stdout)
    for text in ("G_o", "6.6e-05 ft⁵/(s·mA)", "7 lbf·s/ft", "0.37 slug", "Open-loop poles",
                 "load_pressure", "37.18"):
        assert text in printed


# ----- rlocus ------------------------------------------------------------------------------------


def test_rlocus_critical_gain_is_routh(table4_1, cli_json):
    doc = cli_json(["rlocus", "thesis1983_linear", "--case", "no_damper", "--no-spool", "--json"])
    lp = table4_1
    # L = (G_o/(C M_T)) / (s (s^2 + (B_o/M_T) s + A_p^2/(C M_T))); Routh on
    # s^3 + a2 s^2 + a1 s + K b0: K_c = a2 a1 / b0 = B_o A_p^2 / (M_T G_o), w_c^2 = a1.
    critical = lp.damping * lp.piston_area**2 / (lp.total_mass * lp.flow_gain)
    assert doc["loop"] == "position"
    assert doc["critical_gain"] == pytest.approx(critical, rel=1e-9)
    assert doc["stable_from"] == 0.0
    omega = math.sqrt(lp.piston_area**2 / (lp.air_compliance * lp.total_mass))
    assert doc["crossing_frequency"] == pytest.approx(omega, rel=1e-9)
    assert doc["critical_gain_thesis"]["value"] == pytest.approx(
        convert(critical, "A/m", "mA/ft"), rel=1e-9
    )
    ref = reference_variables(load_parameter_set("thesis1983"))
    assert doc["critical_gain_k_x"] == pytest.approx(critical * ref.position / ref.current,
                                                     rel=1e-9)
    at_critical = next(row for row in doc["loci"] if row["gain"] == doc["critical_gain"])
    assert at_critical["stability"] == "marginal"
    assert [row["stability"] for row in doc["loci"]][-1] == "unstable"


def test_rlocus_takes_the_scenarios_gains_and_dimensionless_options(cli_json):
    ref = reference_variables(load_parameter_set("thesis1983"))
    doc = cli_json(["rlocus", str(CLOSED_LOOP), "--loop", "velocity", "--json"])
    assert doc["gains"]["position_gain"] == pytest.approx(1.7 * ref.current / ref.position)
    assert doc["loop"] == "velocity"
    given = cli_json(["rlocus", "thesis1983_linear", "--loop", "velocity", "--kx", "1.7",
                      "--kv", "0.5", "--json"])
    assert given["gains"]["position_gain"] == pytest.approx(1.7 * ref.current / ref.position)
    assert given["design_gain"] == pytest.approx(0.5 * ref.current / ref.velocity)
    assert "thesis1983" in given["references"]["from"]


def test_rlocus_plot_and_table(tmp_path, flat):
    png = tmp_path / "locus.png"
    result = runner.invoke(app, ["rlocus", "thesis1983_linear", "--no-spool", "--kx", "1.7",
                                 "--plot", str(png)])
    assert result.exit_code == 0, result.output
    assert png.read_bytes()[:4] == b"\x89PNG"
    printed = flat(result.stdout)
    for text in ("critical gain", "0.0529 A/m", "16.12 mA/ft", "(critical)", "(design)",
                 "unstable"):
        assert text in printed


# ----- bode --------------------------------------------------------------------------------------


def test_bode_matches_eq_4_7_and_writes_png(tmp_path, table4_1, cli_json):
    png = tmp_path / "bode.png"
    doc = cli_json(["bode", "thesis1983_linear", "--no-spool", "--fmin", "0.5 Hz", "--fmax",
                    "50 Hz", "--plot", str(png), "--json"])
    assert png.read_bytes()[:4] == b"\x89PNG"
    frequency = np.array(doc["frequency_hz"])
    assert len(frequency) == 12
    assert frequency[0] == pytest.approx(0.5) and frequency[-1] == pytest.approx(50.0)
    expected = _eq_4_7(table4_1, frequency)
    np.testing.assert_allclose(doc["magnitude"], np.abs(expected), rtol=1e-9)
    np.testing.assert_allclose(doc["phase_deg"], np.degrees(np.unwrap(np.angle(expected))),
                               atol=1e-7)
    np.testing.assert_allclose(doc["magnitude_db"], 20 * np.log10(np.abs(expected)), atol=1e-9)


def test_bode_angular_frequency_and_table(tmp_path, flat):
    result = runner.invoke(app, ["bode", "thesis1983_linear", "--fmin", "2 rad/s", "--fmax",
                                 "20 Hz", "--points", "3"])
    assert result.exit_code == 0, result.output
    printed = flat(result.stdout)
    # 2 rad/s is 0.3183 Hz; the thesis's units are (ft/s)/mA.
    for text in ("0.3183", "(ft/s)/mA", "(m/s)/A", "phase"):
        assert text in printed


def test_bode_overlays_data(tmp_path, table4_1, cli_json):
    frequency = np.geomspace(1.0, 20.0, 8)
    data = _write_frf(tmp_path / "frf.csv", frequency, _eq_4_7(table4_1, frequency))
    doc = cli_json(["bode", "thesis1983_linear", "--no-spool", "--data", str(data), "--plot",
                    str(tmp_path / "b.png"), "--json"])
    assert doc["data"]["rms_relative_difference"] < 1e-9
    assert (tmp_path / "b.png").is_file()


# ----- fit-frf -----------------------------------------------------------------------------------


def test_fit_frf_recovers_table4_1(tmp_path, table4_1, cli_json):
    frequency = np.geomspace(0.5, 30.0, 25)
    data = _write_frf(tmp_path / "no_damper.csv", frequency, _eq_4_7(table4_1, frequency))
    doc = cli_json(["fit-frf", str(data), "--source", "thesis1983_linear", "--case", "no_damper",
                    "--json"])
    fitted = doc["parameters"]
    assert fitted["flow_gain"]["value"] == pytest.approx(table4_1.flow_gain, rel=1e-6)
    assert fitted["damping"]["value"] == pytest.approx(table4_1.damping, rel=1e-6)
    assert fitted["leakage"] == {"value": 0.0, "std": 0.0, "unit": "m**5/(N*s)", "free": False}
    assert doc["equation"] == "4.7"
    assert doc["rms_relative_error"] < 1e-9


def test_fit_frf_table_and_plot(tmp_path, table4_1, flat):
    frequency = np.geomspace(0.5, 30.0, 12)
    data = _write_frf(tmp_path / "frf.csv", frequency, _eq_4_7(table4_1, frequency))
    png = tmp_path / "fit.png"
    result = runner.invoke(app, ["fit-frf", str(data), "--plot", str(png)])
    assert result.exit_code == 0, result.output
    assert png.read_bytes()[:4] == b"\x89PNG"
    printed = flat(result.stdout)
    for text in ("G_o (fitted)", "6.6e-05", "ft⁵/(s·mA)", "B_o (fitted)", "lbf·s/ft",
                 "C_1 (held at 0)", "37.18 rad/s", "5.917 Hz", "damping ratio", "rms"):
        assert text in printed


# ----- bad input ---------------------------------------------------------------------------------


def test_unknown_case_is_a_user_error(assert_user_error):
    result = runner.invoke(app, ["linearize", "thesis1983_linear", "--case", "nosuch"])
    assert_user_error(result, "--case", "nosuch", "no_damper")


@pytest.mark.parametrize("pressure", ["100 psx", "100 m", "100"])
def test_bad_pressure_unit_is_a_user_error(pressure, assert_user_error):
    result = runner.invoke(app, ["linearize", "thesis1983", "--pressure", pressure])
    assert_user_error(result, "--pressure", pressure)


def test_pressure_for_a_linear_set_is_a_user_error(assert_user_error):
    result = runner.invoke(app, ["bode", "thesis1983_linear", "--pressure", "100 psi"])
    assert_user_error(result, "--pressure", "linear set")


def test_csv_that_is_not_a_frequency_response_is_a_user_error(tmp_path, assert_user_error):
    bad = tmp_path / "bad.csv"
    bad.write_text("time [s],position [m]\n0,0\n1,1\n2,2\n3,3\n")
    result = runner.invoke(app, ["fit-frf", str(bad)])
    assert_user_error(result, "bad.csv")
    result = runner.invoke(app, ["bode", "thesis1983_linear", "--data", str(bad)])
    assert_user_error(result, "bad.csv")


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["--kx", "-1"], ("--kx", "-1")),
        (["--position-gain", "-3 mA/ft"], ("--position-gain",)),
        (["--velocity-gain", "3 mA/ft"], ("--velocity-gain", "velocity gain")),
        (["--kx", "1", "--position-gain", "3 mA/ft"], ("--kx", "--position-gain")),
    ],
)
def test_bad_gain_is_a_user_error(args, expected, assert_user_error):
    result = runner.invoke(app, ["rlocus", "thesis1983_linear", *args])
    assert_user_error(result, *expected)


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["linearize", "nosuch"], ("SOURCE", "nosuch", "thesis1983")),
        (["linearize", str(EXAMPLES / "immobilized_force_step.toml")], ("needs a moving ram",)),
        (["linearize", "thesis1983", "--case", "no_damper"], ("--case",)),
        (["linearize", "thesis1983", "--velocity", "0.5 ft/s", "--pressure", "100 psi"],
         ("--pressure", "--velocity")),
        (["bode", "thesis1983_linear", "--fmin", "10 Hz", "--fmax", "1 Hz"], ("--fmax",)),
        (["bode", "thesis1983_linear", "--output", "position", "--data", "x.csv"], ("--data",)),
    ],
)
def test_other_bad_input_is_a_user_error(args, expected, assert_user_error):
    assert_user_error(runner.invoke(app, args), *expected)


@pytest.mark.parametrize(
    "args",
    [
        ["linearize", "thesis1983", "--velocity", "0.5 ft/s"],
        ["bode", "thesis1983", "--output", "sensor_force", "--input", "external_force"],
        ["rlocus", "thesis1983_linear", "--loop", "force", "--no-spool"],
    ],
)
def test_json_is_one_valid_document(args, cli_json):
    doc = cli_json([*args, "--json"])
    assert isinstance(doc, dict)
    json.dumps(doc, allow_nan=False)  # no NaN or infinities: null stands for them
