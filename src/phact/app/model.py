"""The page's model: from the slider settings to the numbers and curves the page shows.

:func:`evaluate` takes a parameter set (:class:`~phact.app.sets.PageSet`) and the page's
:class:`Settings` (SI) and returns an :class:`Outcome`, each verdict in it saying which run or
model it is of: the chosen scenario's response (a Section 5.5.2 test of the impedance
controller of eq. 5.11) and that run's own verdict (:mod:`phact.app.run_verdict`); the
stiffness and damping the controller reaches on the step-force impedance test of Section 5.5.1
(:func:`~phact.analysis.testbench.impedance_test.measure_impedance`, the test behind Table 5-I,
with the set's payload) and that test's verdict; and the small-signal model at the setting and
over the impedance map (:mod:`phact.app.small_signal`: the compiled system's port at rest, the
spool's lag included, the same model for the map's shading and the verdict), with the air
column's own stiffness (eq. 5.3) beside it. No browser is needed: the page only draws what
this returns.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from phact.analysis.laws.air_spring import natural_stiffness
from phact.analysis.laws.damper import damper_coefficient
from phact.analysis.testbench.impedance_map import impedance_tests
from phact.analysis.testbench.impedance_test import (
    STABLE_VERDICTS,
    VERDICTS,
    ImpedanceMeasurement,
    ImpedanceTest,
    measure_impedances,
)
from phact.analysis.testbench.verdicts import CHAMBER_EMPTIED, DIVERGED
from phact.app.run_verdict import RunVerdict, run_verdict
from phact.app.sets import PageSet
from phact.app.small_signal import MAP_STIFFNESSES, SmallSignal, small_signal
from phact.control import ImpedanceController
from phact.elements.orifice import null_pressure
from phact.engine import Recording
from phact.errors import ParameterError, PhactError, PhysicalRangeError
from phact.experiments.chapter5_catch import CATCH_DURATION, catch_simulation
from phact.experiments.chapter5_dynamics import (
    BUNGEE_REST_POSITION,
    BUNGEE_STIFFNESS,
    RELEASE_DISPLACEMENT,
    SETPOINT_AMPLITUDE,
    SETPOINT_FREQUENCY,
    held_state,
    release_simulation,
)
from phact.loads import RigidPayload, TetheredPayload
from phact.parameters import ActuatorParameters
from phact.result import SimulationResult
from phact.signals import Sine, Step
from phact.simulation import Simulation
from phact.units import convert
from phact.validation import within

__all__ = [
    "MAP_STIFFNESSES",
    "SCENARIOS",
    "Outcome",
    "RunVerdict",
    "Scenario",
    "Settings",
    "actuator_for",
    "evaluate",
    "release_displacement",
    "scenario_settings",
    "scenario_simulation",
]


def _si(value: float, unit: str) -> float:
    return convert(value, unit, {"lbf/ft": "N/m", "lbf*s/ft": "N*s/m",
                                 "mA/lbf": "A/N"}[unit])


@dataclass(frozen=True)
class Settings:
    """What the page's controls say, SI: the scenario's name, the impedance controller's
    stiffness K_x (N/m), damping K_v (N s/m) and force gain K_aK_F (A/N) of eq. 5.11, the
    supply pressure P_s (Pa, absolute), whether the hydraulic damper is fitted, and its
    opening a_d (fraction of A_d*, eq. 5.6)."""

    scenario: str
    stiffness: float
    damping: float
    force_gain: float
    supply_pressure: float
    damper_installed: bool = False
    damper_opening: float = 1.0


@dataclass(frozen=True)
class Scenario:
    """One of the page's scenarios: what it is, its own controller setting (from its example
    file, the thesis's test), how long it runs (s) and how it is built.

    ``build(actuator, payload, controller_settings)`` returns the Simulation;
    ``record_interval`` (s) is None for the default recording (about 2000 samples);
    ``drive_frequency`` (Hz) is the set-point's, for a run that tracks a moving one (its
    verdict is read about the periodic response, :mod:`phact.app.run_verdict`).
    """

    name: str
    description: str
    stiffness: float
    damping: float
    force_gain: float
    duration: float
    build: Callable[[ActuatorParameters, RigidPayload, Settings], Simulation] | None
    record_interval: float | None = None
    drive_frequency: float | None = None


HOLD_FORCE_FRACTION = 0.8
"""The largest held force the hold scenario asks, as a fraction of what the chambers can
carry about the null pressure (so the held state stays inside atmospheric to supply)."""


def release_displacement(actuator: ActuatorParameters, stiffness: float) -> float:
    """Where the hold scenario lets the payload go, m: Fig. 5-6's 1 in, or nearer the
    set-point where holding K_x x there would need more load pressure than the chambers can
    carry about the null pressure (P_L - P_R = -K_x x / A_p, split evenly about 0.8 P_s)."""
    mean = null_pressure(actuator.supply_pressure)
    reach = 2.0 * actuator.piston_area * min(actuator.supply_pressure - mean,
                                             mean - actuator.atmospheric_pressure)
    return min(RELEASE_DISPLACEMENT, HOLD_FORCE_FRACTION * reach / stiffness)


def _hold(actuator: ActuatorParameters, payload: RigidPayload, s: Settings) -> Simulation:
    # Fig. 5-6: released from rest with the controller already holding it.
    return release_simulation(actuator, payload, s.stiffness, s.damping, s.force_gain,
                              release_displacement(actuator, s.stiffness))


def _bungee(actuator: ActuatorParameters, payload: RigidPayload, s: Settings) -> Simulation:
    # Section 5.5.2, p. 97: a 100 lbf/ft cord unstretched 1 in behind the centre, the
    # set-point 2 in sin(2 pi 0.05 Hz t); the run starts where controller and cord balance
    # (K_x (0 - x) = K_e (x - x_e)), the cord's force in the chambers.
    load = TetheredPayload(mass=payload.mass, stiffness=BUNGEE_STIFFNESS,
                           rest_position=BUNGEE_REST_POSITION, damping=payload.damping)
    controller = ImpedanceController(
        Sine(amplitude=SETPOINT_AMPLITUDE, frequency=SETPOINT_FREQUENCY),
        stiffness=s.stiffness, damping=s.damping, force_gain=s.force_gain)
    start = BUNGEE_STIFFNESS * BUNGEE_REST_POSITION / (s.stiffness + BUNGEE_STIFFNESS)
    held = held_state(actuator, start, BUNGEE_STIFFNESS * (start - BUNGEE_REST_POSITION))
    return Simulation(actuator, load, controller, held)


def _catch(actuator: ActuatorParameters, payload: RigidPayload, s: Settings) -> Simulation:
    # Fig. 5-8: a 0.53 slug mass at 1 ft/s strikes the load cell of the ram at rest.
    controller = ImpedanceController(Step(0.0), stiffness=s.stiffness, damping=s.damping,
                                     force_gain=s.force_gain)
    return catch_simulation(actuator, controller)


SCENARIOS: dict[str, Scenario] = {
    scenario.name: scenario for scenario in (
        Scenario("hold a mass",
                 "the thesis's payload held 1 in from the set-point and let go (Fig. 5-6)",
                 _si(300.0, "lbf/ft"), _si(5.0, "lbf*s/ft"), _si(1.0, "mA/lbf"), 1.5, _hold),
        Scenario("step force",
                 "a step force pushes the payload at rest at the set-point: the impedance "
                 "test itself (Section 5.5.1, Table 5-I)",
                 _si(300.0, "lbf/ft"), _si(5.0, "lbf*s/ft"), _si(1.0, "mA/lbf"), 3.0, None),
        Scenario("track against a bungee",
                 "the set-point moves 2 in sin(2 pi 0.05 Hz t) against a 100 lbf/ft cord "
                 "(Section 5.5.2)",
                 _si(2050.0, "lbf/ft"), _si(10.0, "lbf*s/ft"), _si(0.0147, "mA/lbf"), 20.0,
                 _bungee, drive_frequency=SETPOINT_FREQUENCY),
        Scenario("catch a mass",
                 "a 0.53 slug mass at 1 ft/s strikes the load cell of the ram at rest (Fig. 5-8)",
                 _si(518.0, "lbf/ft"), 0.0, _si(0.1, "mA/lbf"), CATCH_DURATION, _catch,
                 record_interval=1e-4),
    )
}
"""The page's scenarios, by name, each with its example file's controller setting."""

def scenario_settings(name: str, supply_pressure: float, damper_installed: bool = False,
                      damper_opening: float = 1.0) -> Settings:
    """The Settings the page starts ``name`` at: its own controller setting."""
    scenario = _scenario(name)
    return Settings(name, scenario.stiffness, scenario.damping, scenario.force_gain,
                    supply_pressure, damper_installed, damper_opening)


def _scenario(name: str) -> Scenario:
    if name not in SCENARIOS:
        raise ParameterError("scenario", name, f"must be one of {', '.join(SCENARIOS)}")
    return SCENARIOS[name]


def actuator_for(page_set: PageSet, settings: Settings) -> ActuatorParameters:
    """The set's actuator at the settings' supply pressure (P_av and rho_av scaled with it)
    and damper; ParameterError naming the field if the set refuses them."""
    actuator = page_set.actuator
    within("supply_pressure", settings.supply_pressure, actuator.atmospheric_pressure
           * actuator.supply_pressure / actuator.average_pressure, math.inf,
           "must be an absolute supply pressure that keeps the mean chamber pressure above "
           "atmospheric")
    actuator = actuator.with_supply_pressure(settings.supply_pressure)
    return actuator.with_overrides(damper_installed=settings.damper_installed,
                                   damper_opening=settings.damper_opening)


@dataclass(frozen=True)
class Outcome:
    """What the page shows for one setting, SI; each verdict says which run or model it is of.

    The run shown: ``time`` (s), ``position`` and ``setpoint`` (m), ``sensor_force`` (N) of
    the scenario's run, or ``run_error`` (the message) if it failed; ``end_stop`` if the ram
    struck a stop; ``run`` its own verdict (:class:`~phact.app.run_verdict.RunVerdict`, None
    when the run could not start). The reached impedance: ``measurement`` of the step-force
    test with the set's payload (its ``verdict``, ``static_stiffness`` N/m, fitted
    ``dynamic_stiffness`` N/m and ``damping`` N s/m), the test the map's plane (Table 5-I) is
    of. The small-signal model at the setting and over the map: ``small_signal``
    (:class:`~phact.app.small_signal.SmallSignal`), None with ``linear_note`` saying why when
    the compiled system has no Jacobian at rest. ``natural_stiffness`` is eq. 5.3 (N/m) and
    ``damper_coefficient`` eq. 5.6's c (N s^2/m^2, 0 without the damper); ``linear_note``
    also says where the damper is felt.
    """

    settings: Settings
    time: np.ndarray
    position: np.ndarray
    setpoint: np.ndarray
    sensor_force: np.ndarray
    run_error: str | None
    end_stop: bool
    run: RunVerdict | None
    measurement: ImpedanceMeasurement
    small_signal: SmallSignal | None
    linear_note: str | None
    natural_stiffness: float
    damper_coefficient: float

    @property
    def stable(self) -> bool:
        """The step-force test's verdict is a stable one (``STABLE_VERDICTS``)."""
        return self.measurement.verdict in STABLE_VERDICTS

    @property
    def map_stiffness(self) -> np.ndarray:
        """The map's stiffnesses K_x, N/m."""
        return MAP_STIFFNESSES


