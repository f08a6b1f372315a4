"""Pneumatic lines and the regulator's droop against their closed forms; their parameter tables."""

from __future__ import annotations

import math
from importlib.resources import files
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import root

from phact.control import ImpedanceController, OpenLoop
from phact.elements.line import BLASIUS_COEFFICIENT, bore_area, hagen_poiseuille_drop
from phact.engine import RK4, Recording, ScipyReference
from phact.engine.exponential import plan_of
from phact.errors import ParameterError
from phact.lines import LumpedLine, NoLine
from phact.lines.lumped import WAVE_PHASE_PER_STEP, ladder_frequency, lumped_derivatives
from phact.loads import Immobilized
from phact.model.timescales import line_filling_rate, line_step_limit
from phact.parameters import load_parameter_set
from phact.parameters.export import write_parameter_set
from phact.parameters.reference import reference_variables
from phact.scenario import load_scenario
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.supplies import IdealSupply, Regulator
from phact.valves import SpoolValve

ROOT = Path(__file__).resolve().parents[2]
AIR_R = 287.0
ROOM = 293.0  # K
PSI = 6894.757293168361  # Pa


def _rates(line: LumpedLine, y: np.ndarray, entering: float, chamber: float) -> np.ndarray:
    """Both lines' rates, the left one fed ``entering`` kg/s and ending at ``chamber`` Pa
    (rho_av = 1, so a volume flow at rho_av is the mass flow); the right one at rest."""
    dy = np.zeros_like(y)
    lumped_derivatives(entering, 0.0, chamber, chamber, 1.0, AIR_R, ROOM, y, 0,
                       line.parameters(), 0, dy)
    return dy


# --- the line alone: its linear response against the closed forms -----------------------------

@pytest.mark.parametrize(("segments", "tolerance"), [(8, 2e-3), (32, 1.2e-4)])
def test_lossless_line_rings_at_the_quarter_wave_frequency(segments, tolerance) -> None:
    """Closed at the valve (a shut opening passes nothing) and open into a chamber held at its
    pressure, a lossless line's first resonance is c / (4 L); the N-segment ladder's is
    (2 N c / L) sin(pi / 4N) / 2 pi exactly, low by (pi / 4N)^2 / 6: 0.16 % at N = 8, 0.01 %
    at N = 32. 2 m of line at 293 K, c = sqrt(1.4 R T) = 343 m/s: 42.9 Hz."""
    line = LumpedLine(length=2.0, diameter=0.004, segments=segments, viscosity=0.0)
    rest = line.initial_state_at(6e5, 6e5)
    n = 2 * segments
    jacobian = np.zeros((n, n))
    for j in range(n):
        nudge = 1.0 if j < segments else 1e-6
        moved = rest.copy()
        moved[j] += nudge
        jacobian[:, j] = (_rates(line, moved, 0.0, 6e5) - _rates(line, rest, 0.0, 6e5))[:n] / nudge
    eigenvalues = np.linalg.eigvals(jacobian)
    assert np.max(np.abs(eigenvalues.real)) < 1e-9 * np.max(np.abs(eigenvalues))  # lossless
    first = np.min(np.abs(eigenvalues.imag)) / (2.0 * math.pi)
    speed = line.sound_speed(AIR_R, ROOM)
    assert speed == pytest.approx(343.1, abs=0.1)
    assert first == pytest.approx(ladder_frequency(segments, 2.0, speed), rel=1e-9)
    assert first == pytest.approx(speed / 8.0, rel=tolerance)


def test_a_pressure_step_crosses_the_line_in_its_length_over_c() -> None:
    """The chamber's pressure steps by dP at t = 0; the valve's end, closed, sees the wave after
    L / c and reflects it, doubling it there. The lumped line's front reaches dP at the valve
    end within one segment's travel time l / c of L / c (its dispersion spreads the front)."""
    length, segments = 2.0, 32
    line = LumpedLine(length=length, diameter=0.004, segments=segments, viscosity=0.0)
    speed = line.sound_speed(AIR_R, ROOM)
    step, start = 1e4, 6e5
    h = line.segment_length / (20.0 * speed)
    y, t, crossed = line.initial_state_at(start, start), 0.0, None
    while crossed is None and t < 2.0 * length / speed:
        k1 = _rates(line, y, 0.0, start + step)
        k2 = _rates(line, y + 0.5 * h * k1, 0.0, start + step)
        k3 = _rates(line, y + 0.5 * h * k2, 0.0, start + step)
        k4 = _rates(line, y + h * k3, 0.0, start + step)
        y = y + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        t += h
        if y[0] - start >= step:
            crossed = t
    assert crossed is not None
    assert abs(crossed - length / speed) < line.segment_length / speed


