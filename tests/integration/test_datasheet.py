"""The datasheet (``phact datasheet``): eq. 5.3 by hand, the bandwidths against python-control
and the closed forms, the page, the JSON's units, and an SI actuator that is not the thesis's."""

from __future__ import annotations

import base64
import math
from html.parser import HTMLParser
from pathlib import Path

import control
import numpy as np
import pytest
from typer.testing import CliRunner

from phact.analysis.datasheet import blocked_force_loop, datasheet
from phact.analysis.linear.impedance import impedance_closed_loop
from phact.analysis.linear.linearize import OperatingPoint, linearize
from phact.cli import app
from phact.parameters import load_parameter_set, load_payload
from phact.report.datasheet_page import FIGURES, render_datasheet

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "parameters" / (
    "cylinder32_proportional.toml")
LBF_PER_FT = 14.593903  # N/m in one lbf/ft
MINUS_3_DB = 10.0 ** (-3.0 / 20.0)


@pytest.fixture(scope="module")
def thesis_sheet():
    """thesis1983 with its 0.32 slug payload, the linear model's numbers only."""
    return datasheet(load_parameter_set("thesis1983"), load_payload("thesis1983"), measure=False)


def test_natural_stiffness_centred_is_eq_5_3_by_hand(thesis_sheet):
    # Eq. 5.3, K = n P_i A_p^2 (1/V_Li + 1/V_Ri), centred (V_Li = V_Ri = V* = 3.5e-3 ft^3,
    # Table 3-II), P_i = 80 % of the 18000 lbf/ft^2 supply = 14400 lbf/ft^2, n = k = 1.4,
    # A_p = 7.5e-3 ft^2: 1.4 x 14400 x (7.5e-3)^2 x 2/3.5e-3 = 648.0 lbf/ft = 9457 N/m.
    by_hand = 1.4 * 14400.0 * 7.5e-3**2 * 2.0 / 3.5e-3
    assert by_hand == pytest.approx(648.0, rel=1e-12)
    entry = thesis_sheet.quantity("natural_stiffness_centred")
    assert entry.unit == "N/m"
    assert entry.value == pytest.approx(by_hand * LBF_PER_FT, rel=1e-6)
    assert entry.thesis_value == pytest.approx(648.0, rel=1e-9)


def test_natural_range_spans_the_stroke_and_the_supplies(thesis_sheet):
    # Least: centred at the lowest supply P_atm P_s/P_av = 14.7 x 125/80 = 22.97 psia, where
    # eq. 5.3 scales with the chamber pressure: 648 x 22.97/125 = 119.1 lbf/ft. Greatest: at
    # an end stop at 125 psia, x_stop = 5 in: V_L = V* + A_p x_stop = 3.5e-3 + 7.5e-3 x 5/12
    # = 6.625e-3 ft^3, V_R = 3.75e-4 ft^3: 1.4 x 14400 x (7.5e-3)^2 (1/V_L + 1/V_R) = 3195.
    lowest = 14.7 * 125.0 / 80.0
    assert thesis_sheet.value("supply_min") == pytest.approx(lowest * 6894.757, rel=1e-6)
    assert thesis_sheet.value("natural_stiffness_min") == pytest.approx(
        648.0 * lowest / 125.0 * LBF_PER_FT, rel=1e-6)
    stop = 1.4 * 14400.0 * 7.5e-3**2 * (1 / 6.625e-3 + 1 / 3.75e-4)
    assert thesis_sheet.value("natural_stiffness_max") == pytest.approx(stop * LBF_PER_FT,
                                                                         rel=1e-6)


def test_maximum_force_and_velocity(thesis_sheet):
    # Stall: A_p (P_s - P_atm) = 7.5e-3 ft^2 x (125 - 14.7) psi x 144 = 119.1 lbf.
    assert thesis_sheet.quantity("force_peak").thesis_value == pytest.approx(
        7.5e-3 * (125.0 - 14.7) * 144.0, rel=1e-6)
    # The maximum velocity is the steady velocity whose spool opening is z_max = 0.0017 ft.
    actuator, payload = load_parameter_set("thesis1983"), load_payload("thesis1983")
    velocity = thesis_sheet.value("maximum_velocity")
    point = OperatingPoint.steady_velocity(actuator, payload, velocity)
    assert point.spool_position == pytest.approx(actuator.max_spool_position, rel=1e-6)
    # and below v* = 9.387 ft/s, the velocity of full flow at no pressure drop (Table 3-II).
    assert velocity < 9.387 * 0.3048