def _payload(page_set: PageSet) -> RigidPayload:
    return RigidPayload(mass=page_set.payload.mass, damping=page_set.payload.damping)


def _impedance_test(actuator: ActuatorParameters, payload: RigidPayload,
                    settings: Settings) -> ImpedanceTest:
    (test,) = impedance_tests(
        actuator, stiffnesses=[settings.stiffness], dampings=[settings.damping],
        force_gains=[settings.force_gain], supply_pressures=[actuator.supply_pressure],
        payload_mass=payload.mass)
    return test


def scenario_simulation(page_set: PageSet, settings: Settings) -> Simulation:
    """The Simulation of the run shown for ``settings`` on ``page_set`` (the step-force
    scenario's is the impedance test's own); ParameterError where it cannot be built."""
    scenario = _scenario(settings.scenario)
    actuator = actuator_for(page_set, settings)
    payload = _payload(page_set)
    if scenario.build is None:
        return _impedance_test(actuator, payload, settings).simulation()
    return scenario.build(actuator, payload, settings)


def _response(scenario: Scenario, actuator: ActuatorParameters, payload: RigidPayload,
              settings: Settings, measured: ImpedanceMeasurement
              ) -> tuple[SimulationResult | None, str | None, str | None]:
    """(the run, the error it failed with, the verdict word of that failure)."""
    if scenario.build is None:  # the step-force scenario is the impedance test's own run
        if measured.run is None:
            return None, measured.reason, measured.verdict
        return measured.run, None, None
    try:
        simulation = scenario.build(actuator, payload, settings)
        recording = Recording(interval=scenario.record_interval)
        return simulation.run(scenario.duration, recording=recording), None, None
    except PhysicalRangeError as exc:
        # A chamber emptied or a state diverged: the run's verdict, as the test words it.
        text = str(exc)
        return None, text, CHAMBER_EMPTIED if "emptied" in text else DIVERGED
    except PhactError as exc:
        # The held state needs more than the supply gives: said on the page beside the
        # impedance test's numbers, which do not depend on the run.
        return None, str(exc), None


