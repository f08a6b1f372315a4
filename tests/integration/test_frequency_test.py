"""The simulated frequency-response test (Section 4.3): projection, physics, friction, files."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from phact.analysis.linear.frf_data import read_frequency_response
from phact.analysis.testbench.frequency_test import (
    CSV_COLUMNS,
    FREQUENCY_RESPONSE_COLUMNS,
    SimulatedFrequencyResponse,
    balance_pressure,
    fourier_coefficient,
    fundamental,
    simulate_frequency_response,
)
from phact.errors import ParameterError
from phact.loads import FreeMass, Immobilized, RigidPayload
from phact.parameters import ActuatorParameters

MILLIAMP = 1e-3


# ----- (a) Fourier projection -----------------------------------------------------------------


def _synthetic(t: np.ndarray, frequency: float) -> np.ndarray:
    """0.3 + 1.7 cos(w t - 0.6) + harmonics 2, 3 and 7: fundamental 1.7 at -0.6 rad."""
    w = 2.0 * math.pi * frequency
    return (
        0.3
        + 1.7 * np.cos(w * t - 0.6)
        + 0.4 * np.cos(2 * w * t + 1.1)
        + 0.25 * np.sin(3 * w * t)
        + 0.05 * np.cos(7 * w * t + 2.0)
    )


def test_projection_recovers_a_sinusoid_with_harmonics_exactly() -> None:
    frequency, cycles, points = 3.0, 5, 40
    t = np.arange(cycles * points) / (points * frequency)
    c1 = fourier_coefficient(_synthetic(t, frequency), cycles)
    assert abs(c1) == pytest.approx(1.7, abs=1e-9)
    assert np.angle(c1) == pytest.approx(-0.6, abs=1e-9)
    c2 = fourier_coefficient(_synthetic(t, frequency), cycles, harmonic=2)
    assert c2 == pytest.approx(0.4 * np.exp(1.1j), abs=1e-9)


def test_fundamental_of_samples_off_the_period_grid() -> None:
    # 50 samples per period of a 3 Hz signal, none at the window's start: the cubic
    # resampling leaves an error of order (2 pi / 50)^4 / 384 ~ 6e-7 of each harmonic.
    frequency = 3.0
    t = 0.0123 + np.arange(2000) / (50 * frequency)
    c1 = fundamental(t, _synthetic(t, frequency), frequency, start=1.01, cycles=8)
    assert c1 == pytest.approx(1.7 * np.exp(-0.6j), abs=5e-6)  # seen 9e-7
    with pytest.raises(ParameterError) as caught:
        fundamental(t, _synthetic(t, frequency), frequency, start=12.0, cycles=8)
    assert caught.value.field == "start"


# ----- (b) physics: friction-free response against eqs. 4.5 and 4.7 --------------------------


def _linear_velocity_response(
    a: ActuatorParameters, load: RigidPayload, frequency: np.ndarray, p0: np.ndarray,
    pressure_sensitivity: np.ndarray | float = 0.0,
) -> np.ndarray:
    """v/I of eq. 4.7 times the spool lag 1/(T s + 1) of eq. 4.5, (m/s)/A.

    C_1 = R_al + C_P/2, with C_P the servo-orifices' pressure sensitivity (0 for the thesis's
    reasoning); the flow gain C_z is taken at the measured mean chamber pressure ``p0``.
    """
    s = 2j * np.pi * frequency
    total_mass = a.actuator_mass + load.mass
    damping = a.viscous_damping + load.damping
    c_air = a.centre_chamber_volume / (2.0 * a.heat_capacity_ratio * a.average_pressure)
    c_1 = a.leakage_coefficient + 0.5 * pressure_sensitivity
    rho = a.average_density
    c_z = 0.5 * a.discharge_coefficient * a.port_width * (
        np.sqrt(2.0 * (a.supply_pressure - p0) / rho)
        + np.sqrt(2.0 * (p0 - a.atmospheric_pressure) / rho)
    )
    g_o = c_z * a.spool_gain * a.piston_area
    denominator = (
        s**2
        + (c_1 / c_air + damping / total_mass) * s
        + (c_1 * damping + a.piston_area**2) / (c_air * total_mass)
    )
    return g_o / (c_air * total_mass) / denominator / (a.spool_time_constant * s + 1.0)


def _orifice_pressure_sensitivity(
    a: ActuatorParameters, frequency: np.ndarray, amplitude: float
) -> np.ndarray:
    """C_P = dQ/dP of one servo-orifice averaged over a cycle, m^3/(s Pa).

    Q = C_d w |z| sqrt(2 dP / rho_av) (eq. 3.26), so dQ/d(dP) = C_d w |z| / sqrt(2 rho_av dP),
    with dP = (P_s - P_atm)/2 either way at the balance pressure and |z| averaged over the
    cycle: 2/pi of the spool amplitude K_s I / |T s + 1|.
    """
    spool = a.spool_gain * amplitude / np.abs(1.0 + 2j * np.pi * frequency * a.spool_time_constant)
    drop = 0.5 * (a.supply_pressure - a.atmospheric_pressure)
    return (
        a.discharge_coefficient * a.port_width * (2.0 / math.pi) * spool
        / np.sqrt(2.0 * a.average_density * drop)
    )


@pytest.fixture(scope="module")
def friction_free_sweep(frictionless: ActuatorParameters, payload: RigidPayload):
    actuator = frictionless.with_overrides(damper_installed=False)
    frequency = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0, 14.0, 20.0])
    return actuator, simulate_frequency_response(actuator, payload, frequency, 0.5 * MILLIAMP)


def test_mean_chamber_pressure_settles_at_the_flow_balance(friction_free_sweep) -> None:
    # Seen: 484.5 kPa at 1 Hz, 494.3 kPa near the 5-6 Hz resonance (where the pressure swings
    # are largest and the square-root orifice law favours the supply side), 481.6 kPa at
    # 20 Hz; (P_s + P_atm)/2 = 481.6 kPa; the 80 % null value would be 689 kPa.
    actuator, sweep = friction_free_sweep
    balance = balance_pressure(actuator)
    assert balance == pytest.approx(481.6e3, rel=1e-3)
    np.testing.assert_allclose(sweep.mean_pressure, balance, rtol=0.04)
    assert np.all(sweep.mean_pressure < 0.75 * actuator.supply_pressure)


def test_friction_free_response_follows_the_second_order_model(
    friction_free_sweep, payload: RigidPayload
) -> None:
    # The linearization (eqs. 4.4-4.7) leaves out: the servo-orifices' pressure sensitivity
    # C_P (the thesis sets C_1 = R_al; at 0.5 mA the cycle-averaged C_P/2 is ~17 % of R_al and
    # adds damping, lowering the resonance peak by ~2 %), the chamber volumes' modulation by
    # the stroke (+-11 mm of a 142 mm air column at 1 Hz: < 1 % in stiffness) and the pressure
    # swings in the square-root orifice law (~1 % of the drop). Seen: magnitude 0.5-2.3 % low
    # (worst, -2.3 %, at 6 Hz by the resonance; within 1.2 % at 1-4 Hz and 7-20 Hz), phase
    # within 0.5 deg. Tolerances 4 % and 1.5 deg: tighter than 10 % / 10 deg, as the numbers
    # allow, with room for the resonance's sensitivity to damping.
    actuator, sweep = friction_free_sweep
    model = _linear_velocity_response(actuator, payload, sweep.frequency, sweep.mean_pressure)
    np.testing.assert_allclose(sweep.magnitude(), np.abs(model), rtol=0.04)
    phase_error = np.angle(sweep.response / model, deg=True)
    np.testing.assert_allclose(phase_error, 0.0, atol=1.5)
    assert np.all(sweep.valid()) and not np.any(sweep.halted())
    assert np.all(sweep.stuck_fraction == 0.0)
    # A linear response: what is not fundamental is below 1 % (seen <= 0.3 %).
    assert np.all(sweep.distortion < 0.01)


def test_adding_the_orifice_pressure_sensitivity_closes_the_gap(
    friction_free_sweep, payload: RigidPayload
) -> None:
    # With C_P in C_1 the remaining effects are second order: seen within 0.6 % and 0.22 deg.
    actuator, sweep = friction_free_sweep
    c_p = _orifice_pressure_sensitivity(actuator, sweep.frequency, sweep.amplitude)
    model = _linear_velocity_response(
        actuator, payload, sweep.frequency, sweep.mean_pressure, c_p
    )
    np.testing.assert_allclose(sweep.magnitude(), np.abs(model), rtol=0.01)
    np.testing.assert_allclose(np.angle(sweep.response / model, deg=True), 0.0, atol=0.5)


def test_end_stop_contact_is_reported(frictionless: ActuatorParameters, payload) -> None:
    # At rated current and 1 Hz the ram would swing +-0.22 m, past the 0.127 m half stroke.
    sweep = simulate_frequency_response(frictionless, payload, [1.0, 10.0], 10.0 * MILLIAMP)
    assert sweep.end_stop.tolist() == [True, False]
    assert sweep.valid().tolist() == [False, True]


# ----- (c) with friction: amplitude dependence and static friction halting motion -------------


@pytest.fixture(scope="module")
def friction_sweeps(thesis: ActuatorParameters):
    # No damper and no payload: the case of the thesis's remark that static friction halts
    # motion "above approximately 20 hz" (Figs. 4-3/4-4, M_L = 0, ~125 psia supply).
    actuator = thesis.with_overrides(damper_installed=False)
    load = RigidPayload(mass=0.0)
    frequency = np.array([3.0, 5.0, 20.0, 30.0, 35.0, 40.0])
    sweeps = {}
    for milliamps in (1.0, 5.0):
        for name, params in (("friction", actuator), ("free", actuator.without_friction())):
            sweeps[name, milliamps] = simulate_frequency_response(
                params, load, frequency, milliamps * MILLIAMP
            )
    return sweeps


def test_friction_makes_the_response_amplitude_dependent(friction_sweeps) -> None:
    # Relative amplitude ratio = |v/I| with friction over |v/I| without, same amplitude.
    # Seen at 3 and 5 Hz: 0.90 and 0.82 at 1 mA, 0.98 and 0.97 at 5 mA; the ram sticks at
    # each reversal for 33 % and 44 % of the time at 1 mA, 9 % at 5 mA.
    ratio = {
        ma: friction_sweeps["friction", ma].magnitude() / friction_sweeps["free", ma].magnitude()
        for ma in (1.0, 5.0)
    }
    low = slice(0, 2)
    assert np.all(ratio[1.0][low] < ratio[5.0][low] - 0.05)
    assert np.all(ratio[5.0][low] > 0.95)
    stuck_small = friction_sweeps["friction", 1.0].stuck_fraction[low]
    stuck_large = friction_sweeps["friction", 5.0].stuck_fraction[low]
    assert np.all(stuck_small > stuck_large + 0.2)


def test_static_friction_halts_motion_at_high_frequency(friction_sweeps) -> None:
    # The model agrees with the thesis at half rated current: at 5 mA the ram still moves at
    # 20 Hz (stuck 16 % of the time) and stays stuck throughout at 30-40 Hz, where the air
    # spring passes too little force to overcome stiction. The limit moves with amplitude:
    # at 1 mA motion has stopped by 20 Hz already (by 8 Hz, in a finer sweep).
    large, small = friction_sweeps["friction", 5.0], friction_sweeps["friction", 1.0]
    high = slice(3, 6)
    assert large.stuck_fraction[2] < 0.5 and not large.halted()[2]
    for sweep in (large, small):
        assert np.all(sweep.stuck_fraction[high] >= 0.99)
        assert np.all(sweep.halted()[high])
        assert np.all(sweep.velocity_amplitude[high] < 1e-6)
        # Halted points keep their (zero) numbers, but are no response to fit.
        assert not np.any(sweep.usable()[high])
    assert small.halted()[2]
    # The friction-free actuator still responds there: it is the friction that halts it.
    assert np.all(friction_sweeps["free", 5.0].stuck_fraction == 0.0)


# ----- (d) files and JSON ---------------------------------------------------------------------


def _example_response() -> SimulatedFrequencyResponse:
    frequency = np.array([1.0, 2.0, 5.0, 10.0, 20.0, 40.0])
    response = np.array([130.0, 135.0 - 40j, 80.0 - 150j, -50.0 - 20j, -8.0 + 2.0j, 0.0])
    return SimulatedFrequencyResponse(
        frequency=frequency,
        response=response,
        velocity_amplitude=np.abs(response) * 1e-3,
        stuck_fraction=[0.0, 0.1, 0.0, 0.05, 0.2, 1.0],
        distortion=[0.01, 0.2, 0.02, 0.03, 0.1, math.nan],
        end_stop=[True, False, False, False, False, False],
        mean_pressure=np.full(6, 481.6e3),
        amplitude=1e-3,
        label="example",
    )


def _read(path) -> tuple[list[str], np.ndarray]:
    with path.open(newline="", encoding="utf-8") as stream:
        rows = list(csv.reader(stream))
    return rows[0], np.array(rows[1:], dtype=float)


def test_frequency_response_csv_round_trip(tmp_path) -> None:
    sweep = _example_response()
    header, table = _read(sweep.to_frequency_response_csv(tmp_path / "all.csv", usable_only=False))
    assert tuple(header) == FREQUENCY_RESPONSE_COLUMNS
    assert header == ["frequency [Hz]", "magnitude [m/s/A]", "phase [deg]"]
    np.testing.assert_allclose(table[:, 0], sweep.frequency, rtol=1e-11)
    np.testing.assert_allclose(table[:, 1], sweep.magnitude(), rtol=1e-11)
    np.testing.assert_allclose(table[:, 2], sweep.phase_deg(), rtol=1e-11)
    read_back = table[:, 1] * np.exp(1j * np.radians(table[:, 2]))
    np.testing.assert_allclose(read_back[:-1], sweep.response[:-1], rtol=1e-10)
    # The phase is unwrapped: -50 - 20j follows 80 - 150j at -158 deg, not +158.
    assert table[3, 2] == pytest.approx(-180.0 + math.degrees(math.atan2(20.0, 50.0)))
    # The halted point has no phase.
    assert math.isnan(table[-1, 2])


def test_frequency_response_csv_keeps_usable_points(tmp_path) -> None:
    sweep = _example_response()
    path = sweep.to_frequency_response_csv(tmp_path / "usable.csv")
    _, table = _read(path)
    # Dropped: the end-stop point (1 Hz) and the halted one (40 Hz).
    np.testing.assert_allclose(table[:, 0], [2.0, 5.0, 10.0, 20.0])
    data = read_frequency_response(path)
    np.testing.assert_allclose(data.response, sweep.response[1:5], rtol=1e-10)


def test_full_csv_carries_the_flags(tmp_path) -> None:
    sweep = _example_response()
    header, table = _read(sweep.to_csv(tmp_path / "full.csv"))
    assert tuple(header) == CSV_COLUMNS
    assert header[:3] == ["frequency [Hz]", "magnitude [m/s/A]", "phase [deg]"]
    assert header[3:] == [
        "velocity_amplitude [m/s]", "stuck_fraction [1]", "distortion [1]", "end_stop [1]"
    ]
    np.testing.assert_allclose(table[:, 4], sweep.stuck_fraction)
    np.testing.assert_array_equal(table[:, 6], [1, 0, 0, 0, 0, 0])


def test_as_dict_is_json(friction_free_sweep) -> None:
    for sweep in (_example_response(), friction_free_sweep[1]):
        data = json.loads(json.dumps(sweep.as_dict(), allow_nan=False))
        assert data["frequency"] == sweep.frequency.tolist()
        assert data["valid"] == sweep.valid().tolist()
    assert data["label"] == "thesis1983, 0.5 mA"


# ----- (e) bad input ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"frequencies": []}, "frequencies"),
        ({"frequencies": [1.0, 0.0]}, "frequencies[1]"),
        ({"frequencies": [-2.0]}, "frequencies[0]"),
        ({"frequencies": [math.nan]}, "frequencies[0]"),
        ({"frequencies": [1.0, math.inf]}, "frequencies[1]"),
        ({"amplitude": 0.0}, "amplitude"),
        ({"amplitude": -1e-3}, "amplitude"),
        ({"amplitude": math.nan}, "amplitude"),
        ({"amplitude": 12e-3}, "amplitude"),
        ({"offset": 6e-3, "amplitude": 5e-3}, "offset"),
        ({"offset": -8e-3, "amplitude": 5e-3}, "offset"),
        ({"settle_cycles": 0}, "settle_cycles"),
        ({"measure_cycles": 0}, "measure_cycles"),
        ({"measure_cycles": 2.5}, "measure_cycles"),
        ({"load": Immobilized()}, "load"),
        ({"load": FreeMass(mass=1.0, position=0.01, velocity=0.0, contact_stiffness=1e6)},
         "load"),
    ],
)
def test_bad_input_names_its_field(thesis, payload, changes, field) -> None:
    arguments = {"load": payload, "frequencies": [1.0, 5.0], "amplitude": 1e-3} | changes
    with pytest.raises(ParameterError) as caught:
        simulate_frequency_response(thesis, **arguments)
    assert caught.value.field == field
    assert field.split("[")[0] in str(caught.value)


def test_saturating_offset_says_so(thesis, payload) -> None:
    with pytest.raises(ParameterError, match="saturate the spool"):
        simulate_frequency_response(thesis, payload, [5.0], 5e-3, offset=6e-3)
