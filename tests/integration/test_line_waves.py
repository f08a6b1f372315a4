"""A line's waves in the compiled engine: propagated exactly, against closed forms and references.

The exponential step (``phact.engine.exponential``) is checked on its own against the exact
solution of a forced lossless line, and in the compiled system against the linear response of
the Jacobian (``exp(J t)``) and against the tight SciPy reference, on the rig set and at the
corners of the lengths (0.3-3 m) and bores (3-6 mm) the rig's line may have.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

from phact.analysis.testbench.small_signal import rest_jacobian
from phact.control import ImpedanceController, OpenLoop, PositionFeedback
from phact.engine import RK4, Recording, ScipyReference
from phact.engine.exponential import (
    RK4_ACCURATE_PHASE,
    coefficients,
    linear_plan,
    plan_of,
    stage_blocks,
)
from phact.lines import LumpedLine, NoLine
from phact.lines.lumped import lumped_derivatives, resolved_modes
from phact.lines.waves import ladder_operator, wave_modes
from phact.loads import Immobilized, ShakenPayload
from phact.model.timescales import line_filling_rate, line_step_limit
from phact.parameters import load_parameter_set, load_payload
from phact.parameters.reference import reference_variables
from phact.signals import Step
from phact.simulation import InitialState, Simulation, run_batch
from phact.units import convert

RIG = "thesis1983_rig"
AIR_R, ROOM = 287.0, 293.0


@pytest.fixture(scope="module")
def rig():
    return load_parameter_set(RIG)


def _omega(frequencies: np.ndarray) -> np.ndarray:
    size = 2 * frequencies.size
    omega = np.zeros((size, size))
    for j, b in enumerate(frequencies):
        omega[2 * j, 2 * j + 1], omega[2 * j + 1, 2 * j] = b, -b
    return omega


# --- the modes ---------------------------------------------------------------------------------

@pytest.mark.parametrize("segments", [1, 2, 3, 8, 32])
def test_wave_modes_are_the_ladder_in_real_schur_form(segments) -> None:
    """modes @ Omega @ inverse is the dimensionless ladder; |b_j| = 2 sin((2j - 1) pi / 4N);
    the modes are orthogonal in the line's energy norm, so no worse conditioned than the
    weights' ratio sqrt(2) (the last face's half inertance)."""
    frequencies, modes, inverse = wave_modes(segments)
    operator = ladder_operator(segments)
    assert np.allclose(modes @ _omega(frequencies) @ inverse, operator, rtol=0, atol=1e-13)
    assert np.allclose(modes @ inverse, np.eye(2 * segments), rtol=0, atol=1e-13)
    expected = 2.0 * np.sin((2 * np.arange(1, segments + 1) - 1) * math.pi / (4 * segments))
    assert np.allclose(np.abs(frequencies), expected, rtol=1e-12)
    assert np.linalg.cond(modes) == pytest.approx(math.sqrt(2.0), rel=1e-9)


def test_linear_part_is_the_lossless_lines_jacobian_in_si() -> None:
    """The line's kernel without friction, the valve shut and the chamber held, is linear: its
    Jacobian is the linear part the engine propagates, b_j in rad/s (1 m in 2 segments:
    (2 N c / L) sin(pi / 8) = 83.5 Hz at 293 K)."""
    line = LumpedLine(length=1.0, diameter=0.004, segments=2, viscosity=0.0)
    frequencies, modes, inverse, resolved = line.linear_part(AIR_R, ROOM)
    rest = line.initial_state_at(6e5, 6e5)
    size = 2 * line.segments
    jacobian = np.zeros((size, size))
    for j in range(size):
        moved = rest.copy()
        moved[j] += 1.0
        rates = [np.zeros_like(rest), np.zeros_like(rest)]
        for state, out in ((moved, rates[0]), (rest, rates[1])):
            lumped_derivatives(0.0, 0.0, 6e5, 6e5, 1.0, AIR_R, ROOM, state, 0,
                               line.parameters(), 0, out)
        jacobian[:, j] = (rates[0] - rates[1])[:size]
    assert np.allclose(modes @ _omega(frequencies) @ inverse, jacobian, rtol=1e-9,
                       atol=1e-9 * np.abs(jacobian).max())
    speed = line.sound_speed(AIR_R, ROOM)
    assert abs(frequencies[0]) / (2 * math.pi) == pytest.approx(
        4.0 * speed * math.sin(math.pi / 8.0) / (2.0 * math.pi), rel=1e-12)
    assert resolved == 1


def test_a_line_resolves_the_modes_within_5_percent_of_the_tubes() -> None:
    """(4N/((2j - 1) pi)) sin((2j - 1) pi / 4N) of the tube's (2j - 1) c / (4L): N = 2 keeps
    the first (2.6 % low; the second is 21 % low), N = 8 the first three (0.16, 1.4, 3.9 %;
    the fourth 7.7 %), N = 32 the first eleven, N = 1 the first though 10 % low."""
    assert [resolved_modes(n) for n in (1, 2, 3, 8, 32)] == [1, 1, 1, 3, 11]


# --- the step on its own -----------------------------------------------------------------------

def test_coefficients_are_rk4s_without_waves() -> None:
    """With L = 0 every coefficient is RK4's: stages y + h/2 f_n, y + h/2 f_a, y + h f_b, the
    step y + h (f_n + 2 f_a + 2 f_b + f_c) / 6."""
    h = 1.3e-3
    values = coefficients(np.array([0.0]), h)[:, 0]
    rk4 = [h / 2, 0.0, h / 2, 0.0, 0.0, h, h / 6, h / 3, h / 3, h / 6]
    assert np.allclose(values.real, rk4, rtol=1e-15, atol=1e-20)
    assert np.all(values.imag == 0.0)


def _step(plan, rates, y0):
    """One exponential step of the plan's (only) block, as ``_rk4_kernels.advance_exponential``
    stages it, for rates ``rates(y)``."""
    sums = np.zeros(4 * int(plan[1]))
    stage, y = y0.copy(), y0.copy()
    for r in range(4):
        stage_blocks(plan, r, rates(y0 if r == 0 else stage), sums, y0, y if r == 3 else stage)
    return y


@pytest.mark.parametrize("phase", [0.3, 2.5, 12.0])
def test_step_is_exact_for_a_lossless_line_under_constant_forcing(phase) -> None:
    """ETDRK4 is exact where the remainder N is constant: y' = L y + b from y0 gives
    e^(hL) y0 + h phi_1(hL) b whatever the step, here with the highest wave of 1 m in 4
    segments at 0.3, 2.5 and 12 rad a step."""
    line = LumpedLine(length=1.0, diameter=0.004, segments=4, viscosity=0.0)
    frequencies, modes, inverse, _ = line.linear_part(AIR_R, ROOM)
    operator = modes @ _omega(frequencies) @ inverse
    size = operator.shape[0]
    h = phase / abs(frequencies[-1])
    plan = linear_plan([0], frequencies, modes, inverse, h)
    rng = np.random.default_rng(4)
    y0 = np.concatenate([6e5 + 1e3 * rng.standard_normal(size // 2),
                         1e-3 * rng.standard_normal(size // 2)])
    forcing = np.concatenate([1e6 * rng.standard_normal(size // 2),
                              10.0 * rng.standard_normal(size // 2)])
    y = _step(plan, lambda state: operator @ state + forcing, y0)
    augmented = np.zeros((size + 1, size + 1))
    augmented[:size, :size], augmented[:size, size] = operator, forcing
    exact = (expm(h * augmented) @ np.append(y0, 1.0))[:size]
    scale = np.abs(exact - y0)
    assert np.all(np.abs(y - exact) <= 1e-9 * scale.max())


def test_an_equilibrium_is_one_of_the_step_to_the_bit() -> None:
    line = LumpedLine(length=0.3, diameter=0.006, segments=2)
    frequencies, modes, inverse, _ = line.linear_part(AIR_R, ROOM)
    plan = linear_plan([0], frequencies, modes, inverse, 7e-3)
    y0 = np.array([6.1e5, 6.0e5, 1e-4, 1e-4])
    assert np.array_equal(_step(plan, np.zeros_like, y0), y0)


# --- which step a run takes --------------------------------------------------------------------

def _fig3_14(actuator, kx=0.4):
    """Fig. 3-14's position loop (0.1 x* at 10 ms), as chapter 6's figures run it."""
    ref = reference_variables(actuator)
    command = Step(amplitude=0.1 * ref.position, start=0.01)
    controller = PositionFeedback.from_dimensionless(command, kx, ref.position, ref.current)
    return Simulation(actuator, ShakenPayload(mass=load_payload(RIG).mass), controller,
                      InitialState.at_null(actuator))


def _force_loop(actuator, gain_ma_per_lbf=0.05):
    """Sec. 4.4.2's soft impedance controller (30 lbf/ft) below the rig's limit, its payload
    pushed back and forth at 2 Hz by 1.5 times stiction (a hand backdriving the ram)."""
    stiffness = convert(30.0, "lbf/ft", "N/m")
    gain = convert(gain_ma_per_lbf, "mA/lbf", "A/N")
    push = ShakenPayload(mass=load_payload(RIG).mass, force_amplitude=1.5 * actuator.stiction,
                         frequency=2.0)
    rest = 0.8 * actuator.supply_pressure
    return Simulation(actuator, push, ImpedanceController(Step(0.0), stiffness, gain),
                      InitialState(pressure_left=rest, pressure_right=rest))


def _plan(sim):
    return plan_of(sim.kernels.linear_part(sim.parameter_vector()), sim.default_step())


def test_the_rigs_line_sets_the_step_by_its_filling_not_its_waves(rig) -> None:
    """1 m of 4 mm line in 2 segments: the step is the valve filling the first segment
    (1/5 of 1/line_filling_rate, 0.465 ms), shorter than the actuator's own 0.718 ms, and there
    the line's quarter wave advances 0.24 rad a step and its second 0.58: within RK4's accuracy
    and stability, so the run is plain RK4. At 0.3 m the segment's volume, and so the step, is
    0.3 times as large while the waves' phases a step stay the same (both scale with l): RK4
    again. At 3 m the filling bound (1.39 ms) is past the actuator's own step, which rules."""
    sim = _fig3_14(rig)
    assert (rig.line.length, rig.line.diameter, rig.line.segments) == (1.0, 0.004, 2)
    own = _fig3_14(rig.with_parts(line=NoLine())).default_step()
    assert own == pytest.approx(0.7184e-3, rel=1e-3)
    assert sim.default_step() == pytest.approx(1.0 / (5.0 * line_filling_rate(rig)), rel=1e-12)
    assert sim.default_step() == pytest.approx(0.4646e-3, rel=1e-3)
    frequencies = sim.kernels.linear_part(sim.parameter_vector())[1]
    assert abs(frequencies[0]) * sim.default_step() == pytest.approx(0.2423, abs=1e-3)
    assert abs(frequencies[-1]) * sim.default_step() < RK4_ACCURATE_PHASE
    assert _plan(sim)[0] == 0.0
    short = _fig3_14(rig.with_parts(line=LumpedLine(length=0.3, diameter=0.004, segments=2)))
    assert short.default_step() == pytest.approx(0.3 * sim.default_step(), rel=1e-9)
    assert _plan(short)[0] == 0.0
    long = _fig3_14(rig.with_parts(line=LumpedLine(length=3.0, diameter=0.004, segments=2)))
    assert long.default_step() == own
    assert _plan(long)[0] == 0.0


