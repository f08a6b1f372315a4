"""One actuator's datasheet: the numbers a variable-impedance actuator is compared by.

The quantities Grioli et al. (Int. J. Robotics Research, 2015) ask of a variable-impedance
actuator's datasheet, for any actuator set, natural (open loop) and controlled (the impedance
law of eq. 5.11), each from phact's own laws, linear model or virtual tests:

- natural stiffness, eq. 5.3 (K = n P_i A_p^2 (1/V_Li + 1/V_Ri), chambers at 80 % of supply,
  n = k), centred and over the stroke and the supply range;
- natural damping: the seals' b and, with the damper fitted, b + 2 c |v| (eq. 5.7) at the
  coast test's push speed;
- maximum force A_p (P_s - P_atm) (eq. 3.19 at rest, one chamber at supply, the other
  exhausted) and maximum velocity (the steady no-load velocity at full spool opening, eqs.
  3.19, 3.26-3.27 without Coulomb friction);
- controlled stiffness and damping ranges, stable, on the linear model (eqs. 4.3-4.5 with the
  spool, :mod:`phact.analysis.linear.impedance`) and measured on the non-linear model by step
  forces (:func:`phact.analysis.testbench.impedance_map.impedance_map`);
- force bandwidth (ram blocked, I = K_aK_F (F_d - F_td)) and position bandwidth (the
  impedance law's x/x_set), -3 dB from python-control's ``bandwidth``;
- backdrivability: the stiction to break away, and the coast test's equivalent damping times
  the push speed, open loop and under pure force feedback
  (:mod:`phact.analysis.testbench.coast_test`);
- the Z-width (:mod:`phact.analysis.linear.passivity`), continuous and sampled.

Every value is SI; :attr:`Quantity.thesis_unit` is the unit the thesis would print it in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import control
import numpy as np

from phact.analysis.laws.air_spring import natural_stiffness
from phact.analysis.linear.impedance import impedance_closed_loop, port_static_stiffness
from phact.analysis.linear.linearize import OperatingPoint, linearize
from phact.analysis.linear.passivity import actuator_port, z_width
from phact.analysis.linear.stability import critical_gain
from phact.analysis.testbench.coast_test import PUSH_VELOCITY, coast
from phact.analysis.testbench.impedance_map import impedance_map
from phact.elements.damper import linearized_damping
from phact.elements.orifice import null_pressure
from phact.errors import ParameterError
from phact.model.linear import open_loop
from phact.parameters import ActuatorParameters, LinearParameters, Payload
from phact.units import convert
from phact.validation import non_negative, positive

__all__ = [
    "CONTROLLERS",
    "GAIN_MARGIN",
    "MODELS",
    "Datasheet",
    "Quantity",
    "blocked_force_loop",
    "datasheet",
    "default_force_gain",
    "largest_stable",
    "lowest_supply",
    "maximum_force",
    "maximum_velocity",
    "natural_stiffness_grid",
    "stiffest",
]

MODELS = ("auto", "linear", "compiled")
"""Where the controlled numbers come from (``--model``): see :func:`datasheet`."""

CONTROLLERS = ("impedance",)
"""Controllers a datasheet can be drawn for (``--controller``): eq. 5.11's impedance law."""

GAIN_MARGIN = 2.0
"""The factor (6 dB) kept below every critical gain when a default setting is chosen."""

GRID_POINTS = 41
"""Positions and supplies across which eq. 5.3 is evaluated (each axis)."""

_SEARCH_DECADES = 6
"""How far above its start :func:`largest_stable` looks for an unstable setting, decades."""

_Z_WIDTH_DECADES = 4
"""How many tenths of the force gain the Z-width is looked for at, where it has none."""

_THESIS_UNITS = {
    "N/m": "lbf/ft", "N*s/m": "lbf*s/ft", "N": "lbf", "m/s": "ft/s", "Hz": "Hz",
    "A/N": "mA/lbf", "Pa": "psi", "m": "in", "s": "s", "": "",
}