def _small_signal(actuator: ActuatorParameters, page_set: PageSet, settings: Settings
                  ) -> tuple[SmallSignal | None, str | None]:
    try:
        model = small_signal(actuator, page_set.payload.mass, settings.stiffness,
                             settings.damping, settings.force_gain)
    except ParameterError as exc:
        return None, f"no small-signal model for this set: {exc}"
    note = None
    if actuator.damper_installed:
        note = ("the small-signal model is taken at rest, where the damper's |v| v force "
                "(eq. 5.6) has no slope: the damper is felt only by the runs")
    return model, note


def evaluate(page_set: PageSet, settings: Settings) -> Outcome:
    """Everything the page shows for ``settings`` on ``page_set`` (see :class:`Outcome`).

    ParameterError names the setting a component refuses (a negative damping, a supply too
    low); a failed scenario run is reported in ``run_error``, not raised.
    """
    scenario = _scenario(settings.scenario)
    actuator = actuator_for(page_set, settings)
    payload = _payload(page_set)
    test = _impedance_test(actuator, payload, settings)
    (measured,) = measure_impedances([test], keep_runs=scenario.build is None)
    run, run_error, failure = _response(scenario, actuator, payload, settings, measured)
    model, note = _small_signal(actuator, page_set, settings)
    verdict = None
    if run is None:
        empty = np.zeros(0)
        time = position = setpoint = force = empty
        end_stop = False
        if failure is not None:
            verdict = RunVerdict(failure, VERDICTS[failure], math.nan, math.nan, False)
    else:
        time = np.asarray(run.time)
        position = np.asarray(run["position"])
        setpoint = np.asarray(run["command"])
        force = np.asarray(run["sensor_force"])
        end_stop = bool(np.any(np.abs(position) >= actuator.half_stroke * (1.0 - 1e-9)))
        verdict = run_verdict(time, position, setpoint, end_stop, scenario.drive_frequency)
    return Outcome(
        settings=settings, time=time, position=position, setpoint=setpoint,
        sensor_force=force, run_error=run_error, end_stop=end_stop, run=verdict,
        measurement=measured, small_signal=model, linear_note=note,
        natural_stiffness=natural_stiffness(actuator),
        damper_coefficient=damper_coefficient(actuator),
    )