@pytest.mark.parametrize(("length", "diameter", "segments"),
                         [(0.3, 0.004, 2), (1.0, 0.004, 2), (0.3, 0.006, 2), (2.0, 0.004, 8)])
def test_a_nudged_line_rings_as_the_jacobian_says(rig, length, diameter, segments) -> None:
    """A 2 kPa nudge of the left line's first segment, the ram blocked and the valve at null,
    rings as exp(J t) of the compiled system's Jacobian says (the waves, the valve's and the
    chamber's coupling), over 30 ms at the line's own step limit (0.6 to 1.9 ms: 2.5 rad a
    step of the highest wave, or its friction's bound): within 1 % of the nudge at the valve's
    end. RK4 at the same step is 10 to 40 % off (it damps and detunes every wave past ~1 rad a
    step). The default step is shorter still (the valve filling the first segment,
    ``line_filling_rate``); there the plan may leave to RK4 a wave of the lumping's own (past
    the tube's resolved modes), which only needs to stay stable."""
    actuator = rig.with_parts(line=LumpedLine(length=length, diameter=diameter,
                                              segments=segments)).without_friction()
    # At the valve's own null balance: the rest it returns to, so that the Jacobian there is
    # the one the nudge rings about.
    sim = Simulation(actuator, Immobilized(), OpenLoop(Step(0.0)),
                     InitialState.at_null(actuator))
    jacobian = rest_jacobian(sim)
    kernels, p, y0, modes = (sim.kernels, sim.parameter_vector(), sim.state_vector(),
                             sim.mode_vector())
    first = 5 + sim.output_names()[11:].index("line_left_pressure_1")
    nudge = np.zeros_like(y0)
    nudge[first] = 2000.0
    duration = 0.03

    def error(step, exponential):
        h = duration / round(duration / step)
        exact = np.array([(expm(jacobian * t) @ nudge)[first]
                          for t in np.arange(round(duration / h) + 1) * h])
        runs = [RK4(step=h, exponential=exponential).integrate(
            kernels, y, modes, p, duration, Recording(interval=h)) for y in (y0, y0 + nudge)]
        column = 11 + first - 5
        return np.max(np.abs(runs[1].outputs[:, column] - runs[0].outputs[:, column] - exact))

    wave_step = line_step_limit(actuator)
    assert error(wave_step, None) < 0.01 * 2000.0
    assert error(wave_step, False) > 0.1 * 2000.0
    assert sim.default_step() < wave_step