@dataclass(frozen=True)
class Quantity:
    """One line of the datasheet: ``value`` in SI ``unit`` (None where it does not exist,
    e.g. no passive stiffness), what it is (``label``) and how it was found (``method``)."""

    name: str
    label: str
    value: float | None
    unit: str
    group: str
    method: str

    @property
    def thesis_unit(self) -> str:
        """The unit the thesis would print it in (lbf, ft, s, mA)."""
        return _THESIS_UNITS[self.unit]

    @property
    def thesis_value(self) -> float | None:
        """``value`` in :attr:`thesis_unit`."""
        if self.value is None or not math.isfinite(self.value):
            return self.value
        return convert(self.value, self.unit, self.thesis_unit)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: value and unit, the thesis's unit beside, label, group and method."""
        def clean(value: float | None) -> float | None:
            return value if value is not None and math.isfinite(value) else None

        return {
            "value": clean(self.value), "unit": self.unit, "label": self.label,
            "thesis_value": clean(self.thesis_value), "thesis_unit": self.thesis_unit,
            "group": self.group, "method": self.method,
        }


@dataclass(frozen=True)
class Datasheet:
    """The datasheet of one actuator: its quantities and the curves its figures draw (SI)."""

    actuator: str
    controller: str
    quantities: list[Quantity]
    stiffness_positions: np.ndarray
    """Ram positions [m] of :attr:`stiffness_grid`'s columns."""
    stiffness_supplies: np.ndarray
    """Supply pressures [Pa, absolute] of :attr:`stiffness_grid`'s rows."""
    stiffness_grid: np.ndarray
    """Eq. 5.3 [N/m] at each (supply, position), chambers at 80 % of that supply, n = k."""
    frequency: np.ndarray
    """Frequencies [Hz] of the closed-loop magnitudes."""
    force_magnitude: np.ndarray
    """|F_td/F_d| of the blocked force loop, relative to its DC gain [1]."""
    position_magnitude: np.ndarray
    """|x/x_set| of the impedance law, relative to its DC gain [1]."""
    z_widths: list[tuple[str, Any]] = field(default_factory=list)
    """(label, :class:`~phact.analysis.linear.passivity.ZWidth`) maps, continuous and sampled."""
    measured: list[dict[str, Any]] = field(default_factory=list)
    """Rows of the non-linear impedance map (:class:`ImpedanceMap` rows)."""
    model: str = "linear"
    """Where the controlled numbers came from: ``linear`` (eqs. 4.3-4.5) or ``compiled``."""

    def quantity(self, name: str) -> Quantity:
        """The quantity called ``name``; ParameterError naming those there are."""
        for entry in self.quantities:
            if entry.name == name:
                return entry
        raise ParameterError("name", name, "must be one of "
                             + ", ".join(q.name for q in self.quantities))

    def value(self, name: str) -> float | None:
        """The SI value of the quantity called ``name``."""
        return self.quantity(name).value

    def as_json(self) -> dict[str, Any]:
        """Every number with its unit: ``{"actuator", "controller", "model", "quantities":
        {name: {value, unit, thesis_value, thesis_unit, label, group, method}}}``."""
        return {
            "actuator": self.actuator, "controller": self.controller, "model": self.model,
            "quantities": {q.name: q.as_dict() for q in self.quantities},
        }


# ----- the natural actuator -------------------------------------------------------------------


def lowest_supply(actuator: ActuatorParameters) -> float:
    """The lowest supply [Pa, absolute] phact scales the set to: the mean chamber pressure
    P_av, a fixed share of supply (Table 3-IV's p_av), must stay above atmospheric."""
    return actuator.atmospheric_pressure * actuator.supply_pressure / actuator.average_pressure