@pytest.mark.parametrize("reynolds", [500.0, 5000.0])
def test_steady_flow_drops_the_hagen_poiseuille_or_blasius_pressure(reynolds) -> None:
    """The model's steady state with m kg/s entering and the chamber at P0: every face passes
    m, and the valve's end (the first segment's centre, L - l/2 from the chamber) stands above
    the chamber by the tube's friction loss over that length: Hagen-Poiseuille's
    128 mu L m / (pi rho D^4) in laminar flow (Re = 500), Blasius's f L m^2 / (2 rho A^2 D),
    f = 0.316 Re^-1/4, in turbulent flow (Re = 5000), at the line's mean density (the density
    falls along the line by the drop over P0, 1e-4 and 3e-3 here)."""
    segments, length, diameter, viscosity, chamber = 8, 3.0, 0.004, 1.8e-5, 6e5
    line = LumpedLine(length=length, diameter=diameter, segments=segments, viscosity=viscosity)
    area = bore_area(diameter)
    flow = reynolds * area * viscosity / diameter

    def residual(unknowns: np.ndarray) -> np.ndarray:
        y = line.initial_state_at(chamber, chamber)
        y[:segments] = chamber + unknowns[:segments]
        y[segments:2 * segments] = flow * (1.0 + unknowns[segments:])
        dy = _rates(line, y, flow, chamber)
        return np.concatenate([dy[:segments] / 1e6, dy[segments:2 * segments] / flow / 1e3])

    solution = root(residual, np.zeros(2 * segments), tol=1e-14)
    assert np.max(np.abs(residual(solution.x))) < 1e-12
    assert np.allclose(solution.x[segments:], 0.0, atol=1e-9)
    drop = solution.x[0]
    span = length - 0.5 * line.segment_length
    density = (chamber + 0.5 * drop) / (AIR_R * ROOM)
    if reynolds < 1190.0:
        expected = hagen_poiseuille_drop(flow, span, diameter, viscosity, density)
        assert expected == pytest.approx(31.9, rel=1e-2)
    else:
        friction = BLASIUS_COEFFICIENT * reynolds**-0.25
        expected = friction * span * flow**2 / (2.0 * density * area**2 * diameter)
    assert drop == pytest.approx(expected, rel=1e-4)


# --- the line and the supply in the actuator -------------------------------------------------

def test_no_line_and_an_ideal_supply_are_the_thesis(thesis) -> None:
    assert thesis.line == NoLine() and thesis.supply == IdealSupply()
    assert thesis.with_parts(line=NoLine(), supply=IdealSupply()) == thesis
    assert not thesis.with_parts(line=LumpedLine(length=2.0, diameter=0.004)).thesis_parts
    assert not thesis.with_parts(supply=Regulator(droop=3e4, volume=2e-5)).thesis_parts


def test_a_line_has_its_states_named_and_starts_at_rest(thesis) -> None:
    line = LumpedLine(length=2.0, diameter=0.004, segments=3)
    assert line.N_STATES == 12 and LumpedLine.N_STATES == 0
    assert line.STATE_NAMES[:4] == ("line_left_pressure_1", "line_left_pressure_2",
                                    "line_left_pressure_3", "line_left_flow_1")
    assert line.STATE_NAMES[-1] == "line_right_flow_3"
    sim = Simulation(thesis.with_parts(line=line), Immobilized(), OpenLoop(Step(0.0)),
                     InitialState(pressure_left=5e5, pressure_right=4e5))
    y = sim.state_vector()
    assert y.size == 5 + 12
    assert list(y[5:8]) == [5e5] * 3 and list(y[11:14]) == [4e5] * 3
    assert not np.any(y[8:11]) and not np.any(y[14:17])