# --- against the tight reference ---------------------------------------------------------------

def _position_error(sim, duration, **solver) -> float:
    """Largest |x - x_ref| over the run, as a fraction of the stroke 2 x half_stroke."""
    recording = Recording(interval=1e-3)
    run = sim.run(duration, RK4(**solver), recording)
    reference = sim.run(duration, ScipyReference(rtol=1e-10), recording)
    error = np.max(np.abs(np.asarray(run["position"]) - np.asarray(reference["position"])))
    return error / (2.0 * sim.actuator.half_stroke)


@pytest.mark.parametrize("scenario", [_fig3_14, _force_loop], ids=["fig3_14", "force_loop"])
def test_the_rig_at_its_default_step_is_within_0_1_percent_of_the_stroke(rig, scenario) -> None:
    """Fig. 3-14's position loop at k_x = 0.4 and the soft force loop pushed at 2 Hz, half a
    second each on the rig set: the ram within 1e-3 of the stroke of the tight reference
    (measured 7e-5 and 1e-6), by RK4 at the rig's default step and by the exponential step
    forced there."""
    sim = scenario(rig)
    assert _position_error(sim, 0.5) < 1e-3
    assert _position_error(sim, 0.5, exponential=True) < 1e-3


@pytest.mark.parametrize("length", [0.3, 3.0])
@pytest.mark.parametrize("diameter", [0.003, 0.006])
def test_the_corners_of_the_lines_range_are_within_0_1_percent_of_the_stroke(
        rig, length, diameter) -> None:
    """The rig with lines of 0.3 and 3 m, 3 and 6 mm bore, in the soft force loop: the ram
    within 1e-3 of the stroke of the tight reference at the default step (0.6 ms at 0.3 m,
    the line's limit, exponentially; the actuator's 1.207 ms at 3 m, by RK4; measured
    under 3e-6)."""
    sim = _force_loop(rig.with_parts(line=LumpedLine(length=length, diameter=diameter,
                                                     segments=2)))
    assert _position_error(sim, 0.5) < 1e-3


