"""Tests of the parameter layer: units, loading, validation, reference variables, thesis numbers."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from phact.errors import ParameterError
from phact.parameters import (
    ActuatorParameters,
    Payload,
    air_compliance,
    available_parameter_sets,
    dimensionless_parameters,
    dimensionless_position_gain,
    load_parameter_set,
    load_payload,
    reference_variables,
)
from phact.parameters.export import write_parameter_set
from phact.parameters.schema import ACTUATOR_FIELDS, FIELD_BY_NAME
from phact.units import convert, format_si, parse_quantity, ureg

SET_FILE = (
    Path(__file__).resolve().parents[2]
    / "src"
    / "phact"
    / "parameters"
    / "sets"
    / "thesis1983.toml"
)


def printed(value: float, shown: float, sig: int) -> bool:
    """True if ``value`` rounds to ``shown`` printed with ``sig`` significant figures.

    That is the tolerance a printed number justifies: half a unit of its last digit.
    """
    half_unit = 0.5 * 10 ** (math.floor(math.log10(abs(shown))) - sig + 1)
    return abs(value - shown) <= half_unit * (1 + 1e-9)


@pytest.fixture(scope="module")
def thesis() -> ActuatorParameters:
    return load_parameter_set("thesis1983")


@pytest.fixture(scope="module")
def payload() -> Payload:
    result = load_payload("thesis1983")
    assert result is not None
    return result


def ft(name: str, value_si: float) -> float:
    """An SI field value converted to the thesis unit of ``name`` (schema)."""
    spec = FIELD_BY_NAME[name]
    return convert(value_si, spec.si_unit, spec.thesis_unit)


# ----------------------------------------------------------------------------------------
# units


@pytest.mark.parametrize(
    ("text", "dimension", "expected"),
    [
        ("125 psi", "[pressure]", 125 * 6894.757293168361),
        ("125 psia", "[pressure]", 125 * 6894.757293168361),
        ("1.1 in**2", "[length]**2", 1.1 * 0.0254**2),
        ("1.1 in^2", "[length]**2", 1.1 * 0.0254**2),
        ("1.6 lb", "[mass]", 1.6 * 0.45359237),
        ("1.6 lb_m", "[mass]", 1.6 * 0.45359237),
        ("0.32 slug", "[mass]", 0.32 * 14.593902937206364),
        ("28 mA/ft", "[current]/[length]", 0.028 / 0.3048),
        ("520 degR", "[temperature]", 520 / 1.8),
        ("60 degF", "[temperature]", (60 + 459.67) / 1.8),
        ("15.55 degC", "[temperature]", 288.7),
        ("20 us", "[time]", 20e-6),
        ("1716 ft*lbf/(slug*degR)", "[length]**2/([time]**2*[temperature])", 286.9589),
        ("14 lbf*s/ft", "[mass]/[time]", 14 * 4.4482216152605 / 0.3048),
        ("0.65", "", 0.65),
        ("1.8e4 lbf/ft**2", "[pressure]", 1.8e4 * 4.4482216152605 / 0.3048**2),
    ],
)
def test_parse_quantity_examples(text: str, dimension: str, expected: float) -> None:
    assert parse_quantity(text, dimension, "f") == pytest.approx(expected, rel=1e-6)


def test_parse_quantity_bare_number_only_dimensionless() -> None:
    assert parse_quantity(1.4, "", "k") == 1.4
    assert parse_quantity(1, "", "k") == 1.0
    with pytest.raises(ParameterError, match="supply_pressure"):
        parse_quantity(125, "[pressure]", "supply_pressure")
    with pytest.raises(ParameterError, match="supply_pressure"):
        parse_quantity("125", "[pressure]", "supply_pressure")


@pytest.mark.parametrize(
    ("text", "dimension", "fragment"),
    [
        ("125 psx", "[pressure]", "unknown unit"),
        ("125 m", "[pressure]", "has dimension"),
        ("psi", "[pressure]", "cannot be read"),
        ("", "[pressure]", "cannot be read"),
        ("nan psi", "[pressure]", "finite"),
        ("inf", "", "finite"),
        ("1 ((m", "[length]", "cannot read the unit"),
        ("110 psig", "[pressure]", "gauge"),
        ("12 kg", "", "has dimension"),
    ],
)
def test_parse_quantity_errors_are_parameter_errors(
    text: str, dimension: str, fragment: str
) -> None:
    with pytest.raises(ParameterError) as info:
        parse_quantity(text, dimension, "the_field")
    message = str(info.value)
    assert message.startswith("the_field = ")
    assert fragment in message
    assert info.value.field == "the_field"


def test_parse_quantity_rejects_bool_and_other_types() -> None:
    for bad in (True, None, [1.0]):
        with pytest.raises(ParameterError):
            parse_quantity(bad, "", "x")  # type: ignore[arg-type]


def test_convert_and_format() -> None:
    assert convert(1.0, "m**2", "ft**2") == pytest.approx(10.7639104, rel=1e-8)
    assert convert(288.8888888888889, "K", "degR") == pytest.approx(520.0)
    assert format_si(124105.3, "Pa") == "1.241e+05 Pa"
    assert format_si(0.65, "") == "0.65"
    with pytest.raises(ParameterError):
        convert(1.0, "m", "s")


# ----------------------------------------------------------------------------------------
# the thesis1983 set: inputs


def test_available_sets() -> None:
    assert "thesis1983" in available_parameter_sets()


def test_thesis_inputs_in_thesis_units(thesis: ActuatorParameters) -> None:
    # Values as written in the TOML file (thesis units), after the round trip through SI.
    expected = {
        "piston_area": 7.5e-3,
        "centre_chamber_volume": 3.5e-3,
        "port_width": 0.031,
        "max_spool_position": 0.0017,
        "supply_pressure": 1.8e4,
        "supply_temperature": 520.0,
        "gas_constant": 1716.0,
        "hydraulic_piston_area": 1.4e-3,
        "damper_max_orifice_area": 1.9e-4,
        "oil_density": 1.836,
    }
    for name, value in expected.items():
        assert ft(name, getattr(thesis, name)) == pytest.approx(value, rel=1e-9), name
    assert thesis.actuator_mass == pytest.approx(1.6 * 0.45359237)
    assert thesis.rated_current == pytest.approx(0.010)
    assert thesis.spool_time_constant == pytest.approx(8.0e-3)
    assert thesis.atmospheric_pressure == pytest.approx(14.7 * 6894.757293168361)
    assert thesis.damper_installed is True
    assert thesis.damper_opening == 1.0
    assert thesis.half_stroke == pytest.approx(5.0 * 0.0254)
    assert thesis.name == "thesis1983"


def test_every_field_has_a_source(thesis: ActuatorParameters) -> None:
    assert set(thesis.sources) == set(FIELD_BY_NAME)
    assert all(text.strip() for text in thesis.sources.values())
    assert "assumed" in thesis.sources["half_stroke"]
    assert "Table 3-II" in thesis.sources["supply_pressure"]


def test_derived_properties(thesis: ActuatorParameters) -> None:
    assert thesis.spool_gain == pytest.approx(0.0017 * 0.3048 / 0.010)
    assert thesis.damper_orifice_area == pytest.approx(thesis.damper_max_orifice_area)
    coefficient = (
        thesis.hydraulic_piston_area**3
        * thesis.oil_density
        / (2 * (thesis.damper_discharge_coefficient * thesis.damper_orifice_area) ** 2)
    )
    assert thesis.damper_force_coefficient == pytest.approx(coefficient)
    assert thesis.stiction == thesis.stiction_with_damper
    assert thesis.slip == thesis.slip_with_damper
    # About 11 % of V* at each stop (errata item 12).
    assert thesis.chamber_volume_at_stop / thesis.centre_chamber_volume == pytest.approx(
        0.107, abs=0.001
    )
    bare = thesis.with_overrides(damper_installed=False)
    assert bare.damper_force_coefficient == 0.0
    assert bare.stiction == bare.stiction_without_damper
    assert bare.slip == bare.slip_without_damper
    half = thesis.with_overrides(damper_opening=0.5)
    assert half.damper_force_coefficient == pytest.approx(4 * thesis.damper_force_coefficient)


def test_payload(payload: Payload) -> None:
    assert convert(payload.mass, "kg", "slug") == pytest.approx(0.32)
    assert payload.damping == 0.0
    assert "Table 4-I" in payload.sources["mass"]


# ----------------------------------------------------------------------------------------
# the thesis1983 set: reference variables (Table 3-II) and dimensionless groups (Table 3-IV)


def test_reference_variables_match_table_3_ii(thesis: ActuatorParameters) -> None:
    ref = reference_variables(thesis)
    rho = convert(ref.density, "kg/m**3", "slug/ft**3")
    x = convert(ref.position, "m", "ft")
    v = convert(ref.velocity, "m/s", "ft/s")
    k_star = convert(ref.stiffness, "N/m", "lbf/ft")
    b_star = convert(ref.damping, "N*s/m", "lbf*s/ft")
    p_hl = convert(ref.hydraulic_load_pressure, "Pa", "lbf/ft**2")
    # Against the numbers printed in Table 3-II (2 significant figures: half a unit in the
    # last printed digit is the tolerance the printing allows).
    assert printed(rho, 0.020, 2)
    assert printed(x, 0.47, 2)
    assert printed(convert(ref.position, "m", "in"), 5.6, 2)
    assert printed(v, 9.4, 2)
    assert printed(convert(ref.velocity, "m/s", "in/s"), 113, 3)
    assert printed(k_star, 290, 2)
    assert printed(convert(ref.stiffness, "N/m", "lbf/in"), 24, 2)
    assert printed(b_star, 14, 2)
    assert printed(convert(ref.damping, "N*s/m", "lbf*s/in"), 1.2, 2)
    assert printed(ref.natural_frequency, 76, 2)
    assert printed(ref.damping_ratio, 1.9, 2)
    assert printed(p_hl, 4.4e3, 2)
    assert printed(convert(ref.hydraulic_load_pressure, "Pa", "psi"), 30.5, 3)
    # Against the computed values to 3 figures (the inputs are exact in the file, so the
    # only slack is the rounding of these 3-figure numbers).
    assert printed(rho, 0.0202, 3)
    assert printed(x, 0.467, 3)
    assert printed(v, 9.39, 3)
    assert printed(k_star, 289, 3)
    assert printed(b_star, 14.4, 3)
    assert printed(ref.natural_frequency, 76.3, 3)
    assert ref.damping_ratio == pytest.approx(1.896, abs=0.001)
    assert ref.pressure == thesis.supply_pressure
    assert convert(ref.force, "N", "lbf") == pytest.approx(135.0)
    assert ref.time == pytest.approx(1 / ref.natural_frequency)
    assert ref.spool_position == thesis.max_spool_position
    assert ref.current == thesis.rated_current
    assert ref.damper_orifice_area == thesis.damper_max_orifice_area


def test_dimensionless_parameters_match_table_3_iv(
    thesis: ActuatorParameters, payload: Payload
) -> None:
    d = dimensionless_parameters(thesis, payload.mass, payload.damping)
    # The file's dimensional values were made from Table 3-IV with 4 figures, so the groups
    # come back to within 1 part in 1e3 of the 2-figure printed values.
    assert d.delta_b == pytest.approx(0.40, rel=1e-3)
    assert d.l_a == pytest.approx(0.050, rel=1e-3)
    assert d.r_rho == pytest.approx(0.81, rel=1e-3)
    assert d.p_av == pytest.approx(0.64, rel=1e-9)
    assert d.k == 1.4
    assert d.c_d == 0.65
    assert d.c_do == 0.16
    assert d.a_d == 1.0
    assert d.r_b == 1.0
    assert printed(d.t_omega, 0.6, 1)
    assert d.t_omega == pytest.approx(0.61, abs=0.005)
    assert printed(d.p_atm, 0.12, 2)
    assert d.p_atm == pytest.approx(0.1176, abs=1e-4)
    assert d.f_stat_without_damper == pytest.approx(0.044, rel=1e-9)
    assert d.f_slip_without_damper == pytest.approx(0.016, rel=1e-9)
    assert d.f_stat_with_damper == pytest.approx(0.052, rel=1e-9)
    assert d.f_slip_with_damper == pytest.approx(0.030, rel=1e-9)
    assert d.f_stat == d.f_stat_with_damper
    # delta_h: computed 0.0455, NOT the printed 0.76 (errata item 8). P_hl* carries the
    # 30.5 psid vs 4.4e3 lbf/ft^2 ambiguity (0.2 %), hence the window.
    assert 0.0455 <= d.delta_h <= 0.0457
    # r_m = (m + M_L)/m: 7.4, NOT the printed 0.37 (= M_T in slug; 0.37/0.050 = 7.4).
    assert printed(d.r_m, 7.4, 2)
    assert d.r_m > 1.0


def test_errata_delta_h_decided_by_table_4_i(thesis: ActuatorParameters) -> None:
    """b_h = 2 A_h P_hl* s_v/(v* (C_do a_d)^2) must equal B_o(a_d=1) - B_o(none) = 4.8 lbf s/ft
    at a velocity the DC gain of Table 4-I makes plausible (about 1 ft/s at 1 mA)."""
    ref = reference_variables(thesis)
    v_star = convert(ref.velocity, "m/s", "ft/s")
    f_star = convert(ref.force, "N", "lbf")
    b_h = 11.8 - 7.0
    dc_gain = 5.3e-5 / 7.5e-3**2  # G_o / A_p^2 with the damper, (ft/s)/mA
    assert dc_gain == pytest.approx(0.94, abs=0.01)

    def v_ss(delta_h: float) -> float:
        # A_h P_hl* = delta_h A_p P*: b_h = 2 delta_h F* s_v / (v* (C_do a_d)^2)
        s_v = b_h * v_star * 0.16**2 / (2 * delta_h * f_star)
        return s_v * v_star

    computed = dimensionless_parameters(thesis).delta_h
    assert v_ss(computed) == pytest.approx(0.88, abs=0.02)
    assert 0.5 < v_ss(computed) / dc_gain < 1.5  # within the current range of 1 mA or so
    assert v_ss(0.76) == pytest.approx(0.053, abs=0.002)
    # The damper coefficient of the parameter record gives the same b_h: 2 c v_ss.
    c = convert(thesis.damper_force_coefficient, "N*s**2/m**2", "lbf*s**2/ft**2")
    assert 2 * c * v_ss(computed) == pytest.approx(b_h, rel=2e-3)


def test_table_4_i_air_compliance_and_position_gains(thesis: ActuatorParameters) -> None:
    c_air = convert(air_compliance(thesis), "m**3/Pa", "ft**5/lbf")
    assert printed(c_air, 1.1e-7, 2)
    assert c_air == pytest.approx(1.085e-7, rel=1e-3)
    assert printed(convert(air_compliance(thesis), "m**3/Pa", "in**5/lbf"), 0.027, 2)
    k28 = dimensionless_position_gain(thesis, parse_quantity("28 mA/ft", "[current]/[length]", "k"))
    k37 = dimensionless_position_gain(thesis, parse_quantity("37 mA/ft", "[current]/[length]", "k"))
    assert k28 == pytest.approx(1.31, abs=0.005)
    assert k37 == pytest.approx(1.73, abs=0.005)
    assert printed(k28, 1.3, 2)
    assert printed(k37, 1.7, 2)


def test_as_rows(thesis: ActuatorParameters) -> None:
    rows = reference_variables(thesis).as_rows()
    by_name = {row[0]: row for row in rows}
    _name, symbol, _value, si_unit, thesis_value, thesis_unit = by_name["stiffness"]
    assert (symbol, si_unit, thesis_unit) == ("K*", "N/m", "lbf/ft")
    assert thesis_value == pytest.approx(289.29, abs=0.01)
    assert by_name["temperature"][4] == pytest.approx(520.0)
    assert len(rows) == 16
    d_rows = dimensionless_parameters(thesis).as_rows()
    assert all(row[2] == row[4] and row[3] == "" for row in d_rows)
    assert {row[0] for row in d_rows} >= {"delta_b", "delta_h", "l_a", "r_m", "p_atm"}


def test_r_b_rules(thesis: ActuatorParameters) -> None:
    undamped = thesis.with_overrides(viscous_damping=0.0)
    assert dimensionless_parameters(undamped).r_b == 1.0
    assert dimensionless_parameters(thesis, payload_damping=thesis.viscous_damping).r_b == 2.0
    with pytest.raises(ParameterError, match="payload_damping"):
        dimensionless_parameters(undamped, payload_damping=1.0)
    with pytest.raises(ParameterError, match="payload_mass"):
        dimensionless_parameters(thesis, payload_mass=-1.0)


# ----------------------------------------------------------------------------------------
# overrides


def test_load_overrides_with_units() -> None:
    p = load_parameter_set(
        "thesis1983",
        overrides={
            "supply_pressure": "110 psi",
            "damper_installed": False,
            "heat_capacity_ratio": 1.3,
        },
    )
    assert p.supply_pressure == pytest.approx(110 * 6894.757293168361)
    assert p.damper_installed is False
    assert p.heat_capacity_ratio == 1.3
    assert p.sources["supply_pressure"] == "override"
    assert p.sources["damper_installed"] == "override"
    assert p.sources["piston_area"] != "override"


def test_overrides_round_trip(thesis: ActuatorParameters) -> None:
    same = load_parameter_set("thesis1983", overrides={"piston_area": "7.5e-3 ft**2"})
    assert same == thesis
    assert same.sources["piston_area"] == "override"
    copy = thesis.with_overrides(**thesis.as_dict())
    assert copy == thesis
    changed = thesis.with_overrides(actuator_mass=2.0)
    assert changed.actuator_mass == 2.0
    assert changed.sources["actuator_mass"] == "override"
    assert changed != thesis
    back = changed.with_overrides(actuator_mass=thesis.actuator_mass)
    assert back == thesis
    assert thesis.sources["actuator_mass"] != "override"  # the original is untouched
    assert hash(back) == hash(thesis)


def test_with_overrides_errors(thesis: ActuatorParameters) -> None:
    with pytest.raises(ParameterError, match=r"piston_aera.*piston_area"):
        thesis.with_overrides(piston_aera=1.0)
    with pytest.raises(ParameterError, match="piston_area"):
        thesis.with_overrides(piston_area="1.1 in**2")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="piston_area"):
        thesis.with_overrides(piston_area=-1.0)
    with pytest.raises(ParameterError, match="damper_installed"):
        thesis.with_overrides(damper_installed=1.0)


def test_override_of_non_existent_field() -> None:
    with pytest.raises(ParameterError) as info:
        load_parameter_set("thesis1983", overrides={"suply_pressure": "100 psi"})
    assert info.value.field == "suply_pressure"
    assert "supply_pressure" in str(info.value)


def test_payload_overrides() -> None:
    payload = load_payload("thesis1983", overrides={"mass": "10.3 lb"})
    assert payload is not None
    assert payload.mass == pytest.approx(10.3 * 0.45359237)
    with pytest.raises(ParameterError, match="mas"):
        load_payload("thesis1983", overrides={"mas": "1 kg"})


# ----------------------------------------------------------------------------------------
# validation errors: each names the field


@pytest.mark.parametrize(
    ("overrides", "field", "fragment"),
    [
        ({"piston_area": "-1.1 in**2"}, "piston_area", 'must be a positive area, e.g. "1.1 in**2"'),
        ({"supply_pressure": "10 psi"}, "supply_pressure", "above atmospheric_pressure"),
        ({"atmospheric_pressure": "130 psi"}, "supply_pressure", "above atmospheric_pressure"),
        ({"average_pressure": "130 psi"}, "average_pressure", "between"),
        ({"average_pressure": "10 psi"}, "average_pressure", "between"),
        ({"discharge_coefficient": "1.2"}, "discharge_coefficient", "in (0, 1]"),
        ({"discharge_coefficient": 0}, "discharge_coefficient", "in (0, 1]"),
        ({"damper_opening": "0"}, "damper_opening", "in (0, 1]"),
        ({"heat_capacity_ratio": "0.9"}, "heat_capacity_ratio", ">= 1"),
        ({"slip_with_damper": "8 lbf"}, "slip_with_damper", "must not exceed stiction_with_damper"),
        ({"slip_without_damper": "6 lbf"}, "slip_without_damper", "stiction_without_damper"),
        ({"half_stroke": "6 in"}, "half_stroke", "no chamber volume reaches zero"),
        ({"supply_pressure": "125 psx"}, "supply_pressure", "unknown unit"),
        ({"supply_pressure": "125 m"}, "supply_pressure", "has dimension"),
        ({"viscous_damping": "-1 lbf*s/ft"}, "viscous_damping", "non-negative"),
        ({"leakage_coefficient": "-1e-7 ft**5/(lbf*s)"}, "leakage_coefficient", "non-negative"),
        ({"supply_temperature": "-500 degF"}, "supply_temperature", "positive"),
        ({"oil_density": "0 kg/m**3"}, "oil_density", "positive density"),
        ({"rated_current": "0 mA"}, "rated_current", "positive current"),
        ({"damper_installed": "maybe"}, "damper_installed", "boolean"),
        ({"stiction_with_damper": "-1 N"}, "stiction_with_damper", "non-negative"),
    ],
)
def test_validation_errors_name_the_field(overrides: dict, field: str, fragment: str) -> None:
    with pytest.raises(ParameterError) as info:
        load_parameter_set("thesis1983", overrides=overrides)
    assert info.value.field == field
    message = str(info.value)
    assert message.startswith(f"{field} = ")
    assert fragment in message


def test_error_shows_value_as_written() -> None:
    with pytest.raises(ParameterError) as info:
        load_parameter_set("thesis1983", overrides={"piston_area": "-1.1 in**2"})
    assert (
        str(info.value) == "piston_area = '-1.1 in**2': must be a positive area, e.g. \"1.1 in**2\""
    )


def test_stroke_error_states_the_limit() -> None:
    with pytest.raises(ParameterError) as info:
        load_parameter_set("thesis1983", overrides={"half_stroke": "5.7 in"})
    assert "0.14224 m = 0.466667 ft" in str(info.value)


# ----------------------------------------------------------------------------------------
# file errors


def _write(tmp_path: Path, text: str, name: str = "custom.toml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_load_from_path_equals_shipped(tmp_path: Path, thesis: ActuatorParameters) -> None:
    path = _write(tmp_path, SET_FILE.read_text(encoding="utf-8"))
    assert load_parameter_set(path) == thesis
    assert load_parameter_set(str(path)) == thesis
    assert load_payload(path) == load_payload("thesis1983")


def test_file_not_found(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match="no such parameter file"):
        load_parameter_set(tmp_path / "nope.toml")
    with pytest.raises(ParameterError, match="thesis1983"):
        load_parameter_set("no_such_set")


def test_not_toml(tmp_path: Path) -> None:
    path = _write(tmp_path, "this is [not toml = =\n")
    with pytest.raises(ParameterError) as info:
        load_parameter_set(path)
    assert str(path) in str(info.value)
    assert "TOML" in str(info.value)
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(ParameterError, match="TOML"):
        load_parameter_set(binary)


def test_missing_field(tmp_path: Path) -> None:
    lines = SET_FILE.read_text(encoding="utf-8").splitlines()
    text = "\n".join(line for line in lines if not line.startswith("port_width"))
    with pytest.raises(ParameterError) as info:
        load_parameter_set(_write(tmp_path, text))
    assert info.value.field == "port_width"
    assert "missing" in str(info.value)


def test_unknown_field_suggests_closest(tmp_path: Path) -> None:
    text = SET_FILE.read_text(encoding="utf-8").replace("piston_area =", "piston_aera =", 1)
    with pytest.raises(ParameterError) as info:
        load_parameter_set(_write(tmp_path, text))
    assert info.value.field == "piston_aera"
    assert "did you mean 'piston_area'" in str(info.value)


def test_unknown_top_level_key(tmp_path: Path) -> None:
    text = SET_FILE.read_text(encoding="utf-8").replace("[payload]", "[paylod]")
    with pytest.raises(ParameterError, match=r"paylod.*payload"):
        load_parameter_set(_write(tmp_path, text))


@pytest.mark.parametrize(
    "entry",
    [
        'piston_area = "7.5e-3 ft**2"',
        'piston_area = { value = "7.5e-3 ft**2" }',
        'piston_area = { value = "7.5e-3 ft**2", source = "" }',
        'piston_area = { value = "7.5e-3 ft**2", source = "x", unit = "ft" }',
        'piston_area = { value = "7.5e-3", source = "x" }',
        'piston_area = { value = "7.5e-3 ft**3", source = "x" }',
    ],
)
def test_malformed_entry(tmp_path: Path, entry: str) -> None:
    lines = SET_FILE.read_text(encoding="utf-8").splitlines()
    text = "\n".join(entry if line.startswith("piston_area") else line for line in lines)
    with pytest.raises(ParameterError) as info:
        load_parameter_set(_write(tmp_path, text))
    assert info.value.field == "piston_area"


def test_missing_parameters_table(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match="parameters"):
        load_parameter_set(_write(tmp_path, 'name = "x"\n'))


def test_payload_absent_is_none(tmp_path: Path) -> None:
    text = SET_FILE.read_text(encoding="utf-8").split("[payload]")[0]
    path = _write(tmp_path, text)
    assert load_payload(path) is None
    assert load_parameter_set(path).name == "thesis1983"


def test_negative_payload(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match="mass"):
        load_payload("thesis1983", overrides={"mass": "-1 kg"})


# ----------------------------------------------------------------------------------------
# property: the reference variables obey their definitions for any valid parameters

_BASE = load_parameter_set("thesis1983")
_factor = st.floats(min_value=0.1, max_value=10.0, allow_nan=False)
_fraction = st.floats(min_value=0.01, max_value=0.99, allow_nan=False)


@st.composite
def valid_parameters(draw: st.DrawFn) -> ActuatorParameters:
    supply = _BASE.supply_pressure * draw(_factor)
    atmospheric = supply * draw(st.floats(min_value=0.01, max_value=0.9))
    average = atmospheric + (supply - atmospheric) * draw(_fraction)
    area = _BASE.piston_area * draw(_factor)
    volume = _BASE.centre_chamber_volume * draw(_factor)
    stiction_d = _BASE.stiction_with_damper * draw(_factor)
    stiction_n = _BASE.stiction_without_damper * draw(_factor)
    scaled = {
        name: getattr(_BASE, name) * draw(_factor)
        for name in (
            "actuator_mass",
            "viscous_damping",
            "leakage_coefficient",
            "supply_temperature",
            "gas_constant",
            "average_density",
            "port_width",
            "max_spool_position",
            "rated_current",
            "spool_time_constant",
            "hydraulic_piston_area",
            "damper_max_orifice_area",
            "oil_density",
        )
    }
    return _BASE.with_overrides(
        supply_pressure=supply,
        atmospheric_pressure=atmospheric,
        average_pressure=average,
        piston_area=area,
        centre_chamber_volume=volume,
        half_stroke=volume / area * draw(_fraction),
        heat_capacity_ratio=draw(st.floats(min_value=1.0, max_value=1.7)),
        discharge_coefficient=draw(st.floats(min_value=0.05, max_value=1.0)),
        damper_discharge_coefficient=draw(st.floats(min_value=0.05, max_value=1.0)),
        damper_opening=draw(st.floats(min_value=0.01, max_value=1.0)),
        damper_installed=draw(st.booleans()),
        stiction_with_damper=stiction_d,
        slip_with_damper=stiction_d * draw(_fraction),
        stiction_without_damper=stiction_n,
        slip_without_damper=stiction_n * draw(_fraction),
        **scaled,
    )


# Table 3-II, p. 54, the foot (lbf-ft-slug) column as printed, two figures each; the formula
# printed for b* is a misprint but its value stands (errata item 7).
TABLE_3_II = {
    "pressure": (1.8e4, "lbf/ft**2"),
    "temperature": (520.0, "degR"),
    "density": (0.020, "slug/ft**3"),
    "volume": (3.5e-3, "ft**3"),
    "spool_position": (1.7e-3, "ft"),
    "position": (0.47, "ft"),
    "velocity": (9.4, "ft/s"),
    "current": (10.0, "mA"),
    "damper_orifice_area": (1.9e-4, "ft**2"),
    "hydraulic_load_pressure": (4.4e3, "lbf/ft**2"),
    "stiffness": (290.0, "lbf/ft"),
    "damping": (14.0, "lbf*s/ft"),
    "natural_frequency": (76.0, "rad/s"),
    "damping_ratio": (1.9, ""),
}


def test_every_reference_variable_rounds_to_table_3_ii(thesis: ActuatorParameters) -> None:
    rows = {name: (si, si_unit) for name, _, si, si_unit, *_ in reference_variables(thesis)
            .as_rows()}
    assert set(TABLE_3_II) <= set(rows)
    for name, (shown, unit) in TABLE_3_II.items():
        si, si_unit = rows[name]
        value = convert(si, si_unit, unit) if unit else si
        assert printed(value, shown, 2), (name, value, shown)


_unit_scale = st.floats(min_value=0.1, max_value=10.0, allow_nan=False)
_BASE_DIMENSIONS = ("[length]", "[mass]", "[time]", "[temperature]", "[current]")


def _scaling(dimensionality: dict[str, float], scales: dict[str, float]) -> float:
    """How a quantity of ``dimensionality`` scales when each base unit is scaled."""
    return math.prod(scales[d] ** power for d, power in dimensionality.items())


def _field_dimensionality(dimension: str) -> dict[str, float]:
    return dict(ureg.get_dimensionality(dimension)) if dimension else {}


def _unit_dimensionality(unit: str) -> dict[str, float]:
    return dict(ureg.Quantity(1.0, unit).dimensionality) if unit else {}


@settings(max_examples=200, deadline=None)
@given(
    p=valid_parameters(),
    payload_mass=st.floats(min_value=0.0, max_value=100.0),
    payload_damping=st.floats(min_value=0.0, max_value=1e4),
)
def test_reference_variables_obey_the_physics(
    p: ActuatorParameters, payload_mass: float, payload_damping: float
) -> None:
    ref = reference_variables(p)
    rel = 1e-12
    # The reference system is a mass-spring-damper: omega_n* = sqrt(K*/m), the damping ratio
    # zeta* = b*/(2 sqrt(K* m)), and tau = omega_n* t is the dimensionless time.
    assert ref.natural_frequency**2 * p.actuator_mass == pytest.approx(ref.stiffness, rel=rel)
    assert 2 * ref.damping_ratio * math.sqrt(ref.stiffness * p.actuator_mass) == (
        pytest.approx(ref.damping, rel=rel))
    assert ref.time * ref.natural_frequency == pytest.approx(1.0, rel=rel)
    # One reference force by every route: F* = A_p P* = K* x* = b* v*.
    assert ref.force == pytest.approx(p.piston_area * ref.pressure, rel=rel)
    assert ref.stiffness * ref.position == pytest.approx(ref.force, rel=rel)
    assert ref.damping * ref.velocity == pytest.approx(ref.force, rel=rel)
    # The supply air is an ideal gas: P* = rho* R T*.
    assert ref.density * p.gas_constant * ref.temperature == pytest.approx(ref.pressure, rel=rel)
    assert p.chamber_volume_at_stop > 0.0
    d = dimensionless_parameters(p, payload_mass, payload_damping)
    for name, _symbol, value, *_ in d.as_rows():
        assert math.isfinite(value), name
        assert value > 0.0, name
    assert d.r_m >= 1.0
    assert d.r_b >= 1.0
    assert 0.0 < d.p_atm < d.p_av * (1 + 1e-12) <= 1.0 + 1e-12
    assert d.f_slip_with_damper <= d.f_stat_with_damper


@settings(max_examples=100, deadline=None)
@given(
    p=valid_parameters(),
    payload_mass=st.floats(min_value=0.0, max_value=100.0),
    payload_damping=st.floats(min_value=0.0, max_value=1e4),
    scales=st.fixed_dictionaries({d: _unit_scale for d in _BASE_DIMENSIONS}),
)
def test_reference_variables_are_dimensionally_consistent(
    p: ActuatorParameters, payload_mass: float, payload_damping: float,
    scales: dict[str, float],
) -> None:
    # The same rig measured in other base units (each of length, mass, time, temperature and
    # current scaled): every reference variable must scale as its own unit, and every
    # dimensionless group must not change. A formula with a wrong power of anything fails.
    scaled = p.with_overrides(**{
        spec.name: getattr(p, spec.name) * _scaling(_field_dimensionality(spec.dimension), scales)
        for spec in ACTUATOR_FIELDS if spec.dimension
    })
    before = reference_variables(p).as_rows()
    after = reference_variables(scaled).as_rows()
    for (name, _, value, unit, *_), (_, _, moved, *_) in zip(before, after, strict=True):
        expected = value * _scaling(_unit_dimensionality(unit), scales)
        assert moved == pytest.approx(expected, rel=1e-9), name
    mass = payload_mass * scales["[mass]"]
    damping = payload_damping * scales["[mass]"] / scales["[time]"]
    groups = dimensionless_parameters(p, payload_mass, payload_damping).as_rows()
    scaled_groups = dimensionless_parameters(scaled, mass, damping).as_rows()
    for (name, _, value, *_), (_, _, moved, *_) in zip(groups, scaled_groups, strict=True):
        assert moved == pytest.approx(value, rel=1e-9), name


def test_field_table_is_complete() -> None:
    names = [spec.name for spec in ACTUATOR_FIELDS]
    assert len(names) == len(set(names)) == 28
    for spec in ACTUATOR_FIELDS:
        assert spec.description
        if spec.dimension is not None:
            # Each example parses in its own dimension.
            parse_quantity(spec.example, spec.dimension, spec.name)


def test_exported_set_loads_back_to_the_same_values(tmp_path) -> None:
    thesis = load_parameter_set("thesis1983", overrides={"supply_pressure": "100 psi"})
    payload = load_payload("thesis1983")
    path = write_parameter_set(thesis, tmp_path / "mine.toml", payload)
    again = load_parameter_set(path)
    for name, value in thesis.as_dict().items():
        assert getattr(again, name) == pytest.approx(value, rel=1e-8), name
    assert again.sources["supply_pressure"] == "override"
    assert again.sources["piston_area"] == thesis.sources["piston_area"]
    assert load_payload(path).mass == pytest.approx(payload.mass, rel=1e-8)