def natural_stiffness_grid(
    actuator: ActuatorParameters, points: int = GRID_POINTS
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(supplies [Pa], positions [m], K [N/m] of eq. 5.3 at each supply x position).

    Positions span the whole stroke, supplies run from :func:`lowest_supply` to the set's;
    the chambers hold 80 % of each supply (the null pressure), n = k.
    """
    supplies = np.linspace(lowest_supply(actuator), actuator.supply_pressure, points)
    positions = np.linspace(-actuator.half_stroke, actuator.half_stroke, points)
    grid = np.array([
        [natural_stiffness(actuator, position=float(x),
                           chamber_pressure=null_pressure(float(p))) for x in positions]
        for p in supplies
    ])
    return supplies, positions, grid


def maximum_force(actuator: ActuatorParameters) -> float:
    """A_p (P_s - P_atm) [N]: the stall force, one chamber at supply and the other exhausted
    (eq. 3.19 at rest, friction aside)."""
    return actuator.piston_area * (actuator.supply_pressure - actuator.atmospheric_pressure)


def maximum_velocity(actuator: ActuatorParameters, payload: Payload | None) -> float:
    """The steady velocity [m/s] at full spool opening z_max with no external force.

    :meth:`OperatingPoint.steady_velocity` gives the spool opening a steady velocity needs
    (eqs. 3.19, 3.26-3.27, Coulomb friction aside); the velocity whose opening is z_max is
    found by bisection. Velocities the supply cannot sustain at all count as beyond it.
    """
    def opening(velocity: float) -> float:
        try:
            point = OperatingPoint.steady_velocity(actuator, payload, velocity)
        except ParameterError:
            return math.inf
        return abs(point.spool_position)

    low, high = 0.0, 1e-3
    while opening(high) < actuator.max_spool_position:
        low, high = high, 2.0 * high
        if high > 1e4:
            raise ParameterError("max_spool_position", actuator.max_spool_position,
                                 "never limits the velocity: check the valve's port_width")
    for _ in range(60):
        middle = 0.5 * (low + high)
        if opening(middle) < actuator.max_spool_position:
            low = middle
        else:
            high = middle
    return low


# ----- the controlled actuator ----------------------------------------------------------------


def blocked_force_loop(lp: LinearParameters, force_gain: float) -> control.StateSpace:
    """F_td/F_d of the force loop I = K_aK_F (F_d - F_td) with the ram blocked (x = v = 0).

    Eqs. 4.4-4.5 with v = 0: C_air dP_pl/dt = C_z z - C_1 P_pl, T dz/dt = -z + K_s I, and the
    sensor reads F_td = A_p P_pl (eq. 4.8 at rest). ``force_gain`` K_aK_F [A/N].
    """
    positive("force_gain", force_gain, "must be a positive force gain K_aK_F in A/N")
    plant = open_loop(lp, spool_dynamics=True, with_position=True)
    keep = [plant.state_labels.index("load_pressure"), plant.state_labels.index("spool_position")]
    A = plant.A[np.ix_(keep, keep)]
    B = plant.B[keep, 0:1]
    C = np.array([[lp.piston_area, 0.0]])
    return control.ss(A - force_gain * B @ C, force_gain * B, C, 0.0,
                      inputs="desired_force", outputs="sensor_force", name="blocked_force_loop")


def _stable(lp: LinearParameters, stiffness: float, damping: float, force_gain: float) -> bool:
    """Every pole of the impedance loop (with the spool) in the left half plane; with K_x = 0
    the position is free, and its integrator's pole at the origin is not an instability."""
    system = impedance_closed_loop(lp, stiffness, damping, force_gain, spool_dynamics=True)
    poles = np.sort_complex(system.poles())
    if stiffness == 0.0:
        poles = poles[np.argsort(np.abs(poles))][1:]
    return bool(np.max(np.real(poles)) < 0.0)


def largest_stable(
    lp: LinearParameters, force_gain: float, start: float, *, vary: str,
) -> float:
    """The largest K_x (``vary = "stiffness"``, K_v = 0) or K_v (``"damping"``, K_x = 0)
    keeping the impedance loop with the spool (eqs. 4.3-4.5, 5.11) stable at ``force_gain``,
    found by bisection in log from ``start`` (SI); ``math.inf`` if it stays stable over
    ``_SEARCH_DECADES`` decades, 0.0 if even ``start`` is unstable."""
    def stable(value: float) -> bool:
        gains = (value, 0.0) if vary == "stiffness" else (0.0, value)
        return _stable(lp, *gains, force_gain)

    if not stable(start):
        return 0.0
    low, high = start, start
    while stable(high):
        low, high = high, 10.0 * high
        if high > start * 10.0**_SEARCH_DECADES:
            return math.inf
    for _ in range(50):
        middle = math.sqrt(low * high)
        low, high = (middle, high) if stable(middle) else (low, middle)
    return low


def stiffest(lp: LinearParameters, force_gain: float) -> float:
    """The static port stiffness F/x [N/m] at the largest stable K_x (K_v = 0) at
    ``force_gain``: K_x G_o K_aK_F/(C_1 + G_o K_aK_F) (eq. 5.12 at s = 0), read off the
    closed loop; ``math.inf`` if every K_x is stable."""
    top = largest_stable(lp, force_gain, 0.01 * lp.air_stiffness, vary="stiffness")
    if not math.isfinite(top) or top == 0.0:
        return top
    return port_static_stiffness(impedance_closed_loop(lp, top, 0.0, force_gain, True))


def default_force_gain(actuator: ActuatorParameters, lp: LinearParameters) -> tuple[float, str]:
    """(K_aK_F [A/N], why): the least of three limits.

    - C_air/(G_o T): the blocked force loop g/((C_air s + C_1)(T s + 1) + g) crosses over at
      the spool's corner 1/T, where its damping ratio is about 0.5 (a faster loop only
      rings on the spool's lag);
    - I*/F_stat: past it a force error of the stiction level alone asks for more than the
      rated current, and the valve saturates on friction;
    - half the pure force loop's critical gain with the payload free (6 dB of margin), where
      the linear model with the spool has one.
    """
    candidates = {
        "C_air/(G_o T): the blocked force loop's crossover at the spool's corner 1/T":
            lp.air_compliance / (lp.flow_gain * lp.spool_time_constant),
        "I*/F_stat: the rated current for a force error of the stiction level":
            actuator.rated_current / actuator.stiction if actuator.stiction > 0 else math.inf,
    }
    try:
        limit = critical_gain(_force_loop_transfer(lp)).gain
    except ParameterError:  # no payload: the sensor reads nothing of the free ram's motion
        limit = math.inf
    candidates["half the force loop's critical gain, payload free"] = limit / GAIN_MARGIN
    why, gain = min(candidates.items(), key=lambda item: item[1])
    return gain, why


def _force_loop_transfer(lp: LinearParameters) -> control.TransferFunction:
    """L(s) = F_td(s)/I(s) with the payload free: the pure force loop's loop transfer."""
    plant = open_loop(lp, spool_dynamics=True, with_position=True)
    return control.ss2tf(plant[["sensor_force"], ["current"]])


def _bandwidth_hz(system: control.StateSpace) -> float:
    """python-control's -3 dB bandwidth [Hz] (its rad/s over 2 pi); inf if never reached."""
    value = float(control.bandwidth(system))
    return value / (2.0 * math.pi) if math.isfinite(value) else math.inf


def _relative_magnitude(system: control.StateSpace, frequency: np.ndarray) -> np.ndarray:
    response = system(2j * math.pi * frequency)
    return np.abs(np.asarray(response).reshape(-1)) / abs(float(np.real(system.dcgain())))


# ----- the sheet ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Settings:
    """The controller setting the controlled numbers are read at (SI), and why each."""

    force_gain: float
    stiffness: float
    damping: float
    why: dict[str, str]


def _settings(actuator, lp, force_gain, stiffness, damping) -> Settings:
    why = {}
    if force_gain is None:
        force_gain, why["force_gain"] = default_force_gain(actuator, lp)
    else:
        positive("force_gain", force_gain, 'must be a positive K_aK_F in A/N, e.g. "2e-6 A/N"')
        why["force_gain"] = "given"
    if stiffness is None:
        top = largest_stable(lp, force_gain, 0.01 * lp.air_stiffness, vary="stiffness")
        stiffness = min(top / GAIN_MARGIN, 100.0 * lp.air_stiffness)
        why["stiffness"] = "half the largest stable K_x (linear model with the spool)"
    else:
        non_negative("stiffness", stiffness, "must be a stiffness K_x >= 0 in N/m")
        why["stiffness"] = "given"
    if damping is None:
        # The target of eq. 5.13 damped at zeta = 0.7 on the moving mass, if that is stable.
        damping = max(2.0 * 0.7 * math.sqrt(stiffness * lp.total_mass) - lp.payload_damping, 0.0)
        if not _stable(lp, stiffness, damping, force_gain):
            damping = 0.0
        why["damping"] = "zeta = 0.7 of eq. 5.13's mass-spring-damper, if stable, else 0"
    else:
        non_negative("damping", damping, "must be a damping K_v >= 0 in N s/m")
        why["damping"] = "given"
    return Settings(force_gain, stiffness, damping, why)


def datasheet(
    actuator: ActuatorParameters,
    payload: Payload | None = None,
    *,
    controller: str = "impedance",
    force_gain: float | None = None,
    stiffness: float | None = None,
    damping: float | None = None,
    rate: float = 1000.0,
    measure: bool = True,
    model: str = "auto",
) -> Datasheet:
    """The datasheet of ``actuator`` carrying ``payload`` (None: the ram alone).

    ``force_gain`` K_aK_F [A/N], ``stiffness`` K_x [N/m] and ``damping`` K_v [N s/m] are the
    impedance law's setting the bandwidths are read at (defaults: :func:`default_force_gain`,
    half the largest stable K_x, zeta = 0.7); ``rate`` [Hz] samples the outer law of the
    sampled Z-width; ``measure`` runs the non-linear tests (the impedance map and the coast
    tests) besides the linear model. ``model`` says where the controlled numbers come from:
    ``"linear"`` (eqs. 4.3-4.5), ``"compiled"`` (the compiled system linearized numerically,
    :mod:`phact.analysis.testbench.compiled_sheet`) or ``"auto"``, the linear model where it
    describes the set's parts, else compiled; each quantity's ``method`` says which.
    """
    if controller not in CONTROLLERS:
        raise ParameterError("controller", controller, "must be one of " + ", ".join(CONTROLLERS))
    if model not in MODELS:
        raise ParameterError("model", model, "must be one of " + ", ".join(MODELS))
    positive("rate", rate, 'must be a sample rate > 0 in Hz, e.g. "1 kHz"')
    compiled = model == "compiled" or (model == "auto" and not actuator.thesis_parts)
    if model == "linear" and not actuator.thesis_parts:
        raise ParameterError("model", model, f"{actuator.name} has parts the linear model "
                             "(eqs. 4.3-4.5) does not describe: use compiled (or auto)")
    supplies, positions, grid = natural_stiffness_grid(actuator)
    quantities = _natural(actuator, payload, grid)
    if compiled:
        from phact.analysis.testbench.compiled_sheet import CompiledModel

        lp = linearize(actuator.with_thesis_parts(), payload)
        system = CompiledModel(actuator, 0.0 if payload is None else payload.mass, lp)
        setting = Settings(*system.settings(force_gain, stiffness, damping, GAIN_MARGIN))
        rows_, maps, magnitudes, frequency, top = system.controlled(
            setting.force_gain, setting.stiffness, setting.damping, setting.why, rate,
            _Z_WIDTH_DECADES)
        controlled = [Quantity(*row) for row in rows_]
    else:
        lp = linearize(actuator, payload)
        setting = _settings(actuator, lp, force_gain, stiffness, damping)
        controlled, maps, magnitudes, frequency = _controlled(actuator, lp, setting, rate)
        top = largest_stable(lp, setting.force_gain, 0.01 * lp.air_stiffness, vary="stiffness")
    quantities += controlled
    rows: list[dict[str, Any]] = []
    if measure:
        extra, rows = _measured(actuator, payload, top, setting)
        quantities += extra
    return Datasheet(
        actuator.name, controller, quantities, positions, supplies, grid,
        frequency, magnitudes[0], magnitudes[1], maps, rows,
        "compiled" if compiled else "linear",
    )


def _natural(actuator, payload, grid) -> list[Quantity]:
    q = []
    centred = natural_stiffness(actuator)
    eq53 = "eq. 5.3, n = k, chambers at 80 % of supply"
    q.append(Quantity("natural_stiffness_centred", "natural stiffness, centred", centred, "N/m",
                      "natural", f"{eq53}, ram centred"))
    q.append(Quantity("natural_stiffness_min", "natural stiffness, least", float(grid.min()),
                      "N/m", "natural", f"{eq53}: centred at the lowest supply"))
    q.append(Quantity("natural_stiffness_max", "natural stiffness, greatest", float(grid.max()),
                      "N/m", "natural", f"{eq53}: at an end stop at the set's supply"))
    q.append(Quantity("supply_min", "lowest supply (absolute)", lowest_supply(actuator), "Pa",
                      "natural", "P_av = p_av P_s stays above atmospheric"))
    q.append(Quantity("natural_damping_seals", "natural damping, seals", actuator.viscous_damping,
                      "N*s/m", "natural", "b of eq. 3.19"))
    damper = linearized_damping(actuator.damper_force_coefficient, PUSH_VELOCITY)
    q.append(Quantity("natural_damping", "natural damping, as fitted",
                      actuator.viscous_damping + damper, "N*s/m", "natural",
                      f"b + 2 c |v| (eq. 5.7) at {PUSH_VELOCITY} m/s, damper as the set has it"))
    q.append(Quantity("maximum_force", "maximum force", maximum_force(actuator), "N", "natural",
                      "A_p (P_s - P_atm), eq. 3.19 at stall"))
    q.append(Quantity("maximum_velocity", "maximum velocity", maximum_velocity(actuator, payload),
                      "m/s", "natural", "steady, no load force, spool at z_max (eqs. 3.19, "
                      "3.26-3.27)"))
    q.append(Quantity("breakaway_force", "breakaway force, open loop", actuator.stiction, "N",
                      "natural", "stiction F_stat (Table 3-IV's f_stat)"))
    return q


def _controlled(actuator, lp, setting: Settings, rate: float):
    q = []
    gain = setting.force_gain
    q.append(Quantity("force_gain", "force gain K_aK_F", gain, "A/N", "controlled",
                      setting.why["force_gain"]))
    try:
        limit = critical_gain(_force_loop_transfer(lp))
        limit_gain = limit.gain if math.isfinite(limit.gain) else None
        words = ("the pure force loop's critical gain, payload free, a pair at "
                 f"{limit.frequency / (2.0 * math.pi):.3g} Hz (linear, with the spool)"
                 if limit_gain is not None else "stable at every gain (linear, with the spool)")
    except ParameterError:  # no payload: the sensor reads nothing of the free ram's motion
        limit_gain, words = None, "none: no payload, the loop sees no motion (linear model)"
    q.append(Quantity("force_gain_limit", "force loop's stability limit K_aK_F", limit_gain,
                      "A/N", "controlled", words))
    q.append(Quantity("setting_stiffness", "setting: stiffness K_x", setting.stiffness, "N/m",
                      "controlled", setting.why["stiffness"]))
    q.append(Quantity("setting_damping", "setting: damping K_v", setting.damping, "N*s/m",
                      "controlled", setting.why["damping"]))
    q.append(Quantity("controlled_stiffness_max", "controlled stiffness, stable, greatest",
                      stiffest(lp, gain), "N/m", "controlled",
                      "static F/x at the largest stable K_x, K_v = 0, at K_aK_F (linear, with "
                      "the spool)"))
    q.append(Quantity("controlled_stiffness_min", "controlled stiffness, least", 0.0, "N/m",
                      "controlled", "K_x = 0: pure force control, F/x = 0"))
    top_damping = largest_stable(lp, gain, max(lp.damping, 1.0) * 0.01, vary="damping")
    q.append(Quantity("controlled_damping_max", "controlled damping K_v, stable, greatest",
                      top_damping, "N*s/m", "controlled", "largest stable K_v at K_x = 0 "
                      "(linear, with spool)"))
    blocked = blocked_force_loop(lp, gain)
    position = impedance_closed_loop(lp, setting.stiffness, setting.damping, gain, True)
    position = position[["position"], ["position_command"]]
    q.append(Quantity("force_bandwidth", "force bandwidth (-3 dB), ram blocked",
                      _bandwidth_hz(blocked), "Hz", "controlled",
                      "python-control bandwidth() of F_td/F_d, K_aK_F as above"))
    q.append(Quantity("position_bandwidth", "position bandwidth (-3 dB)",
                      _bandwidth_hz(position) if setting.stiffness > 0 else None, "Hz",
                      "controlled", "python-control bandwidth() of x/x_set at the setting"))
    highest = max(10.0 * _bandwidth_hz(blocked), 10.0) if math.isfinite(
        _bandwidth_hz(blocked)) else 1000.0
    frequency = np.logspace(-1, math.log10(highest), 300)
    magnitudes = (_relative_magnitude(blocked, frequency),
                  _relative_magnitude(position, frequency) if setting.stiffness > 0
                  else np.full_like(frequency, np.nan))
    zw_gain, maps = _z_widths(lp, gain, rate)
    q.append(Quantity("z_width_force_gain", "Z-width: force gain K_aK_F", zw_gain, "A/N",
                      "controlled", "the force gain above, or the first tenth of it whose "
                      "port renders some K, B passively (continuous)"))
    for key, (label, zw) in zip(("continuous", "sampled"), maps, strict=True):
        largest = zw.largest_stiffness() if zw.passive.any() else None
        q.append(Quantity(f"z_width_stiffness_{key}", f"Z-width: stiffness, {label}", largest,
                          "N/m", "controlled", "largest K of the grid (1e-2..1e3 A_p^2/C_air) "
                          "rendered passively at some B (passivity.z_width)"))
    q.append(Quantity("sample_rate", "outer law's sample rate", rate, "Hz", "controlled",
                      "zero-order hold, one sample of delay"))
    return q, maps, magnitudes, frequency


def _z_widths(lp: LinearParameters, force_gain: float, rate: float):
    """(force gain [A/N], [(label, ZWidth) continuous, sampled]): at ``force_gain`` or, where
    the port is passive nowhere there, at the first of its tenths (down to 1e-4 of it) where
    it is, the grid about the actuator's own scales as ``phact zwidth``'s."""
    stiffnesses = lp.air_stiffness * np.logspace(-2, 3, 16)
    dampings = np.concatenate([[0.0], max(lp.damping, 1.0) * np.logspace(-1, 3, 9)])
    for gain in force_gain * 10.0 ** -np.arange(_Z_WIDTH_DECADES + 1):
        port = actuator_port(lp, float(gain), spool_dynamics=True)
        continuous = z_width(port, stiffnesses, dampings)
        if continuous.passive.any():
            break
    sampled = z_width(port, stiffnesses, dampings, 1.0 / rate, 1)
    return float(gain), [("continuous", continuous), (f"sampled {rate:g} Hz", sampled)]


def _measured(actuator, payload, top: float, setting: Settings):
    """The non-linear model's step-force map at the force gain, and the coast tests."""
    mass = 0.0 if payload is None else payload.mass
    natural = natural_stiffness(actuator)
    # K_x from a tenth of the air spring to ``top``, the largest the small-signal model finds
    # stable at the force gain (at most 100 times the air spring): the non-linear model says
    # how much holds.
    high = min(top, 100.0 * natural) if top > 0 else natural
    stiffnesses = np.geomspace(0.1 * natural, max(high, 0.2 * natural), 4)
    dampings = (0.0, setting.damping) if setting.damping > 0 else (0.0,)
    measured = impedance_map(
        actuator, stiffnesses=stiffnesses, dampings=dampings, force_gains=(setting.force_gain,),
        supply_pressures=(actuator.supply_pressure,), payload_mass=mass,
    )
    rows = measured.rows
    settled = measured.settled_rows()
    damped = [r["measured_damping"] for r in measured.stable_rows()
              if math.isfinite(r["measured_damping"])]
    how = "non-linear model, step-force map (impedance_map) at K_aK_F"
    q = [
        Quantity("measured_stiffness_min", "measured stiffness, least", min(
            (r["measured_stiffness"] for r in settled), default=None), "N/m", "measured", how),
        Quantity("measured_stiffness_max", "measured stiffness, greatest", max(
            (r["measured_stiffness"] for r in settled), default=None), "N/m", "measured", how),
        Quantity("measured_damping_min", "measured damping, least", min(damped, default=None),
                 "N*s/m", "measured", how),
        Quantity("measured_damping_max", "measured damping, greatest", max(damped, default=None),
                 "N*s/m", "measured", how),
    ]
    opened, forced = coast(actuator, force_gains=(0.0, setting.force_gain), payload_mass=mass)
    for key, test, label in (("open_loop", opened, "open loop"),
                             ("force_feedback", forced, "pure force feedback")):
        force = test.equivalent_damping * test.push_velocity
        q.append(Quantity(f"backdrive_force_{key}", f"backdrive force, {label}", force, "N",
                          "measured", f"coast test: M v0^2/distance at v0 = "
                          f"{test.push_velocity} m/s (equivalent damping x v0)"))
    return q, rows