def test_a_batch_over_line_lengths_is_its_single_runs_to_the_bit(rig) -> None:
    """Rows of one batch with lines of 0.3, 1 and 3 m (the first exponential, the others RK4
    at the batch's step, the shortest's) and none: each row is its own run at that step."""
    sims = [_force_loop(rig.with_parts(line=LumpedLine(length=length, diameter=0.004,
                                                       segments=2)))
            for length in (0.3, 1.0, 3.0)] + [_force_loop(rig.with_parts(line=NoLine()))]
    step = min(sim.default_step() for sim in sims)
    batch = run_batch(sims, 0.05, RK4(step=step))
    for sim, member in zip(sims, batch, strict=True):
        single = sim.run(0.05, RK4(step=step))
        assert member.channels.keys() == single.channels.keys()
        for name, values in single.channels.items():
            assert np.array_equal(member[name], values), name


def test_the_rigs_oscillation_past_its_force_limit_is_the_fine_steps(rig) -> None:
    """Sec. 4.4.2 as ``rig_force_loop`` shows it: at 10 times the rig's force-loop limit
    (docs/rig.md: 0.965 mA/lbf, the pair crossing at 59 Hz) the pushed ram rings. At the
    default step the ringing is the same as at an eighth of it: its sensor force's rms within
    30 % of 59 Hz within 1 %, its strongest frequency above 20 Hz within 0.2 Hz."""
    from phact.experiments.rig import high_frequency_force, oscillation_frequency

    limit, crossing = 2.16865e-4, 59.17  # A/N and Hz: rig_force_loop's nominal limit
    sim = _force_loop(rig, 10.0 * convert(limit, "A/N", "mA/lbf"))
    step = sim.default_step()
    run, fine = sim.run(2.0), sim.run(2.0, RK4(step=step / 8.0))
    assert high_frequency_force(fine, crossing) > 1.0  # it rings, by newtons
    assert high_frequency_force(run, crossing) == pytest.approx(
        high_frequency_force(fine, crossing), rel=0.01)
    assert oscillation_frequency(run) == pytest.approx(oscillation_frequency(fine), abs=0.2)