def test_force_bandwidth_is_python_controls_and_the_closed_form(thesis_sheet):
    actuator, payload = load_parameter_set("thesis1983"), load_payload("thesis1983")
    lp = linearize(actuator, payload)
    gain = thesis_sheet.value("force_gain")
    bandwidth = thesis_sheet.value("force_bandwidth")
    assert bandwidth == pytest.approx(
        control.bandwidth(blocked_force_loop(lp, gain)) / (2 * math.pi), rel=1e-9)
    # Ram blocked, eqs. 4.4-4.5 with v = 0: F/F_d = g/((C_air s + C_1)(T s + 1) + g), g =
    # G_o K_aK_F; its magnitude at the bandwidth is 3 dB below its DC value.
    g = lp.flow_gain * gain

    def closed(f: float) -> complex:
        s = 2j * math.pi * f
        return g / ((lp.air_compliance * s + lp.leakage) * (lp.spool_time_constant * s + 1) + g)

    assert abs(closed(bandwidth)) / abs(closed(0.0)) == pytest.approx(MINUS_3_DB, rel=1e-6)
    # The default gain C_air/(G_o T) makes that loop s^2 + s/T + 1/T^2 (C_1 = 0 at null for
    # the critically lapped valve, leakage aside): zeta = 0.5, omega_n = 1/T, whose -3 dB
    # point is sqrt(0.5 + sqrt(1.25)) = 1.272 times omega_n: 1.272/(2 pi 8 ms) = 25.3 Hz.
    assert gain == pytest.approx(lp.air_compliance / (lp.flow_gain * lp.spool_time_constant))
    assert bandwidth == pytest.approx(1.272 / (2 * math.pi * 8.0e-3), rel=0.02)


def test_position_bandwidth_is_python_controls(thesis_sheet):
    actuator, payload = load_parameter_set("thesis1983"), load_payload("thesis1983")
    lp = linearize(actuator, payload)
    loop = impedance_closed_loop(lp, thesis_sheet.value("setting_stiffness"),
                                 thesis_sheet.value("setting_damping"),
                                 thesis_sheet.value("force_gain"), spool_dynamics=True)
    siso = loop[["position"], ["position_command"]]
    bandwidth = thesis_sheet.value("position_bandwidth")
    assert bandwidth == pytest.approx(control.bandwidth(siso) / (2 * math.pi), rel=1e-9)
    response = abs(complex(siso(2j * math.pi * bandwidth))) / abs(float(siso.dcgain()))
    assert response == pytest.approx(MINUS_3_DB, rel=1e-6)
    # The setting renders a spring K_x on the moving mass: the bandwidth lies near its
    # natural frequency sqrt(K_x/M_T)/(2 pi) (4.0 Hz at 235.8 lbf/ft on 0.37 slug), within 30 %.
    natural = math.sqrt(thesis_sheet.value("setting_stiffness") / lp.total_mass) / (2 * math.pi)
    assert bandwidth == pytest.approx(natural, rel=0.3)


class _Checker(HTMLParser):
    """Every element closed in order (void elements aside), and the images' sources."""

    VOID = frozenset({"meta", "img", "br", "hr", "link", "input"})

    def __init__(self) -> None:
        super().__init__()
        self.open: list[str] = []
        self.images: list[str] = []
        self.errors: list[str] = []
        self.doctype = False

    def handle_decl(self, decl: str) -> None:
        self.doctype = decl.lower() == "doctype html"

    def handle_starttag(self, tag, attrs) -> None:
        if tag == "img":
            self.images.append(dict(attrs)["src"])
        if tag not in self.VOID:
            self.open.append(tag)

    def handle_endtag(self, tag) -> None:
        if not self.open or self.open[-1] != tag:
            self.errors.append(f"</{tag}> closes {self.open[-1:]}")
        else:
            self.open.pop()