@pytest.mark.parametrize("line", [NoLine(), LumpedLine(length=2.0, diameter=0.004)])
def test_regulator_droops_a_blocked_rams_null_flow_as_its_closed_form(thesis, line) -> None:
    """An underlapped valve at null feeds and vents each chamber through equal openings w u: at
    steady state P = (P_v + P_atm)/2 in each, each passing Q = C_d w u sqrt((P_v - P_atm)/rho),
    and the regulator delivers P_v = P_s - R_reg 2 rho Q, R_reg = droop / rated flow. With
    s = sqrt(P_v - P_atm): s^2 + beta s - (P_s - P_atm) = 0, beta = 2 R_reg C_d w u sqrt(rho).
    Lines carry no steady flow, so they change nothing at steady state."""
    underlap, droop = 2e-4, 5.0 * PSI
    regulator = Regulator(droop=droop, volume=2e-5)
    params = thesis.with_parts(valve=SpoolValve(underlap=underlap), supply=regulator,
                               line=line)
    cd, w, rho = thesis.discharge_coefficient, thesis.port_width, thesis.average_density
    supply, atmosphere = thesis.supply_pressure, thesis.atmospheric_pressure
    rated = cd * w * thesis.max_spool_position * math.sqrt(2.0 * rho * (supply - atmosphere))
    resistance = regulator.resistance(supply, atmosphere, cd, w * thesis.max_spool_position,
                                      rho)
    assert resistance == pytest.approx(droop / rated, rel=1e-12)
    beta = 2.0 * resistance * cd * w * underlap * math.sqrt(rho)
    root_s = 0.5 * (-beta + math.sqrt(beta**2 + 4.0 * (supply - atmosphere)))
    at_valve = atmosphere + root_s**2
    sim = Simulation(params, Immobilized(), OpenLoop(Step(0.0)),
                     InitialState.at_pressure(0.5 * (supply + atmosphere)))
    result = sim.run(2.0)
    # The null flow is 2 (u / z_max) sqrt((P_v - P_atm) / (2 (P_s - P_atm))) = 0.539 of the
    # rated flow (u / z_max = 0.386, P_v 2.2 % of P_s - P_atm below supply), so the droop is too.
    assert supply - at_valve == pytest.approx(0.539 * droop, rel=2e-3)
    assert result["supply_droop"][-1] == pytest.approx(supply - at_valve, rel=1e-5)
    mean = 0.5 * (at_valve + atmosphere)
    assert result["pressure_left"][-1] == pytest.approx(mean, rel=1e-6)
    assert result["pressure_right"][-1] == pytest.approx(mean, rel=1e-6)


def test_the_wave_limit_keeps_the_waves_at_2_5_rad_a_step_and_agrees_with_the_reference(
        thesis, payload) -> None:
    """The waves are propagated exactly (``phact.engine.exponential``), so the line's own step
    limit is its highest wave advancing WAVE_PHASE_PER_STEP = 2.5 rad a step: 2 m in
    8 segments (l = 0.25 m, c = 340.7 m/s at T*), b_8 = (c / l) 2 sin(15 pi / 32) = 2714 rad/s,
    0.921 ms, against the 73.4 us of resolving 2 c / l explicitly at 1/5 of its time scale
    (and below the thesis actuator's own 1.3 ms). At that step RK4 would not keep the waves
    (every one past RK4_STABLE_PHASE), so the run takes the exponential step, and it agrees with
    the tight reference to 1e-4 of the peak chamber pressure and of the valve end's, and to
    1e-3 of the ram's travel (the force loop with the thesis's payload, its chambers started
    apart so that every wave rings)."""
    line = LumpedLine(length=2.0, diameter=0.004)
    params = thesis.with_parts(line=line).without_friction()
    speed = line.sound_speed(thesis.gas_constant, thesis.supply_temperature)
    kf = 0.5  # k_f = K_a K_F A_p P* / I* (B.3), a stable force loop
    force_gain = kf * thesis.rated_current / (thesis.piston_area * thesis.supply_pressure)
    controller = ImpedanceController(Step(0.0), stiffness=0.0, force_gain=force_gain)
    sim = Simulation(params, payload, controller,
                     InitialState(pressure_left=0.85 * thesis.supply_pressure,
                                  pressure_right=0.75 * thesis.supply_pressure))
    step = line_step_limit(params)
    highest = speed / line.segment_length * 2.0 * math.sin(15.0 * math.pi / 32.0)
    assert step == pytest.approx(WAVE_PHASE_PER_STEP / highest, rel=1e-12)
    assert step == pytest.approx(0.9217e-3, rel=1e-3)
    # The default is shorter still: the valve filling the line's first segment (next test).
    assert sim.default_step() == pytest.approx(1.0 / (5.0 * line_filling_rate(params)))
    p = sim.parameter_vector()
    assert plan_of(sim.kernels.linear_part(p), step)[0] == 2.0  # both lines, exponentially
    recording = Recording(interval=16 * step)
    duration = 7 * 16 * step  # about 0.1 s in whole rows, so both runs end at the same time
    run = sim.run(duration, RK4(step=step), recording)
    reference = sim.run(duration, ScipyReference(rtol=1e-10), recording)
    np.testing.assert_allclose(run["time"], reference["time"], rtol=1e-12, atol=1e-15)
    for name, tolerance in (("pressure_left", 1e-4), ("pressure_right", 1e-4),
                            ("line_left_pressure_1", 1e-4), ("position", 1e-3)):
        peak = np.max(np.abs(reference[name]))
        assert np.max(np.abs(run[name] - reference[name])) < tolerance * peak, name


