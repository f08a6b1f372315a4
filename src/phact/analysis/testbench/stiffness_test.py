"""The air-stiffness test (Section 5.2.1): the sealed model shaken, its stiffness read off.

The thesis measured the open-loop air column's stiffness "comparing the amplitudes of an
oscillating disturbance force and the resulting displacement"; here the non-linear model
stands in for the rig, and the laws (:mod:`phact.analysis.laws.air_spring`) and the linear
model (:mod:`phact.analysis.linear.dynamic_stiffness`) give what it should measure.

The non-linear model's chambers (eqs. 3.20-3.21) use the compliance V/(k P_av) with a fixed
mean pressure P_av, not their own pressure: its small-signal stiffness is k P_av A_p^2
(1/V_L + 1/V_R), whatever the chambers hold. To measure "at chamber pressure P_i" as the
thesis did, the test takes the model's compliance about P_i (:func:`at_chamber_pressure`);
``own_average_pressure=True`` keeps the set's P_av instead.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from phact.analysis.laws.air_spring import natural_stiffness, sealed_state
from phact.analysis.linear.dynamic_stiffness import linear_dynamic_stiffness
from phact.analysis.testbench.frequency_test import fundamental, whole_periods
from phact.control import OpenLoop
from phact.elements.air_spring import absolute_pressure
from phact.engine import Recording, Solver
from phact.errors import ParameterError
from phact.loads.shaker import ShakenPayload
from phact.parameters import ActuatorParameters
from phact.result import SimulationResult
from phact.signals import Step
from phact.simulation import InitialState, Simulation, run_batch
from phact.validation import non_negative, positive

__all__ = [
    "DEFAULT_CLEARANCE_FRACTION",
    "DEFAULT_FREQUENCY",
    "DEFAULT_MEASURE_CYCLES",
    "DEFAULT_SETTLE_CYCLES",
    "MAX_CLEARANCE_FRACTION",
    "STICTION_MULTIPLE",
    "StiffnessMeasurement",
    "StiffnessTest",
    "at_chamber_pressure",
    "charged_pressure",
    "measure_stiffness",
    "measure_stiffness_batch",
    "null_current",
    "sliding_force_amplitude",
]

DEFAULT_FREQUENCY = 4.0
"""Disturbance frequency of the stiffness test, Hz. Between the two corners that bias an
amplitude ratio: well above the leakage corner 1/(2 pi tau) (0.36 Hz for thesis1983 at
100 psia, where leakage softens Re(F/X) by 1/(1 + 1/(omega tau)^2), under 1 %), and below the
ram's resonance on the air spring (18 Hz centred at 100 psia, 10 Hz at 30 psia), so that the
inertia correction M omega^2 stays a modest part (5 to 16 %) of what is measured."""

DEFAULT_SETTLE_CYCLES = 4
"""Periods discarded before measuring: the ram-on-air-spring transient (damping ratio about
0.5 with the set's viscous friction) is gone within one."""

DEFAULT_MEASURE_CYCLES = 4
"""Periods over which the first harmonics are taken."""

SAMPLES_PER_PERIOD = 64
"""Recorded samples per period of the disturbance."""

DEFAULT_CLEARANCE_FRACTION = 0.05
"""Default displacement amplitude, as a fraction of the clearance from the equilibrium
position to the nearer end stop: small enough that the static law stays linear (eq. 5.4's
cubic term is (n + 1)(n + 2)/6 s^2 of the linear one) and no stop is touched."""

END_STOP_MARGIN = 1e-3
"""A ram within this fraction of half_stroke of an end stop counts as touching it."""

STUCK_VELOCITY = 1e-9
"""|v| at or below which a sample counts as stuck, m/s (a stuck ram has exactly v = 0)."""


# ----- the sealed cylinder -------------------------------------------------------------------


def at_chamber_pressure(
    actuator: ActuatorParameters, chamber_pressure: float
) -> ActuatorParameters:
    """A copy whose chamber compliance is taken about ``chamber_pressure`` Pa: P_av = P_i, and
    rho_av scaled by the same ratio (ideal gas at the same temperature, as
    ``with_supply_pressure`` keeps rho_av/P_av). Its small-signal stiffness is then eq. 5.3
    with n = k at P_i; the orifice law's rho_av matters only once the spool opens."""
    absolute_pressure("chamber_pressure", chamber_pressure)
    ratio = chamber_pressure / actuator.average_pressure
    return actuator.with_overrides(
        average_pressure=chamber_pressure,
        average_density=actuator.average_density * ratio,
    )


def charged_pressure(actuator: ActuatorParameters, pressure: float) -> float:
    """``pressure`` Pa if the servovalve can charge the chambers to it: strictly between
    atmospheric and supply (else ParameterError naming ``chamber_pressure``)."""
    absolute_pressure("chamber_pressure", pressure)
    if not actuator.atmospheric_pressure < pressure < actuator.supply_pressure:
        raise ParameterError(
            "chamber_pressure", pressure,
            f"the chambers are charged through the servovalve, so between atmospheric "
            f"({actuator.atmospheric_pressure:.6g} Pa) and supply "
            f"({actuator.supply_pressure:.6g} Pa); for a higher pressure raise the supply "
            "(actuator.with_supply_pressure)",
        )
    return float(pressure)


def null_current() -> OpenLoop:
    """The sealed cylinder's controller: zero current, the spool held at null."""
    return OpenLoop(Step(amplitude=0.0))


# ----- the stiffness test on the non-linear model ---------------------------------------------


@dataclass(frozen=True)
class StiffnessTest:
    """One air-stiffness test: the sealed ram at ``position`` m, chambers at
    ``chamber_pressure`` Pa (absolute), shaken by ``force_amplitude`` N at ``frequency`` Hz.

    ``actuator`` is the set as given; the run uses :meth:`tested_actuator` (compliance about
    P_i unless ``own_average_pressure``). ``force_amplitude=None`` chooses the force that
    moves the ram ``DEFAULT_CLEARANCE_FRACTION`` of its clearance to the nearer stop, by the
    linear model. Build with :meth:`build`, which fills the defaults and checks everything.
    """

    actuator: ActuatorParameters
    position: float
    chamber_pressure: float
    force_amplitude: float
    frequency: float
    payload_mass: float = 0.0
    own_average_pressure: bool = False
    settle_cycles: int = DEFAULT_SETTLE_CYCLES
    measure_cycles: int = DEFAULT_MEASURE_CYCLES
    label: str = ""

    @classmethod
    def build(
        cls,
        actuator: ActuatorParameters,
        *,
        position: float = 0.0,
        chamber_pressure: float | None = None,
        force_amplitude: float | None = None,
        frequency: float = DEFAULT_FREQUENCY,
        payload_mass: float = 0.0,
        own_average_pressure: bool = False,
        settle_cycles: int = DEFAULT_SETTLE_CYCLES,
        measure_cycles: int = DEFAULT_MEASURE_CYCLES,
        label: str = "",
    ) -> StiffnessTest:
        """A checked test with the defaults filled in (see the class docstring)."""
        pressure, _ = sealed_state(actuator, position, chamber_pressure, None)
        charged_pressure(actuator, pressure)
        if abs(position) >= actuator.half_stroke:
            raise ParameterError(
                "position", position, "must lie strictly inside the stroke: at a stop the "
                "ram cannot oscillate",
            )
        positive("frequency", frequency, "must be a finite frequency > 0 Hz")
        non_negative("payload_mass", payload_mass, "must be a mass >= 0 kg")
        whole_periods("settle_cycles", settle_cycles)
        whole_periods("measure_cycles", measure_cycles)
        test = cls(actuator, position, pressure, 1.0, frequency, payload_mass,
                   own_average_pressure, int(settle_cycles), int(measure_cycles), label)
        if force_amplitude is None:
            clearance = actuator.half_stroke - abs(position)
            force_amplitude = DEFAULT_CLEARANCE_FRACTION * clearance * abs(test.expected())
        else:
            positive("force_amplitude", force_amplitude, "must be a force > 0 N")
        return cls(actuator, position, pressure, float(force_amplitude), frequency,
                   payload_mass, own_average_pressure, int(settle_cycles), int(measure_cycles),
                   label)

    def tested_actuator(self) -> ActuatorParameters:
        """The set the run uses: compliance about P_i, or the set's own P_av."""
        if self.own_average_pressure:
            return self.actuator
        return at_chamber_pressure(self.actuator, self.chamber_pressure)

    def moving_mass(self) -> float:
        """Ram plus payload, kg."""
        return self.actuator.actuator_mass + self.payload_mass

    def load(self) -> ShakenPayload:
        """The shaker: payload and sinusoidal force."""
        return ShakenPayload(mass=self.payload_mass, force_amplitude=self.force_amplitude,
                             frequency=self.frequency)

    def simulation(self) -> Simulation:
        """The open-loop run: zero current, spool at null, ram at rest at equilibrium."""
        initial = InitialState.at_pressure(self.chamber_pressure, position=self.position)
        return Simulation(self.tested_actuator(), self.load(), null_current(), initial)

    def duration(self) -> float:
        """Settle plus measure periods, s."""
        return (self.settle_cycles + self.measure_cycles) / self.frequency

    def expected(self) -> complex:
        """The linear model's F/X for this test (:func:`linear_dynamic_stiffness`), N/m; for
        a set with parts eqs. 4.3-4.5 do not describe (a leaking valve, ISO 6358 edges), that
        of the same set with the thesis's parts."""
        return linear_dynamic_stiffness(
            self.tested_actuator().with_thesis_parts(), self.frequency, position=self.position,
            chamber_pressure=self.chamber_pressure, payload_mass=self.payload_mass,
        )


@dataclass(frozen=True)
class StiffnessMeasurement:
    """The stiffness an amplitude ratio gives, and how it was obtained (SI).

    - ``stiffness``: Re(F_1/X_1) + M omega^2, N/m: the in-phase part of the first-harmonic
      force per displacement with the moving mass's inertia added back;
    - ``dynamic_stiffness``: F_1/X_1, N/m (complex); ``phase``: its angle, rad (how far the
      displacement lags the force);
    - ``force_amplitude`` N and ``displacement_amplitude`` m: |F_1| and |X_1|;
    - ``expected``: Re + M omega^2 of the linear model's F/X for the same test, N/m (the air
      spring relaxed by leakage over a period, :func:`linear_dynamic_stiffness`);
    - ``average_pressure``: the P_av of the run's compliance, Pa;
    - ``stuck_fraction``: share of the measured window with the ram stuck by friction;
      ``distortion``: RMS of the displacement less its mean and first harmonic, over the
      harmonic's RMS; ``end_stop``: the ram touched a stop.
    """

    test: StiffnessTest = field(repr=False)
    stiffness: float
    dynamic_stiffness: complex
    phase: float
    force_amplitude: float
    displacement_amplitude: float
    expected: float
    average_pressure: float
    stuck_fraction: float
    distortion: float
    end_stop: bool
    result: SimulationResult = field(repr=False)

    @property
    def frequency(self) -> float:
        """The disturbance frequency, Hz."""
        return self.test.frequency

    @property
    def inertia_correction(self) -> float:
        """M omega^2, N/m: what the moving mass takes off Re(F/X)."""
        return self.test.moving_mass() * (2.0 * math.pi * self.test.frequency) ** 2


def _analyse(test: StiffnessTest, result: SimulationResult) -> StiffnessMeasurement:
    f, cycles = test.frequency, test.measure_cycles
    time = result.time
    start = time[-1] - cycles / f
    displacement = fundamental(time, result["position"], f, start, cycles)
    force = fundamental(time, test.load().applied_force(time), f, start, cycles)
    if displacement == 0.0:
        # The ram never slid in the window: the seals' stiction took the whole force.
        raise ParameterError(
            "force_amplitude", abs(force),
            f"friction holds the ram: a force of {abs(force):.4g} N does not break it free "
            f"(stiction {test.actuator.stiction:.4g} N); give a larger force amplitude, or "
            "measure the set without friction",
        )
    ratio = force / displacement
    omega = 2.0 * math.pi * f
    mass = test.moving_mass()
    window = time >= start
    x = result["position"][window]
    harmonic = (displacement * np.exp(1j * omega * time[window])).real
    residual = x - np.mean(x) - harmonic
    rms = abs(displacement) / math.sqrt(2.0)
    actuator = test.actuator
    return StiffnessMeasurement(
        test=test,
        stiffness=float(ratio.real + mass * omega**2),
        dynamic_stiffness=complex(ratio),
        phase=float(np.angle(ratio)),
        force_amplitude=abs(force),
        displacement_amplitude=abs(displacement),
        expected=float(test.expected().real + mass * omega**2),
        average_pressure=test.tested_actuator().average_pressure,
        stuck_fraction=float(np.mean(np.abs(result["velocity"][window]) <= STUCK_VELOCITY)),
        distortion=float(np.sqrt(np.mean(residual**2)) / rms) if rms > 0 else math.nan,
        end_stop=bool(np.any(
            np.abs(result["position"]) >= (1.0 - END_STOP_MARGIN) * actuator.half_stroke
        )),
        result=result,
    )


def measure_stiffness_batch(
    tests: Sequence[StiffnessTest],
    solver: Solver | None = None,
    recording: Recording | None = None,
) -> list[StiffnessMeasurement]:
    """Run ``tests`` in parallel (one compiled batch, ``run_batch``) and measure each.

    The batch lasts as long as its longest test; each is measured over its own last
    ``measure_cycles`` periods. ``solver`` defaults to RK4 at the default step, ``recording``
    to ``SAMPLES_PER_PERIOD`` samples per period of the highest frequency.
    """
    if not tests:
        return []
    highest = max(test.frequency for test in tests)
    if recording is None:
        recording = Recording(interval=1.0 / (SAMPLES_PER_PERIOD * highest))
    # One record interval more: the last sample may fall up to one interval before the end.
    duration = max(test.duration() for test in tests) + (recording.interval or 0.0)
    results = run_batch(
        [test.simulation() for test in tests], duration, solver, recording=recording
    )
    # run_batch raises a failed run's PhysicalRangeError (errors="raise"): results only.
    return [_analyse(test, result)  # type: ignore[arg-type]
            for test, result in zip(tests, results, strict=True)]


def measure_stiffness(
    actuator: ActuatorParameters,
    *,
    position: float = 0.0,
    chamber_pressure: float | None = None,
    force_amplitude: float | None = None,
    frequency: float = DEFAULT_FREQUENCY,
    payload_mass: float = 0.0,
    own_average_pressure: bool = False,
    settle_cycles: int = DEFAULT_SETTLE_CYCLES,
    measure_cycles: int = DEFAULT_MEASURE_CYCLES,
    solver: Solver | None = None,
    recording: Recording | None = None,
) -> StiffnessMeasurement:
    """The air stiffness of the non-linear model measured the thesis's way (Section 5.2.1).

    The ram rests with the spool at null (zero current); a sinusoidal force shakes it. After
    ``settle_cycles`` periods the first harmonics F_1 and X_1 of force and displacement over
    ``measure_cycles`` periods give K = Re(F_1/X_1) + M omega^2 (the inertia of the moving mass
    M added back). Coulomb friction makes the ram stick at each reversal: with the set's
    friction choose ``force_amplitude`` well above ``actuator.stiction`` (or use
    ``actuator.without_friction()``).

    Parameters
    ----------
    actuator : ActuatorParameters
        The actuator, SI.
    position : float, optional
        Where the ram rests, m (default 0: centred).
    chamber_pressure : float, optional
        Both chambers' pressure P_i, Pa absolute, inside (atmospheric, supply); default 80 %
        of supply.
    force_amplitude : float, optional
        The shaking force's amplitude, N, > 0; None (default): the force that moves the
        ram ``DEFAULT_CLEARANCE_FRACTION`` of its clearance to the nearer stop, by the
        linear model.
    frequency : float, optional
        The shaking frequency, Hz, > 0 (default ``DEFAULT_FREQUENCY``).
    payload_mass : float, optional
        A payload on the ram, kg, >= 0 (default 0).
    own_average_pressure : bool, optional
        False (default): the model's chamber compliance is taken about P_i
        (:func:`at_chamber_pressure`), so that the small-signal stiffness is eq. 5.3's at P_i.
        True: the set's P_av is kept, and the model's stiffness is k P_av A_p^2 (1/V_L + 1/V_R)
        whatever P_i.
    settle_cycles : int, optional
        Periods discarded (default ``DEFAULT_SETTLE_CYCLES``).
    measure_cycles : int, optional
        Periods measured (default ``DEFAULT_MEASURE_CYCLES``).
    solver : Solver, optional
        Default RK4 at phact's default step.
    recording : Recording, optional
        Default ``SAMPLES_PER_PERIOD`` samples per period.

    Returns
    -------
    StiffnessMeasurement
        The stiffness, N/m, and how it was obtained.

    Raises
    ------
    ParameterError
        For a position at or beyond a stop, a chamber pressure outside (atmospheric, supply),
        a frequency or force <= 0.
    """
    test = StiffnessTest.build(
        actuator, position=position, chamber_pressure=chamber_pressure,
        force_amplitude=force_amplitude, frequency=frequency, payload_mass=payload_mass,
        own_average_pressure=own_average_pressure, settle_cycles=settle_cycles,
        measure_cycles=measure_cycles,
    )
    return measure_stiffness_batch([test], solver, recording)[0]


STICTION_MULTIPLE = 5.0
"""Five times stiction makes the ram slide most of each cycle (as chapter 5's Fig. 5-2 test)."""

MAX_CLEARANCE_FRACTION = 0.3
"""The test force stays below the spring force of this share of the clearance to a stop."""


def sliding_force_amplitude(
    actuator: ActuatorParameters, position: float, pressure: float
) -> float:
    """Force amplitude [N] for measuring the air stiffness at ``position`` [m] and ``pressure``
    [Pa, absolute]: :data:`STICTION_MULTIPLE` times stiction, but at least the spring force of
    ``DEFAULT_CLEARANCE_FRACTION`` of the clearance to the nearer stop and at most that of
    :data:`MAX_CLEARANCE_FRACTION` of it (eq. 5.3's stiffness)."""
    clearance = actuator.half_stroke - abs(position)
    linear = natural_stiffness(actuator, position=position, chamber_pressure=pressure)
    return min(max(DEFAULT_CLEARANCE_FRACTION * clearance * linear,
                   STICTION_MULTIPLE * actuator.stiction),
               MAX_CLEARANCE_FRACTION * clearance * linear)
