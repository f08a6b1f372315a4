"""Fitting eqs. 4.6/4.7 to frequency responses (sec. 4.3, Table 4-I), and the response CSV."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from phact.analysis.linear.frf_data import (
    CSV_HEADER,
    FrequencyResponseData,
    read_frequency_response,
)
from phact.analysis.linear.frf_fit import FrequencyResponseFit, fit_velocity_response
from phact.errors import ParameterError
from phact.units import convert

# Table 4-I, converted to SI.
AREA = convert(7.5e-3, "ft**2", "m**2")
MASS = convert(0.37, "slug", "kg")
COMPLIANCE = convert(1.1e-7, "ft**5/lbf", "m**5/N")
SPOOL = 8.0e-3  # s
KNOWN = {"piston_area": AREA, "total_mass": MASS, "air_compliance": COMPLIANCE}
# (G_o [ft^5/(s mA)], B_o [lbf s/ft]) for no damper, a_d = 1.0 and a_d = 0.63.
TABLE_4_I = {"no damper": (6.6e-5, 7.0), "a_d = 1.0": (5.3e-5, 11.8), "a_d = 0.63": (4.9e-5, 16.7)}


def si_case(name: str) -> tuple[float, float]:
    """(G_o [m^5/(s A)], B_o [N s/m]) of one Table 4-I column."""
    flow_gain, damping = TABLE_4_I[name]
    return convert(flow_gain, "ft**5/(s*mA)", "m**5/(s*A)"), convert(damping, "lbf*s/ft", "N*s/m")


G_O, B_O = si_case("no damper")
# C_1 chosen so that C_1 B_o = 0.1 A_p^2 (the brief): leakage a tenth of the air stiffness term.
# Then C_1/C_air = 7.3 1/s against B_o/M_T = 18.9 1/s, well clear of the mirror line.
LEAKAGE = 0.1 * AREA**2 / B_O
# ~30 log-spaced points over 0.5-30 Hz: the band of Figs. 4-3 to 4-5.
FREQUENCY = np.geomspace(0.5, 30.0, 30)
NOISE = 0.02  # rms relative complex noise


def eq_4_6(frequency, flow_gain, damping, leakage=0.0, spool=None):
    """v/I written out as printed in the thesis: eq. 4.7, or eq. 4.6 with ``spool`` = T."""
    s = 2j * np.pi * np.asarray(frequency)
    stiffness = (leakage * damping + AREA**2) / (COMPLIANCE * MASS)
    if spool is None:
        gain = flow_gain / (COMPLIANCE * MASS)
        return gain / (s**2 + (leakage / COMPLIANCE + damping / MASS) * s + stiffness)
    gain = flow_gain / (spool * COMPLIANCE * MASS)
    rate = leakage / COMPLIANCE + damping / MASS
    return gain / (s**3 + (1 / spool + rate) * s**2 + (rate / spool + stiffness) * s
                   + stiffness / spool)


def noisy(response: np.ndarray, seed: int) -> np.ndarray:
    """``response`` with 2 % rms complex Gaussian relative noise (1.41 % in each part)."""
    rng = np.random.default_rng(seed)
    noise = rng.standard_normal(response.size) + 1j * rng.standard_normal(response.size)
    return response * (1.0 + NOISE * noise / np.sqrt(2.0))


def fit(response, **options) -> FrequencyResponseFit:
    return fit_velocity_response(FrequencyResponseData(FREQUENCY, response), **KNOWN, **options)


def z_scores(result: FrequencyResponseFit, truth: dict[str, float]) -> dict[str, float]:
    return {
        name: (getattr(result, name) - value) / getattr(result, f"{name}_std")
        for name, value in truth.items()
    }


# --- noise-free data: the truth back -------------------------------------------------------

# A noise-free response is fitted exactly: the linear start already solves it and the
# least-squares polish stops at round-off, so 1e-6 relative is a loose bound (~1e-15 is seen).
EXACT = 1e-6


@pytest.mark.parametrize("case", TABLE_4_I)
def test_noise_free_second_order_gives_table_4_i(case):
    flow_gain, damping = si_case(case)
    result = fit(eq_4_6(FREQUENCY, flow_gain, damping))
    assert result.order == 2
    assert result.free_parameters == ("flow_gain", "damping")
    assert result.flow_gain == pytest.approx(flow_gain, rel=EXACT)
    assert result.damping == pytest.approx(damping, rel=EXACT)
    assert result.leakage == 0.0 and result.leakage_std == 0.0  # held, as in Table 4-I


def test_noise_free_third_order_with_known_spool_gives_truth():
    result = fit(eq_4_6(FREQUENCY, G_O, B_O, spool=SPOOL), spool_time_constant=SPOOL)
    assert result.order == 3
    assert result.flow_gain == pytest.approx(G_O, rel=EXACT)
    assert result.damping == pytest.approx(B_O, rel=EXACT)
    # The spool pole is held at -1/T = -125 rad/s exactly.
    assert result.poles[-1] == pytest.approx(-1.0 / SPOOL, rel=1e-12)


def test_noise_free_leakage_is_recovered():
    result = fit(eq_4_6(FREQUENCY, G_O, B_O, LEAKAGE), fit_leakage=True)
    assert result.free_parameters == ("flow_gain", "damping", "leakage")
    assert result.flow_gain == pytest.approx(G_O, rel=EXACT)
    assert result.damping == pytest.approx(B_O, rel=EXACT)
    assert result.leakage == pytest.approx(LEAKAGE, rel=EXACT)


def test_noise_free_leakage_with_spool_is_recovered():
    response = eq_4_6(FREQUENCY, G_O, B_O, LEAKAGE, spool=SPOOL)
    result = fit(response, fit_leakage=True, spool_time_constant=SPOOL)
    assert [result.flow_gain, result.damping, result.leakage] == pytest.approx(
        [G_O, B_O, LEAKAGE], rel=EXACT
    )


@settings(max_examples=30, deadline=None)
@given(
    gain_factor=st.floats(0.3, 3.0),
    damping_factor=st.floats(0.3, 3.0),
)
def test_noise_free_recovery_across_parameters(gain_factor, damping_factor):
    # From a third to three times each Table 4-I value: damping ratios 0.08 to 0.76.
    flow_gain, damping = G_O * gain_factor, B_O * damping_factor
    result = fit(eq_4_6(FREQUENCY, flow_gain, damping))
    assert result.flow_gain == pytest.approx(flow_gain, rel=EXACT)
    assert result.damping == pytest.approx(damping, rel=EXACT)


# --- noisy data: honest standard errors ---------------------------------------------------


@pytest.mark.parametrize("case", TABLE_4_I)
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_noisy_fit_within_three_standard_errors(case, seed):
    flow_gain, damping = si_case(case)
    result = fit(noisy(eq_4_6(FREQUENCY, flow_gain, damping), seed))
    # A correct estimate and standard error put the truth within 3 sigma 99.7 % of the time.
    for z in z_scores(result, {"flow_gain": flow_gain, "damping": damping}).values():
        assert abs(z) < 3.0
    # The residual is the noise itself: its rms is 2 % (times sqrt(58/60) for the 2 fitted
    # parameters), and with 58 degrees of freedom its relative spread is 1/sqrt(2 * 58) = 9 %,
    # so 1.5 %..2.5 % is about +-2.7 spreads.
    assert 0.015 < result.rms_relative_error < 0.025


def test_noisy_leakage_fit_within_three_standard_errors():
    truth = {"flow_gain": G_O, "damping": B_O, "leakage": LEAKAGE}
    result = fit(noisy(eq_4_6(FREQUENCY, G_O, B_O, LEAKAGE), seed=4), fit_leakage=True)
    assert all(abs(z) < 3.0 for z in z_scores(result, truth).values())
    # The leakage is found, not lost in the noise: its standard error is a fraction of it.
    assert result.leakage > 3.0 * result.leakage_std


@pytest.mark.parametrize(
    ("fit_leakage", "leakage", "spool"),
    [(False, 0.0, None), (False, 0.0, SPOOL), (True, LEAKAGE, None)],
)
def test_standard_errors_are_honest(fit_leakage, leakage, spool):
    # Over 50 seeds a correct 1-sigma interval holds the truth 68 % of the time; the
    # binomial spread of that count is sqrt(50 * 0.68 * 0.32) = 3.3 seeds (6.6 %), so
    # 50 %..85 % is about +-2.6 spreads: a failure means the errors are wrong, not bad luck.
    truth = {"flow_gain": G_O, "damping": B_O} | ({"leakage": leakage} if fit_leakage else {})
    clean = eq_4_6(FREQUENCY, G_O, B_O, leakage, spool=spool)
    inside = {name: 0 for name in truth}
    seeds = range(100, 150)
    for seed in seeds:
        result = fit(noisy(clean, seed), fit_leakage=fit_leakage, spool_time_constant=spool)
        for name, z in z_scores(result, truth).items():
            inside[name] += abs(z) < 1.0
    for name, count in inside.items():
        assert 0.50 <= count / len(seeds) <= 0.85, name


def test_weights_zero_drops_a_point():
    response = eq_4_6(FREQUENCY, G_O, B_O)
    spoiled = response.copy()
    spoiled[5] *= 10.0  # a wild point
    weights = np.ones(FREQUENCY.size)
    weights[5] = 0.0
    result = fit(spoiled, weights=weights)
    # With the wild point weighted out the rest is noise-free: the truth to EXACT.
    assert result.flow_gain == pytest.approx(G_O, rel=EXACT)
    assert result.points == FREQUENCY.size - 1


# --- poles, transfer function, dictionary ---------------------------------------------------


def test_poles_are_roots_of_the_printed_denominator():
    result = fit(eq_4_6(FREQUENCY, G_O, B_O, LEAKAGE, spool=SPOOL), fit_leakage=True,
                 spool_time_constant=SPOOL)
    g, b, c1 = result.flow_gain, result.damping, result.leakage
    rate = c1 / COMPLIANCE + b / MASS
    stiffness = (c1 * b + AREA**2) / (COMPLIANCE * MASS)
    # Eq. 4.6's denominator, term by term as printed.
    printed = [1.0, 1 / SPOOL + rate, rate / SPOOL + stiffness, stiffness / SPOOL]
    expected = np.sort_complex(np.roots(printed))
    # np.roots of a cubic with roots of size ~40-125 rad/s is good to ~1e-12 relative.
    assert np.sort_complex(result.poles) == pytest.approx(expected, rel=1e-9)
    assert np.sort_complex(result.transfer_function().poles()) == pytest.approx(expected,
                                                                                rel=1e-9)
    assert result.transfer_function().num[0][0][0] == pytest.approx(
        g / (SPOOL * COMPLIANCE * MASS), rel=1e-12
    )


def test_second_order_pair_matches_table_4_i():
    result = fit(eq_4_6(FREQUENCY, G_O, B_O))
    # omega_n^2 = A_p^2/(C_air M_T) with C_1 = 0 (eq. 4.7): 37.2 rad/s (5.9 Hz) for Table 4-I.
    assert result.natural_frequency == pytest.approx(AREA / np.sqrt(COMPLIANCE * MASS), rel=1e-9)
    # zeta = (B_o/M_T) / (2 omega_n).
    expected_zeta = B_O / MASS / (2.0 * result.natural_frequency)
    assert result.damping_ratio == pytest.approx(expected_zeta, rel=1e-6)
    assert np.abs(result.poles) == pytest.approx([result.natural_frequency] * 2, rel=1e-9)


def test_damper_moves_the_poles_left():
    # Fig. 4-6: more hydraulic damping, larger B_o, poles further into the left half plane.
    real_parts = [fit(eq_4_6(FREQUENCY, *si_case(case))).poles[0].real for case in TABLE_4_I]
    assert real_parts[0] > real_parts[1] > real_parts[2]


def test_model_response_and_transfer_function_agree_with_the_data():
    response = eq_4_6(FREQUENCY, G_O, B_O, spool=SPOOL)
    result = fit(response, spool_time_constant=SPOOL)
    assert result.response(FREQUENCY) == pytest.approx(response, rel=EXACT)
    system = result.transfer_function()
    assert system.input_labels == ["current"] and system.output_labels == ["velocity"]
    assert system(2j * np.pi * FREQUENCY) == pytest.approx(response, rel=EXACT)


def test_as_dict_is_json_ready_si():
    result = fit(noisy(eq_4_6(FREQUENCY, G_O, B_O, LEAKAGE), seed=5), fit_leakage=True)
    text = json.dumps(result.as_dict(), allow_nan=False)  # refuses NaN and inf
    back = json.loads(text)
    assert back["parameters"]["damping"]["unit"] == "N*s/m"
    assert back["parameters"]["flow_gain"]["value"] == result.flow_gain
    assert back["poles"]["value"][0] == [result.poles[0].real, result.poles[0].imag]
    assert np.array(back["covariance"]["matrix"]).shape == (3, 3)
    assert back["equation"] == "4.7"


# --- impossible fits -----------------------------------------------------------------------


def test_wrong_sign_raises():
    with pytest.raises(ParameterError, match="G_o must be > 0"):
        fit(-eq_4_6(FREQUENCY, G_O, B_O))


def test_too_few_weighted_points_raises():
    weights = np.zeros(FREQUENCY.size)
    weights[:2] = 1.0  # two points for two parameters: nothing left to judge the fit by
    with pytest.raises(ParameterError, match="weights"):
        fit(eq_4_6(FREQUENCY, G_O, B_O), weights=weights)


def test_mirror_line_leakage_raises():
    # C_1/C_air = B_o/M_T: the two rates are interchangeable and the Jacobian is singular.
    leakage = B_O / MASS * COMPLIANCE
    with pytest.raises(ParameterError, match="cannot tell"):
        fit(eq_4_6(FREQUENCY, G_O, B_O, leakage), fit_leakage=True)


@pytest.mark.parametrize(
    ("option", "value"),
    [("piston_area", 0.0), ("total_mass", -1.0), ("air_compliance", float("nan")),
     ("spool_time_constant", 0.0)],
)
def test_bad_known_value_raises(option, value):
    options = KNOWN | {option: value}
    data = FrequencyResponseData(FREQUENCY, eq_4_6(FREQUENCY, G_O, B_O))
    with pytest.raises(ParameterError, match=option):
        fit_velocity_response(data, **options)


# --- the data class ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("frequency", "response", "field"),
    [
        ([1.0, 2.0, np.nan, 4.0], [1.0] * 4, "frequency[2]"),
        ([1.0, 0.0, 3.0, 4.0], [1.0] * 4, "frequency[1]"),
        ([1.0, 2.0, 2.0, 4.0], [1.0] * 4, "appears more than once"),
        ([1.0, 2.0, 3.0], [1.0] * 3, "at least 4"),
        ([1.0, 2.0, 3.0, 4.0], [1.0] * 3, "one value per frequency"),
        ([1.0, 2.0, 3.0, 4.0], [1.0, 0.0, 1.0, 1.0], "response[1]"),
        ([1.0, 2.0, 3.0, 4.0], [1.0, np.inf, 1.0, 1.0], "response[1]"),
    ],
)
def test_bad_data_raises(frequency, response, field):
    with pytest.raises(ParameterError, match=field.replace("[", r"\[").replace("]", r"\]")):
        FrequencyResponseData(np.array(frequency), np.array(response))


def test_data_sorted_and_phase_unwrapped():
    frequency = np.geomspace(0.5, 100.0, 40)
    data = FrequencyResponseData(frequency[::-1], eq_4_6(frequency, G_O, B_O, spool=SPOOL)[::-1])
    assert np.all(np.diff(data.frequency) > 0.0)
    phase = data.phase_deg()
    # Eq. 4.6 runs from 0 deg towards -270 deg; by 100 Hz it is past -180 deg, which an
    # unwrapped phase shows as a continuous fall.
    assert np.all(np.diff(phase) < 0.0)
    assert -270.0 < phase[-1] < -180.0
    assert data.magnitude() == pytest.approx(np.abs(data.response))


# --- CSV -----------------------------------------------------------------------------------

# Files are written with 12 significant figures; converting magnitude/phase back to a complex
# number keeps the error near 1e-12 relative, so 1e-10 is safe.
CSV_REL = 1e-10
FT_S_MA = convert(1.0, "m/s/A", "ft/s/mA")  # one (m/s)/A is 3.28e-3 ft/s/mA


@pytest.fixture
def data() -> FrequencyResponseData:
    return FrequencyResponseData(FREQUENCY, eq_4_6(FREQUENCY, G_O, B_O, spool=SPOOL), "test")


def write(path: Path, header: list[str], columns: list[np.ndarray]) -> Path:
    rows = zip(*columns, strict=True)
    lines = [",".join(header)] + [",".join(repr(float(v)) for v in row) for row in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_csv_round_trip(tmp_path, data):
    path = data.to_csv(tmp_path / "frf.csv")
    assert path.read_text().splitlines()[0] == ",".join(CSV_HEADER)
    back = read_frequency_response(path)
    assert back.label == "frf"
    assert back.frequency == pytest.approx(data.frequency, rel=CSV_REL)
    assert back.response == pytest.approx(data.response, rel=CSV_REL)


def test_csv_real_imag_in_foot_pound_units_and_rad_per_s(tmp_path, data):
    path = write(
        tmp_path / "fp.csv",
        ["frequency [rad/s]", "real [ft/s/mA]", "imag [ft/s/mA]"],
        [2 * np.pi * data.frequency, data.response.real * FT_S_MA,
         data.response.imag * FT_S_MA],
    )
    back = read_frequency_response(path)
    assert back.frequency == pytest.approx(data.frequency, rel=CSV_REL)
    assert back.response == pytest.approx(data.response, rel=CSV_REL)


@pytest.mark.parametrize(
    ("magnitude_column", "to_column"),
    [
        ("magnitude [dB]", lambda m: 20 * np.log10(m)),
        ("magnitude [dB re ft/s/mA]", lambda m: 20 * np.log10(FT_S_MA * m)),
        ("magnitude [dB re 1 ft/s/mA]", lambda m: 20 * np.log10(FT_S_MA * m)),
        ("magnitude [ft/s/mA]", lambda m: FT_S_MA * m),
        ("Magnitude [mm/s/A]", lambda m: 1e3 * m),
    ],
)
def test_csv_magnitude_units(tmp_path, data, magnitude_column, to_column):
    path = write(
        tmp_path / "m.csv",
        ["frequency [kHz]", magnitude_column, "phase [rad]"],
        [data.frequency / 1e3, to_column(data.magnitude()), np.radians(data.phase_deg())],
    )
    back = read_frequency_response(path)
    assert back.frequency == pytest.approx(data.frequency, rel=CSV_REL)
    assert back.response == pytest.approx(data.response, rel=CSV_REL)


def test_csv_fit_round_trip(tmp_path, data):
    # The same fit from the data and from its file: the file loses nothing the fit sees.
    direct = fit_velocity_response(data, **KNOWN, spool_time_constant=SPOOL)
    path = data.to_csv(tmp_path / "frf.csv")
    again = fit_velocity_response(read_frequency_response(path), **KNOWN, spool_time_constant=SPOOL)
    assert again.damping == pytest.approx(direct.damping, rel=1e-9)


GOOD = "frequency [Hz],magnitude [m/s/A],phase [deg]"
ROWS = ["1,2,-10", "2,2,-20", "3,2,-30", "4,2,-40"]


@pytest.mark.parametrize(
    ("text", "named"),
    [
        ("", "is empty"),
        ("1,2,3\n" + "\n".join(ROWS), "row 1 must be a header"),
        ("frequency [Hz],speed [m/s],phase [deg]\n" + "\n".join(ROWS), "speed [m/s]"),
        ("frequency [Hz],magnitude [m/s/A]\n1,2\n2,2\n3,2\n4,2", "missing phase"),
        ("frequency [Hz],magnitude [m/s/A],imag [m/s/A]\n" + "\n".join(ROWS), "does not go"),
        ("frequency [Hz],magnitude [m/s/A],magnitude [m/s/A]\n" + "\n".join(ROWS), "second"),
        ("frequency [Hz],magnitude [m],phase [deg]\n" + "\n".join(ROWS), "magnitude [m]"),
        ("frequency [m],magnitude [m/s/A],phase [deg]\n" + "\n".join(ROWS), "frequency [m]"),
        ("frequency [Hz],magnitude [m/s/A],phase [s]\n" + "\n".join(ROWS), "phase [s]"),
        ("frequency [Hz],magnitude [furlongs],phase [deg]\n" + "\n".join(ROWS), "furlongs"),
        (GOOD + "\n1,2,-10\n2,abc,-20\n3,2,-30\n4,2,-40", "row 3, column 'magnitude [m/s/A]'"),
        (GOOD + "\n1,2,-10\n2,2,-20\n3,2,nan\n4,2,-40", "row 4, column 'phase [deg]'"),
        (GOOD + "\n1,2,-10\n0,2,-20\n3,2,-30\n4,2,-40", "row 3, column 'frequency [Hz]'"),
        (GOOD + "\n1,2,-10\n2,2,-20\n2,2,-30\n4,2,-40", "repeats the frequency of row 3"),
        (GOOD + "\n1,2,-10\n2,-2,-20\n3,2,-30\n4,2,-40", "row 3, column 'magnitude [m/s/A]'"),
        (GOOD + "\n1,2,-10\n2,2\n3,2,-30\n4,2,-40", "row 3"),
        (GOOD + "\n1,2,-10\n2,2,-20", "2 data rows"),
    ],
)
def test_bad_csv_names_the_column_or_row(tmp_path, text, named):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ParameterError) as error:
        read_frequency_response(path)
    assert named in str(error.value)


def test_missing_and_binary_files(tmp_path):
    with pytest.raises(ParameterError, match="does not exist"):
        read_frequency_response(tmp_path / "absent.csv")
    binary = tmp_path / "binary.csv"
    binary.write_bytes(b"\x89PNG\r\n\x1a\n\xff\xfe\x00")
    with pytest.raises(ParameterError, match="not a text CSV"):
        read_frequency_response(binary)