def test_the_default_step_fills_the_line_as_the_reference_does() -> None:
    """The valve's fully open supply edge fills the rig's first line segment (4 mm bore, 0.5 m:
    6.3 cm^3) at n R T rho_av (dQ/dP) / (A l) = 430 1/s at 0.8 of the supply (ISO 6358, C =
    1.335e-8 m^3/(s Pa), b = 0.582); the default step is 1/5 of its time scale, 0.46 ms, not
    the wave limit's 1.85 ms. Fig. 3-12's test (the ram immobilized at rated current) drives
    that segment toward the supply, where the law's slope grows without bound: at the default
    step its steady force f_out is within 0.4 % of the tight reference's 0.8174 (at 1.6 ms it
    was 0.770, 6 % low)."""
    from phact.experiments.rig_calibration import steady_value

    rig = load_parameter_set("thesis1983_rig")
    assert line_filling_rate(rig) == pytest.approx(430.4, rel=1e-3)
    current = reference_variables(rig).current
    sim = Simulation(rig, Immobilized(), OpenLoop(Step(current)), InitialState.at_null(rig))
    assert sim.default_step() == pytest.approx(0.4646e-3, rel=1e-3)
    scale = rig.piston_area * reference_variables(rig).pressure

    def f_out(result) -> float:
        return steady_value(result.time, result["sensor_force"]) / scale

    reference = f_out(sim.run(0.3, ScipyReference(rtol=1e-9)))
    assert reference == pytest.approx(0.8174, abs=2e-4)
    assert f_out(sim.run(0.3)) == pytest.approx(reference, rel=4e-3)


def _ringing(sim: Simulation, duration: float) -> tuple[float, float, float]:
    """(peak-to-peak sensor force in the run's second fifth, in its last fifth, N; the
    dominant frequency of the last half, Hz)."""
    result = sim.run(duration)
    t, force = np.asarray(result["time"]), np.asarray(result["sensor_force"])
    fifth = duration / 5.0
    early = np.ptp(force[(t >= fifth) & (t < 2.0 * fifth)])
    late = np.ptp(force[t >= 4.0 * fifth])
    tail = force[t >= 0.5 * duration] - np.mean(force[t >= 0.5 * duration])
    spectrum = np.abs(np.fft.rfft(tail * np.hanning(tail.size)))
    frequencies = np.fft.rfftfreq(tail.size, t[1] - t[0])
    return early, late, frequencies[1 + np.argmax(spectrum[1:])]


def test_a_line_makes_the_force_loop_ring_at_its_quarter_wave_frequency(thesis) -> None:
    """Section 4.4.2: the rig oscillated at high force gain where neither of the thesis's
    models did, "most likely due to ... transport delay in the air supply lines", and a lower
    supply allowed a higher gain. The example's pure force loop (k_f = 4, 0.30 mA/lbf, the
    ram sliding) settles without lines (its peak-to-peak force falls a thousandfold); with
    2 m of 4 mm line it rings up (the small-signal limit is k_f = 1.54) at the line's
    quarter-wave frequency c / (4 L) = 43 Hz, within 10 %; at a 10 psig supply the same
    dimensional gain is stable again."""
    scenario = load_scenario(ROOT / "examples" / "force_feedback_lines.toml")
    sim = scenario.simulation
    line = sim.actuator.line
    assert isinstance(line, LumpedLine)
    assert (line.length, line.diameter) == pytest.approx((2.0, 0.004))
    early, late, frequency = _ringing(sim, 1.0)
    assert late > early
    quarter = line.sound_speed(thesis.gas_constant, thesis.supply_temperature) / 8.0
    assert frequency == pytest.approx(quarter, rel=0.1)
    bare = Simulation(sim.actuator.with_parts(line=NoLine()), sim.load, sim.controller,
                      sim.initial)
    early, late, _ = _ringing(bare, 1.0)
    assert late < 1e-3 * early
    low = sim.actuator.with_supply_pressure(thesis.atmospheric_pressure + 10.0 * PSI)
    held = InitialState(pressure_left=0.81 * low.supply_pressure,
                        pressure_right=0.79 * low.supply_pressure)
    early, late, _ = _ringing(Simulation(low, sim.load, sim.controller, held), 1.0)
    assert late < 0.1 * early