@pytest.mark.slow
def test_the_page_is_valid_html_with_its_figures(thesis_sheet):
    checker = _Checker()
    checker.feed(render_datasheet(thesis_sheet))
    assert checker.doctype and not checker.errors and not checker.open
    # Without the non-linear tests the measured figure is left out; the others are there.
    assert len(checker.images) == len(FIGURES) - 1
    for source in checker.images:
        assert source.startswith("data:image/png;base64,")
        assert base64.b64decode(source.split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_json_gives_every_number_with_its_unit(cli_json):
    document = cli_json(["datasheet", "thesis1983", "--no-measure", "--json"])
    quantities = document["quantities"]
    assert all("unit" in entry and "thesis_unit" in entry for entry in quantities.values())
    centred = quantities["natural_stiffness_centred"]
    assert centred["unit"] == "N/m" and centred["thesis_unit"] == "lbf/ft"
    assert centred["thesis_value"] == pytest.approx(648.0, rel=1e-9)
    assert quantities["force_bandwidth"]["unit"] == "Hz"


@pytest.mark.slow
def test_the_table_fits_80_columns():
    # One unit system per view: the thesis's (lbf/ft, psi, SCFM) or SI (N/m, Pa, NL/min).
    thesis = CliRunner().invoke(app, ["datasheet", "thesis1983", "--no-measure", "--units",
                                      "thesis"], env={"COLUMNS": "80"})
    assert thesis.exit_code == 0, thesis.output
    assert "natural stiffness, centred" in thesis.stdout
    assert "648 lbf/ft" in thesis.stdout and "SCFM" in thesis.stdout
    assert "N/m" not in thesis.stdout and "NL/min" not in thesis.stdout
    si = CliRunner().invoke(app, ["datasheet", "thesis1983", "--no-measure"],
                            env={"COLUMNS": "80"})
    assert si.exit_code == 0, si.output
    assert "9457 N/m" in si.stdout and "NL/min" in si.stdout
    assert "lbf" not in si.stdout and "psi" not in si.stdout and "SCFM" not in si.stdout
    for result in (thesis, si):
        assert max(len(line) for line in result.stdout.splitlines()) <= 80


def test_bad_options_are_named(assert_user_error):
    runner = CliRunner()
    assert_user_error(runner.invoke(app, ["datasheet", "thesis1983", "--controller", "pid"]),
                      "--controller", "impedance")
    assert_user_error(runner.invoke(app, ["datasheet", "thesis1983", "--force-gain", "-1 A/N"]),
                      "--force-gain")
    assert_user_error(runner.invoke(app, ["datasheet", "nosuchset"]), "nosuchset")
    # The calibrated rig set's two-stage valve and lines are outside eqs. 4.3-4.5: the linear
    # model asked for by name is refused (auto takes the compiled system instead).
    assert_user_error(runner.invoke(app, ["datasheet", "thesis1983_rig", "--no-measure",
                                          "--model", "linear"]), "--model", "compiled")
    assert_user_error(runner.invoke(app, ["datasheet", "thesis1983", "--model", "exact"]),
                      "--model")
    assert_user_error(runner.invoke(app, ["datasheet", "thesis1983", "--units", "imperial"]),
                      "--units", "thesis")


@pytest.mark.slow
def test_an_si_actuator_gets_a_whole_sheet(tmp_path):
    actuator, payload = load_parameter_set(str(EXAMPLE)), load_payload(str(EXAMPLE))
    sheet = datasheet(actuator, payload)
    # Eq. 5.3 by hand for the 32 mm cylinder: 1.4 x 5.6e5 Pa x (8.042e-4 m^2)^2 x 2/9.248e-5
    # m^3 = 1.0965e4 N/m; stall A_p (P_s - P_atm) = 8.042e-4 x (7.0e5 - 1.01325e5) = 481.5 N.
    assert sheet.value("natural_stiffness_centred") == pytest.approx(
        1.4 * 5.6e5 * 8.042e-4**2 * 2 / 9.248e-5, rel=1e-9)
    assert sheet.value("force_peak") == pytest.approx(8.042e-4 * (7.0e5 - 1.01325e5),
                                                         rel=1e-9)
    # The non-linear step-force tests reach the stiffness the linear model calls the most
    # stable one at this force gain, within 5 % (friction and the valve's non-linearity).
    assert sheet.value("measured_stiffness_max") == pytest.approx(
        sheet.value("controlled_stiffness_max"), rel=0.05)
    # Open loop the pushed payload rides the air spring: with no damping it would coast
    # v0/omega, an equivalent force M v0^2/d = v0 sqrt(K M); damping and friction only
    # shorten the coast, so the force is at least that (K: the model's k P_av air spring).
    lp = linearize(actuator, payload)
    undamped = 0.3 * math.sqrt(lp.air_stiffness * lp.total_mass)
    assert sheet.value("backdrive_force_open_loop") >= undamped
    # Pure force feedback cancels the air spring the push meets: it backdrives far easier.
    assert sheet.value("backdrive_force_force_feedback") < 0.5 * sheet.value(
        "backdrive_force_open_loop")
    page = tmp_path / "sheet.html"
    result = CliRunner().invoke(app, ["datasheet", str(EXAMPLE), "--out", str(page)])
    assert result.exit_code == 0, result.output
    checker = _Checker()
    checker.feed(page.read_text())
    assert not checker.errors and len(checker.images) == len(FIGURES)
    assert np.isfinite(sheet.value("force_bandwidth"))


@pytest.mark.slow
def test_a_set_without_payload_gets_a_sheet(tmp_path):
    # The example without its [payload]: the ram alone, whose load cell then reads nothing
    # of its motion (the free-payload force loop has no critical gain to halve).
    text = EXAMPLE.read_text()
    bare = tmp_path / "bare.toml"
    bare.write_text(text[: text.index("[payload]")])
    actuator = load_parameter_set(str(bare))
    assert load_payload(str(bare)) is None
    sheet = datasheet(actuator, None, measure=False)
    lp = linearize(actuator, None)
    assert sheet.value("force_gain") == pytest.approx(
        lp.air_compliance / (lp.flow_gain * lp.spool_time_constant))
    # The setting renders a spring on the 0.60 kg ram alone: the position bandwidth lies near
    # sqrt(K_x/m)/(2 pi), within 30 %.
    natural = math.sqrt(sheet.value("setting_stiffness") / 0.60) / (2 * math.pi)
    assert sheet.value("position_bandwidth") == pytest.approx(natural, rel=0.3)
