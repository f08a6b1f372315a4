"""The open-loop air column's inherent stiffness (Section 5.2.1): laws, measurement, leakage.

Sealed chambers (spool at null) make the double-acting cylinder two air springs in parallel.
Here are the thesis's laws for them, the polytropic static force (eqs. 5.1-5.2), its linear
stiffness (eq. 5.3) and their dimensionless forms (eqs. 5.4-5.5); the thesis's measurement
of that stiffness on the non-linear model, "comparing the amplitudes of an oscillating
disturbance force and the resulting displacement"; and the piston leakage that "makes the
restoring force decay with time", with the time constant it sets.

Sign convention. phact's +x enlarges the left chamber (eqs. 3.23-3.24), so an external force
F along +x compresses the right chamber: the thesis's eq. 5.2, whose figure (lost) has x
compress its left chamber, is written here with the chambers renamed accordingly. F is the
external force that holds the ram ``displacement`` from its equilibrium; F/x > 0.

The non-linear model's chambers (eqs. 3.20-3.21) use the compliance V/(k P_av) with a fixed
mean pressure P_av, not their own pressure: its small-signal stiffness is k P_av A_p^2
(1/V_L + 1/V_R), whatever the chambers hold. To measure "at chamber pressure P_i" as the
thesis did, the measurement takes the model's compliance about P_i
(:func:`at_chamber_pressure`); ``own_average_pressure=True`` keeps the set's P_av instead.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from phact.analysis.frequency_test import fundamental
from phact.analysis.linearize import OperatingPoint, linearize
from phact.control import OpenLoop
from phact.engine import Recording, Solver
from phact.errors import ParameterError
from phact.loads import Immobilized
from phact.loads.shaker import ShakenPayload
from phact.model.chamber import chamber_volumes
from phact.model.linear import open_loop
from phact.model.orifice import NULL_PRESSURE_FRACTION
from phact.parameters import ActuatorParameters, Payload
from phact.result import SimulationResult
from phact.signals import Step
from phact.simulation import InitialState, Simulation, run_batch

__all__ = [
    "DEFAULT_CLEARANCE_FRACTION",
    "DEFAULT_FREQUENCY",
    "DEFAULT_MEASURE_CYCLES",
    "DEFAULT_SETTLE_CYCLES",
    "CreepTest",
    "LeakageDecay",
    "StiffnessMeasurement",
    "StiffnessTest",
    "at_chamber_pressure",
    "chamber_volumes_at",
    "creep_under_constant_force",
    "dimensionless_linear_force",
    "dimensionless_static_force",
    "held_displacement_decay",
    "leakage_time_constant",
    "linear_dynamic_stiffness",
    "linear_stiffness",
    "measure_stiffness",
    "measure_stiffness_batch",
    "model_static_force",
    "model_stiffness",
    "natural_stiffness",
    "polytropic_pressure",
    "static_force",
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

LEAKAGE_FIT_DECADES = 1.0
"""The held-displacement fit uses the record until the force has decayed by this many
decades: long enough to see the exponential, short of the rounding floor."""


# ----- checks ---------------------------------------------------------------------------------


def _check_position(actuator: ActuatorParameters, position: float, name: str = "position") -> None:
    if not math.isfinite(position) or abs(position) > actuator.half_stroke:
        raise ParameterError(
            name, position,
            f"must lie within the stroke, |x| <= {actuator.half_stroke:.6g} m (half_stroke)",
        )


def _check_pressure(pressure: float, name: str = "chamber_pressure") -> None:
    if not math.isfinite(pressure) or pressure <= 0.0:
        raise ParameterError(
            name, pressure, 'must be a positive absolute pressure in Pa, e.g. 100 psia = 6.9e5'
        )


def _check_exponent(exponent: float, heat_capacity_ratio: float | None) -> None:
    upper = math.inf if heat_capacity_ratio is None else heat_capacity_ratio
    if not math.isfinite(exponent) or not 1.0 <= exponent <= upper:
        allowed = (
            "the polytropic exponent n must be >= 1 (1 isothermal, k isentropic)"
            if heat_capacity_ratio is None
            else f"the polytropic exponent n must lie between 1 (isothermal) and "
            f"k = {heat_capacity_ratio:g} (isentropic)"
        )
        raise ParameterError("exponent", exponent, allowed)


def _resolve(
    actuator: ActuatorParameters, position: float, chamber_pressure: float | None,
    exponent: float | None,
) -> tuple[float, float]:
    """(P_i, n) with the defaults: 80 % of supply, n = k; each checked."""
    _check_position(actuator, position)
    pressure = (
        NULL_PRESSURE_FRACTION * actuator.supply_pressure
        if chamber_pressure is None else float(chamber_pressure)
    )
    _check_pressure(pressure)
    n = actuator.heat_capacity_ratio if exponent is None else float(exponent)
    _check_exponent(n, actuator.heat_capacity_ratio)
    return pressure, n


# ----- the laws (eqs. 5.1-5.5) ----------------------------------------------------------------


def chamber_volumes_at(actuator: ActuatorParameters, position: float) -> tuple[float, float]:
    """(V_L, V_R) of ``actuator`` with the ram at ``position`` m, m^3 (eqs. 3.23-3.24)."""
    _check_position(actuator, position)
    return chamber_volumes.py_func(actuator.centre_chamber_volume, actuator.piston_area, position)


def polytropic_pressure(
    initial_pressure: float, initial_volume: float, volume: np.ndarray | float, exponent: float
) -> np.ndarray | float:
    """P = P_i (V_i/V)^n, Pa: a sealed chamber taken from (P_i, V_i) to ``volume`` (eq. 5.1)."""
    _check_pressure(initial_pressure, "initial_pressure")
    _check_exponent(exponent, None)
    volumes = np.asarray(volume, dtype=float)
    if not math.isfinite(initial_volume) or initial_volume <= 0.0 or np.any(volumes <= 0.0):
        raise ParameterError("volume", volume, "chamber volumes must be positive, m^3")
    return initial_pressure * (initial_volume / volume) ** exponent


def _displaced_position(actuator: ActuatorParameters, position: float, displacement) -> np.ndarray:
    moved = position + np.asarray(displacement, dtype=float)
    if not np.all(np.isfinite(moved)) or np.any(np.abs(moved) > actuator.half_stroke):
        raise ParameterError(
            "displacement", displacement,
            f"position + displacement must stay within the stroke, |x| <= "
            f"{actuator.half_stroke:.6g} m (half_stroke); the equilibrium is at {position:.6g} m",
        )
    return moved


def static_force(
    actuator: ActuatorParameters,
    displacement: np.ndarray | float,
    *,
    position: float = 0.0,
    chamber_pressure: float | None = None,
    exponent: float | None = None,
) -> np.ndarray | float:
    """External force holding the sealed ram ``displacement`` m from equilibrium, N (eq. 5.2).

    F = A_p P_i [(V_Ri/(V_Ri - A_p x))^n - (V_Li/(V_Li + A_p x))^n], the chambers taken
    polytropically (eq. 5.1) from P_i at the equilibrium ``position`` (volumes V_Li, V_Ri).
    Defaults: P_i = 80 % of supply, n = k. Vectorized over ``displacement``.
    """
    pressure, n = _resolve(actuator, position, chamber_pressure, exponent)
    moved = _displaced_position(actuator, position, displacement)
    left_initial, right_initial = chamber_volumes_at(actuator, position)
    left, right = chamber_volumes.py_func(
        actuator.centre_chamber_volume, actuator.piston_area, moved
    )
    squeezed = polytropic_pressure(pressure, right_initial, right, n)
    expanded = polytropic_pressure(pressure, left_initial, left, n)
    return actuator.piston_area * (squeezed - expanded)


def linear_stiffness(
    actuator: ActuatorParameters, position: float, chamber_pressure: float, exponent: float
) -> float:
    """K = n P_i A_p^2 (1/V_Li + 1/V_Ri), N/m: eq. 5.3, the slope of eq. 5.2 at x = 0.

    (The thesis writes "F =" for this expression; it is the stiffness dF/dx.)
    """
    pressure, n = _resolve(actuator, position, chamber_pressure, exponent)
    left, right = chamber_volumes_at(actuator, position)
    return n * pressure * actuator.piston_area**2 * (1.0 / left + 1.0 / right)


def natural_stiffness(
    actuator: ActuatorParameters,
    *,
    position: float = 0.0,
    chamber_pressure: float | None = None,
    exponent: float | None = None,
) -> float:
    """The open-loop actuator's air stiffness (eq. 5.3), N/m, by default as the rig stands:
    ram centred, chambers at the null pressure (80 % of supply), isentropic (n = k).

    For thesis1983: 1.4 x 14400 lbf/ft^2 x (7.5e-3 ft^2)^2 x 2/3.5e-3 ft^3 = 648 lbf/ft.
    """
    pressure, n = _resolve(actuator, position, chamber_pressure, exponent)
    return linear_stiffness(actuator, position, pressure, n)


def model_stiffness(actuator: ActuatorParameters, position: float = 0.0) -> float:
    """The non-linear model's own air stiffness with the ports sealed, N/m.

    k P_av A_p^2 (1/V_L + 1/V_R): eq. 5.3 with n P_i = k P_av, since the chamber law (eqs.
    3.20-3.21) takes its compliance V/(k P_av) about the mean pressure, not the chamber's.
    Centred this is A_p^2/C_air (eq. 4.4): 518 lbf/ft for thesis1983.
    """
    return natural_stiffness(
        actuator, position=position, chamber_pressure=actuator.average_pressure,
        exponent=actuator.heat_capacity_ratio,
    )


def _check_dimensionless_position(s_x: np.ndarray | float) -> np.ndarray:
    values = np.asarray(s_x, dtype=float)
    if not np.all(np.isfinite(values)) or np.any(np.abs(values) >= 1.0):
        raise ParameterError(
            "s_x", s_x, "must lie strictly between -1 and 1: s_x = x/x* = +-1 empties a chamber"
        )
    return values


def dimensionless_static_force(s_x: np.ndarray | float, exponent: float) -> np.ndarray | float:
    """f = F/(A_p P*) = (1/(1 - s_x))^n - (1/(1 + s_x))^n (eq. 5.4): eq. 5.2 with
    V_Li = V_Ri = V*, P_i = P* and s_x = x/x*, x* = V*/A_p."""
    _check_exponent(exponent, None)
    values = _check_dimensionless_position(s_x)
    return (1.0 / (1.0 - values)) ** exponent - (1.0 / (1.0 + values)) ** exponent


def dimensionless_linear_force(s_x: np.ndarray | float, exponent: float) -> np.ndarray | float:
    """f = 2 n s_x (eq. 5.5), the linear approximation of eq. 5.4."""
    _check_exponent(exponent, None)
    return 2.0 * exponent * _check_dimensionless_position(s_x)


def model_static_force(
    actuator: ActuatorParameters,
    displacement: np.ndarray | float,
    *,
    position: float = 0.0,
) -> np.ndarray | float:
    """The non-linear model's own static law, N: the force holding its sealed, leak-free ram
    ``displacement`` m from ``position``.

    Its chambers change pressure by k P_av dV/V (eqs. 3.20-3.21), so
    F = k P_av A_p [ln(V_Ri/V_R) + ln(V_L/V_Li)]: linear stiffness k P_av A_p^2
    (1/V_Li + 1/V_Ri), eq. 5.3 with n = k and P_i = P_av, but a softer cubic term (1/3 of
    the linear one's s^2 centred, against eq. 5.4's (n + 1)(n + 2)/6).
    """
    _check_position(actuator, position)
    moved = _displaced_position(actuator, position, displacement)
    left_initial, right_initial = chamber_volumes_at(actuator, position)
    left, right = chamber_volumes.py_func(
        actuator.centre_chamber_volume, actuator.piston_area, moved
    )
    scale = actuator.heat_capacity_ratio * actuator.average_pressure * actuator.piston_area
    return scale * (np.log(right_initial / right) + np.log(left / left_initial))


# ----- leakage --------------------------------------------------------------------------------


def leakage_time_constant(
    actuator: ActuatorParameters,
    *,
    position: float = 0.0,
    chamber_pressure: float | None = None,
    exponent: float | None = None,
) -> float:
    """tau = A_p^2/(R_al K) = C_air/R_al, s: how fast piston leakage relaxes the air spring.

    With the ports sealed, eq. 4.4 reads C_air dP_pl/dt = -A_p v - R_al P_pl, with the
    series compliance of the two chambers C_air = A_p^2/K (K of eq. 5.3; centred, V*/(2 n P_i),
    Table 4-I's C_air with n P_i = k P_av). Held still (v = 0), the load pressure and so the
    restoring force decay as exp(-t/tau). Pushed by a constant force F, P_pl = -F/A_p stays
    and the ram creeps at v = R_al F/A_p^2: x(t) = (F/K)(1 + t/tau), the apparent static
    stiffness falling as K/(1 + t/tau). The air spring in series with the leakage dashpot
    A_p^2/R_al is a Maxwell element of relaxation time tau. ``math.inf`` without leakage.

    Defaults as :func:`natural_stiffness`; for the non-linear model's own chambers pass
    ``chamber_pressure = actuator.average_pressure`` and n = k.
    """
    stiffness = natural_stiffness(
        actuator, position=position, chamber_pressure=chamber_pressure, exponent=exponent
    )
    if actuator.leakage_coefficient == 0.0:
        return math.inf
    return actuator.piston_area**2 / (actuator.leakage_coefficient * stiffness)


def at_chamber_pressure(
    actuator: ActuatorParameters, chamber_pressure: float
) -> ActuatorParameters:
    """A copy whose chamber compliance is taken about ``chamber_pressure`` Pa: P_av = P_i, and
    rho_av scaled by the same ratio (ideal gas at the same temperature, as
    ``with_supply_pressure`` keeps rho_av/P_av). Its small-signal stiffness is then eq. 5.3
    with n = k at P_i; the orifice law's rho_av matters only once the spool opens."""
    _check_pressure(chamber_pressure)
    ratio = chamber_pressure / actuator.average_pressure
    return actuator.with_overrides(
        average_pressure=chamber_pressure,
        average_density=actuator.average_density * ratio,
    )


def _check_charged_pressure(actuator: ActuatorParameters, pressure: float) -> None:
    _check_pressure(pressure)
    if not actuator.atmospheric_pressure < pressure < actuator.supply_pressure:
        raise ParameterError(
            "chamber_pressure", pressure,
            f"the chambers are charged through the servovalve, so between atmospheric "
            f"({actuator.atmospheric_pressure:.6g} Pa) and supply "
            f"({actuator.supply_pressure:.6g} Pa); for a higher pressure raise the supply "
            "(actuator.with_supply_pressure)",
        )


def _null_current() -> OpenLoop:
    return OpenLoop(Step(amplitude=0.0))


@dataclass(frozen=True)
class LeakageDecay:
    """The restoring force of a held, displaced ram relaxing through piston leakage.

    ``time_constant`` is fitted (s) to the simulated piston force A_p (P_L - P_R), which
    decays as exp(-t/tau); ``derived`` is :func:`leakage_time_constant` for the run's
    chambers (their compliance V/(k P_av)); ``initial_force`` N; ``result`` the run.
    """

    time_constant: float
    derived: float
    initial_force: float
    displacement: float
    result: SimulationResult = field(repr=False)


def held_displacement_decay(
    actuator: ActuatorParameters,
    *,
    displacement: float,
    position: float = 0.0,
    chamber_pressure: float | None = None,
    duration: float | None = None,
    solver: Solver | None = None,
    recording: Recording | None = None,
) -> LeakageDecay:
    """Displace the sealed ram suddenly by ``displacement`` m from equilibrium at
    ``position`` and hold it there (spool at null, zero current): the restoring force decays.

    The chambers start at the pressures an isentropic displacement leaves (eq. 5.1, n = k,
    from ``chamber_pressure``, default 80 % of supply); the ram is immobilized at
    ``position + displacement``. ``duration`` defaults to 3 derived time constants.
    """
    pressure, _ = _resolve(actuator, position, chamber_pressure, None)
    _check_charged_pressure(actuator, pressure)
    if not math.isfinite(displacement) or displacement == 0.0:
        raise ParameterError("displacement", displacement, "must be a finite, non-zero length, m")
    held = float(_displaced_position(actuator, position, displacement))
    derived = leakage_time_constant(
        actuator, position=held, chamber_pressure=actuator.average_pressure,
        exponent=actuator.heat_capacity_ratio,
    )
    if not math.isfinite(derived):
        raise ParameterError(
            "actuator.leakage_coefficient", 0.0, "a leak-free cylinder holds its force forever"
        )
    left_initial, right_initial = chamber_volumes_at(actuator, position)
    left, right = chamber_volumes_at(actuator, held)
    k = actuator.heat_capacity_ratio
    initial = InitialState(
        pressure_left=polytropic_pressure(pressure, left_initial, left, k),
        pressure_right=polytropic_pressure(pressure, right_initial, right, k),
        position=held,
    )
    duration = 3.0 * derived if duration is None else duration
    if not math.isfinite(duration) or duration <= 0.0:
        raise ParameterError("duration", duration, "must be a positive time, s")
    recording = Recording(interval=derived / 200.0) if recording is None else recording
    result = Simulation(actuator, Immobilized(), _null_current(), initial).run(
        duration, solver, recording
    )
    force = np.abs(result["piston_force"])
    fitted = float(_decay_time_constant(result.time, force))
    return LeakageDecay(fitted, derived, float(result["piston_force"][0]), displacement, result)


def _decay_time_constant(time: np.ndarray, magnitude: np.ndarray) -> float:
    """tau of magnitude ~ exp(-t/tau), by least squares on the log over the first decade."""
    keep = magnitude >= magnitude[0] * 10.0 ** (-LEAKAGE_FIT_DECADES)
    slope = np.polyfit(time[keep], np.log(magnitude[keep]), 1)[0]
    return -1.0 / slope


@dataclass(frozen=True)
class CreepTest:
    """A sealed ram pushed by a constant force creeping through piston leakage.

    A line x - x_0 = a + c t fitted over the second half of the run gives the
    ``creep_velocity`` c (m/s) and the ``time_constant`` a/c (s). Derived from the linear
    model (eqs. 4.3-4.4, sealed ports): the steady creep ``derived_velocity`` =
    F/(B + K tau) with B = b + b_L (the viscous friction resists the creep beside the leakage
    dashpot K tau = A_p^2/R_al), and the asymptote's intercept F (K tau^2 - M)/(B + K tau)^2,
    so ``derived_time_constant`` = (K tau^2 - M)/(B + K tau), tau of
    :func:`leakage_time_constant` and K of the run's chambers; the two agree with tau to
    B/(K tau). ``apparent_stiffness`` N/m is F/(x(t) - x_0) at each recorded time, falling
    as K/(1 + t/tau).
    """

    force: float
    creep_velocity: float
    derived_velocity: float
    time_constant: float
    derived_time_constant: float
    time: np.ndarray = field(repr=False)
    apparent_stiffness: np.ndarray = field(repr=False)
    result: SimulationResult = field(repr=False)


def creep_under_constant_force(
    actuator: ActuatorParameters,
    *,
    force: float,
    duration: float,
    position: float = 0.0,
    chamber_pressure: float | None = None,
    payload_mass: float = 0.0,
    solver: Solver | None = None,
    recording: Recording | None = None,
) -> CreepTest:
    """Push the sealed ram (spool at null) with a constant ``force`` N from t = 0 and watch it
    creep: the static restoring force of the air spring leaks away (Section 5.2.1).

    Coulomb friction would stop the creep once the air spring balances the force: use a
    set without friction (``actuator.without_friction()``) or a force well above stiction.
    """
    pressure, _ = _resolve(actuator, position, chamber_pressure, None)
    _check_charged_pressure(actuator, pressure)
    if not math.isfinite(force) or force == 0.0:
        raise ParameterError("force", force, "must be a finite, non-zero force, N")
    if not math.isfinite(duration) or duration <= 0.0:
        raise ParameterError("duration", duration, "must be a positive time, s")
    load = ShakenPayload(mass=payload_mass, force_offset=force)
    initial = InitialState.at_pressure(pressure, position=position)
    recording = Recording(interval=duration / 1000.0) if recording is None else recording
    result = Simulation(actuator, load, _null_current(), initial).run(duration, solver, recording)
    time, x = result.time, result["position"] - position
    late = time >= 0.5 * duration
    velocity, intercept = (float(c) for c in np.polyfit(time[late], x[late], 1))
    stiffness = natural_stiffness(
        actuator, position=position, chamber_pressure=actuator.average_pressure,
        exponent=actuator.heat_capacity_ratio,
    )
    tau = leakage_time_constant(
        actuator, position=position, chamber_pressure=actuator.average_pressure,
        exponent=actuator.heat_capacity_ratio,
    )
    damping = actuator.viscous_damping + load.damping
    mass = actuator.actuator_mass + payload_mass
    if math.isinf(tau):
        derived_velocity, derived_tau = 0.0, math.inf
    else:
        derived_velocity = force / (damping + stiffness * tau)
        derived_tau = (stiffness * tau**2 - mass) / (damping + stiffness * tau)
    with np.errstate(divide="ignore", invalid="ignore"):
        apparent = np.where(x != 0.0, force / x, np.nan)
    return CreepTest(force, velocity, derived_velocity, intercept / velocity, derived_tau,
                     time, apparent, result)


# ----- the linear model's prediction of the test ----------------------------------------------


def linear_dynamic_stiffness(
    actuator: ActuatorParameters,
    frequency: float,
    *,
    position: float = 0.0,
    chamber_pressure: float | None = None,
    payload_mass: float = 0.0,
    payload_damping: float = 0.0,
) -> complex:
    """F/X at ``frequency`` Hz of the linear model (eqs. 4.3-4.5) with the spool at null, N/m.

    The actuator is linearized (``phact.analysis.linearize``) at rest at ``position`` with
    both chambers at ``chamber_pressure`` (default 80 % of supply), carrying the payload; its
    compliance is the set's V/(k P_av). Re(F/X) + M_T omega^2 = K (omega tau)^2/(1 +
    (omega tau)^2): the air spring less what the leakage relaxes in a period; the viscous
    damping is all in Im(F/X). The damper, linearized at rest, adds nothing.
    """
    if not math.isfinite(frequency) or frequency <= 0.0:
        raise ParameterError("frequency", frequency, "must be a finite frequency > 0 Hz")
    _check_position(actuator, position)
    point = OperatingPoint.at_rest(actuator, chamber_pressure, position=position)
    plant = open_loop(
        linearize(actuator, Payload(mass=payload_mass, damping=payload_damping), point),
        spool_dynamics=True, with_position=True,
    )
    response = plant(2j * math.pi * frequency)
    compliance = response[plant.output_index["position"], plant.input_index["external_force"]]
    return complex(1.0 / compliance)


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
        pressure, _ = _resolve(actuator, position, chamber_pressure, None)
        _check_charged_pressure(actuator, pressure)
        if abs(position) >= actuator.half_stroke:
            raise ParameterError(
                "position", position, "must lie strictly inside the stroke: at a stop the "
                "ram cannot oscillate",
            )
        if not math.isfinite(frequency) or frequency <= 0.0:
            raise ParameterError("frequency", frequency, "must be a finite frequency > 0 Hz")
        if not math.isfinite(payload_mass) or payload_mass < 0.0:
            raise ParameterError("payload_mass", payload_mass, "must be a mass >= 0 kg")
        for name, value in (("settle_cycles", settle_cycles), ("measure_cycles", measure_cycles)):
            if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
                raise ParameterError(name, value, "must be a whole number of periods >= 1")
        test = cls(actuator, position, pressure, 1.0, frequency, payload_mass,
                   own_average_pressure, int(settle_cycles), int(measure_cycles), label)
        if force_amplitude is None:
            clearance = actuator.half_stroke - abs(position)
            force_amplitude = DEFAULT_CLEARANCE_FRACTION * clearance * abs(test.expected())
        elif not math.isfinite(force_amplitude) or force_amplitude <= 0.0:
            raise ParameterError("force_amplitude", force_amplitude, "must be a force > 0 N")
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
        return Simulation(self.tested_actuator(), self.load(), _null_current(), initial)

    def duration(self) -> float:
        """Settle plus measure periods, s."""
        return (self.settle_cycles + self.measure_cycles) / self.frequency

    def expected(self) -> complex:
        """The linear model's F/X for this test (:func:`linear_dynamic_stiffness`), N/m."""
        return linear_dynamic_stiffness(
            self.tested_actuator(), self.frequency, position=self.position,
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
    return [_analyse(test, result) for test, result in zip(tests, results, strict=True)]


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

    The ram rests at ``position`` m (default centred) with the spool at null (zero current)
    and both chambers at ``chamber_pressure`` Pa absolute (default 80 % of supply); a
    sinusoidal force of ``force_amplitude`` N at ``frequency`` Hz shakes it (with
    ``payload_mass`` kg on it). After ``settle_cycles`` periods the first harmonics F_1 and
    X_1 of force and displacement over ``measure_cycles`` periods give
    K = Re(F_1/X_1) + M omega^2 (the inertia of the moving mass M added back).

    By default the model's chamber compliance is taken about P_i (:func:`at_chamber_pressure`),
    so that the small-signal stiffness is eq. 5.3's at P_i; with ``own_average_pressure`` the
    set's P_av is kept, and the model's stiffness is k P_av A_p^2 (1/V_L + 1/V_R) whatever
    P_i. Coulomb friction makes the ram stick at each reversal: with the set's friction
    choose ``force_amplitude`` well above ``actuator.stiction`` (or use
    ``actuator.without_friction()``). Raises ParameterError for a position at or beyond a stop,
    a chamber pressure outside (atmospheric, supply), a frequency or force <= 0.
    """
    test = StiffnessTest.build(
        actuator, position=position, chamber_pressure=chamber_pressure,
        force_amplitude=force_amplitude, frequency=frequency, payload_mass=payload_mass,
        own_average_pressure=own_average_pressure, settle_cycles=settle_cycles,
        measure_cycles=measure_cycles,
    )
    return measure_stiffness_batch([test], solver, recording)[0]