def test_phact_simulate_runs_the_example_without_a_linear_verdict(tmp_path) -> None:
    """The linear model describes no line, so it gives no verdict on the run (it would refuse
    to linearize the set) and the command runs it."""
    from typer.testing import CliRunner

    from phact.analysis.linear.simulation_stability import predicted_instability
    from phact.cli import app

    path = ROOT / "examples" / "force_feedback_lines.toml"
    assert predicted_instability(load_scenario(path).simulation) is None
    outcome = CliRunner().invoke(app, ["simulate", str(path), "--out", str(tmp_path / "r.csv")])
    assert outcome.exit_code == 0, outcome.output
    header = (tmp_path / "r.csv").read_text().splitlines()[0]
    assert "line_left_pressure_1" in header and "line_right_flow_8" in header


# --- parameter files -------------------------------------------------------------------------

def _set_with(tmp_path, table: str) -> Path:
    text = files("phact.parameters").joinpath("sets/thesis1983.toml").read_text()
    path = tmp_path / "lines.toml"
    path.write_text(text + "\n" + table)
    return path


LINE_TABLE = """[line]
kind = "lumped"
length = { value = "2 m", source = "rig drawing" }
diameter = { value = "4 mm", source = "tube catalogue" }
segments = { value = 6, source = "chosen" }
"""
SUPPLY_TABLE = """[supply]
kind = "regulator"
droop = { value = "5 psi", source = "regulator data sheet" }
volume = { value = "20 cm**3", source = "hose and manifold" }
"""


def test_parameter_file_chooses_a_line_and_a_regulator_and_exports_them(tmp_path) -> None:
    params = load_parameter_set(_set_with(tmp_path, LINE_TABLE + SUPPLY_TABLE))
    assert params.line == LumpedLine(length=2.0, diameter=0.004, segments=6)
    assert params.supply.droop == pytest.approx(5.0 * PSI, rel=1e-12)
    assert params.supply.volume == pytest.approx(2e-5, rel=1e-12)
    assert params.sources["line.length"] == "rig drawing"
    again = load_parameter_set(write_parameter_set(params, tmp_path / "again.toml"))
    assert again.line == params.line and again.line.N_STATES == 24
    assert again.supply.droop == pytest.approx(params.supply.droop, rel=1e-8)
    assert again.sources["supply.droop"] == "regulator data sheet"


@pytest.mark.parametrize(("table", "field", "words"), [
    ('[line]\nkind = "lumped"\nlength = { value = "-1 m", source = "x" }\n'
     'diameter = { value = "4 mm", source = "x" }\n', "line.length", "> 0"),
    ('[line]\nkind = "lumped"\nlength = { value = "1 m", source = "x" }\n'
     'diameter = { value = "0 mm", source = "x" }\n', "line.diameter", "> 0"),
    ('[line]\nkind = "lumped"\nlength = { value = "1 m", source = "x" }\n', "line.diameter",
     "required"),
    ('[line]\nkind = "lumped"\nlength = { value = "1 m", source = "x" }\n'
     'diameter = { value = "4 mm", source = "x" }\nsegments = { value = 0, source = "x" }\n',
     "line.segments", ">= 1"),
    ('[line]\nkind = "lumped"\nlength = { value = "1 m", source = "x" }\n'
     'diameter = { value = "4 mm", source = "x" }\nsegments = { value = 2.5, source = "x" }\n',
     "line.segments", "whole number"),
    ('[line]\nkind = "lumped"\nlength = { value = "1 m", source = "x" }\n'
     'diameter = { value = "4 mm", source = "x" }\nviscosity = { value = "-1 Pa*s", source = '
     '"x" }\n', "line.viscosity", ">= 0"),
    ('[line]\nkind = "pipe"\n', "line.kind", "lumped"),
    ('[supply]\nkind = "regulator"\ndroop = { value = "0 psi", source = "x" }\n'
     'volume = { value = "20 cm**3", source = "x" }\n', "supply.droop", "> 0"),
    ('[supply]\nkind = "regulator"\ndroop = { value = "5 psi", source = "x" }\n',
     "supply.volume", "required"),
])
def test_bad_line_and_supply_tables_name_the_field(tmp_path, table, field, words) -> None:
    with pytest.raises(ParameterError) as caught:
        load_parameter_set(_set_with(tmp_path, table))
    assert field in str(caught.value)
    assert words in str(caught.value)


def test_linearize_refuses_a_set_with_a_line_or_a_regulator(thesis) -> None:
    from phact.analysis.linear.linearize import linearize

    with pytest.raises(ParameterError, match=r"line = 'lumped'"):
        linearize(thesis.with_parts(line=LumpedLine(length=2.0, diameter=0.004)))
    with pytest.raises(ParameterError, match=r"supply = 'regulator'"):
        linearize(thesis.with_parts(supply=Regulator(droop=3e4, volume=2e-5)))
