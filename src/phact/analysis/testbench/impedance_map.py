"""Sweeps of the impedance test into maps: the controller's settings, the open-loop range.

Every combination of the impedance controller's settings (eq. 5.11: K_x, K_v, K_aK_F) and the
supply pressure is tested as in :func:`~phact.analysis.testbench.impedance_test.measure_impedance`
and recorded as a row of an :class:`ImpedanceMap`; the same rows repeated near the ends of the
travel; and the open-loop actuator's air spring and damping over supply, position and damper
opening (:class:`NaturalRange`, Section 5.2).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from phact.analysis.laws.air_spring import model_stiffness, natural_stiffness
from phact.analysis.testbench.impedance_test import (
    DEFAULT_DURATION,
    FIT_TOLERANCE,
    PAYLOAD_MASS_ALLOWED,
    ImpedanceMeasurement,
    ImpedanceTest,
    Progress,
    disturbance_for,
    measure_impedances,
    toward_centre,
)
from phact.control import ImpedanceController, OpenLoop
from phact.engine import Executor
from phact.engine.limits import check_memory
from phact.errors import ParameterError
from phact.parameters import ActuatorParameters
from phact.signals import Step
from phact.validation import non_negative, positive, within

__all__ = [
    "END_FRACTION",
    "TEST_BYTES",
    "ImpedanceMap",
    "NaturalRange",
    "end_of_travel",
    "impedance_map",
    "impedance_tests",
    "natural_range",
    "sweep_values",
]

TEST_BYTES = 4_000
"""Bytes a map holds per test until it is written (the test, its measurement, its row): about
2.5 kB measured; what a map is sized by, against the memory limit, before a test is made."""

END_FRACTION = 0.8
"""Where the end-of-travel tests put the ram: 0.8 of the half stroke from centre (4 in)."""


# ----- the grids ------------------------------------------------------------------------------


def sweep_values(
    field: str, values: Sequence[float] | np.ndarray, example: str, *,
    zero_allowed: bool = True
) -> list[float]:
    """``values`` as a list of floats, at least one, each finite and >= 0 (> 0 unless
    ``zero_allowed``), else ParameterError(``field``) quoting ``example``."""
    values = [float(v) for v in values]
    if not values:
        raise ParameterError(field, values, f"must list at least one value, e.g. {example}")
    check = non_negative if zero_allowed else positive
    sign = ">= 0" if zero_allowed else "> 0"
    for value in values:
        check(field, value, f"every value must be finite and {sign}, e.g. {example}")
    return values


def _supplies(actuator: ActuatorParameters, pressures: Sequence[float]) -> list[float]:
    """Supply pressures, checked: the scaled mean pressure P_av must stay above atmospheric."""
    pressures = sweep_values("supply_pressures", pressures, '"125 psi" (absolute)',
                             zero_allowed=False)
    lowest = actuator.atmospheric_pressure * actuator.supply_pressure / actuator.average_pressure
    for pressure in pressures:
        if pressure < lowest:
            raise ParameterError(
                "supply_pressures", pressure,
                f"must be an absolute pressure of at least {lowest:.6g} Pa "
                f"({lowest / 6894.757:.3g} psia): the mean chamber pressure P_av, "
                f"{actuator.average_pressure / actuator.supply_pressure:.3g} of supply "
                "(Table 3-IV), must stay above atmospheric",
            )
    return pressures


def _at_supply(actuator: ActuatorParameters, pressure: float) -> ActuatorParameters:
    if pressure == actuator.supply_pressure:
        return actuator
    return actuator.with_supply_pressure(pressure)


@dataclass(frozen=True)
class ImpedanceMap:
    """A sweep's records: one row per test, SI. ``rows`` are dicts with the keys of
    ``COLUMNS``; ``columns(name)`` gives one as an array."""

    rows: list[dict[str, Any]]
    payload_mass: float
    duration: float

    COLUMNS: ClassVar[dict[str, str]] = {
        "stiffness": "N/m", "damping": "N*s/m", "force_gain": "A/N",
        "supply_pressure": "Pa", "position": "m", "disturbance_force": "N",
        "verdict": "", "stable": "", "settled": "",
        "measured_stiffness": "N/m", "dynamic_stiffness": "N/m",
        "measured_damping": "N*s/m", "fit_error": "", "settling_time": "s",
        "peak_deflection": "m",
    }
    """Column -> SI unit. ``stiffness``, ``damping``, ``force_gain`` are the controller's K_x,
    K_v, K_aK_F; ``measured_stiffness`` the static F/deflection (settled rows only);
    ``dynamic_stiffness`` and ``measured_damping`` the fitted K and B (stable rows)."""

    def column(self, name: str) -> np.ndarray:
        """One column over all rows as an array."""
        if name not in self.COLUMNS:
            raise ParameterError("column", name, f"must be one of {', '.join(self.COLUMNS)}")
        return np.array([row[name] for row in self.rows])

    def stable_rows(self) -> list[dict[str, Any]]:
        """The rows of stable tests."""
        return [row for row in self.rows if row["stable"]]

    def settled_rows(self) -> list[dict[str, Any]]:
        """The rows of tests that settled (a static stiffness was read)."""
        return [row for row in self.rows if row["settled"]]

    def max_stable_stiffness(self) -> dict[str, Any] | None:
        """The settled row with the highest measured static stiffness (None if none)."""
        rows = self.settled_rows()
        return max(rows, key=lambda r: r["measured_stiffness"]) if rows else None

    def min_stiffness(self) -> dict[str, Any] | None:
        """The settled row with the lowest measured static stiffness (None if none)."""
        rows = self.settled_rows()
        return min(rows, key=lambda r: r["measured_stiffness"]) if rows else None

    def min_damping(self) -> dict[str, Any] | None:
        """The stable row with the lowest fitted damping among those whose mass-spring-damper
        fits within ``FIT_TOLERANCE`` (None if none): a poorer fit's B describes nothing."""
        rows = [r for r in self.stable_rows() if math.isfinite(r["measured_damping"])
                and r["fit_error"] <= FIT_TOLERANCE]
        return min(rows, key=lambda r: r["measured_damping"]) if rows else None

    def as_json(self) -> dict[str, Any]:
        """A JSON-ready record: units, settings and rows (NaN as None)."""
        def clean(value: Any) -> Any:
            if isinstance(value, float) and not math.isfinite(value):
                return None
            return value

        return {
            "units": dict(self.COLUMNS), "payload_mass": self.payload_mass,
            "duration": self.duration,
            "rows": [{k: clean(v) for k, v in row.items()} for row in self.rows],
        }


def _row(test: ImpedanceTest, measured: ImpedanceMeasurement) -> dict[str, Any]:
    controller = test.controller
    gains = (
        (controller.stiffness, controller.damping, controller.force_gain)
        if isinstance(controller, ImpedanceController) else (math.nan, math.nan, 0.0)
    )
    return {
        "stiffness": gains[0], "damping": gains[1], "force_gain": gains[2],
        "supply_pressure": test.actuator.supply_pressure, "position": test.position,
        "disturbance_force": test.disturbance_force, "verdict": measured.verdict,
        "stable": measured.stable, "settled": measured.settled,
        "measured_stiffness": measured.static_stiffness,
        "dynamic_stiffness": measured.dynamic_stiffness,
        "measured_damping": measured.damping, "fit_error": measured.fit_error,
        "settling_time": measured.settling_time,
        "peak_deflection": measured.peak_deflection,
    }


def impedance_tests(
    actuator: ActuatorParameters,
    *,
    stiffnesses: Sequence[float] | np.ndarray,
    dampings: Sequence[float],
    force_gains: Sequence[float],
    supply_pressures: Sequence[float],
    payload_mass: float,
    positions: Sequence[float] = (0.0,),
) -> list[ImpedanceTest]:
    """Every combination of the grids as an ImpedanceTest of an ImpedanceController (SI:
    K_x N/m, K_v N s/m, K_aK_F A/N, P_s Pa absolute, x m), each pushed by
    ``disturbance_for(actuator at that supply, K_x)``."""
    count = math.prod(len(axis) for axis in (stiffnesses, dampings, force_gains,
                                             supply_pressures, positions))
    check_memory(f"this map's {count:,} tests", count, TEST_BYTES,
                 "Give fewer stiffnesses, dampings, force gains or supplies")
    stiffnesses = sweep_values("stiffnesses", stiffnesses, '"300 lbf/ft"', zero_allowed=False)
    dampings = sweep_values("dampings", dampings, '"0 lbf*s/ft"')
    force_gains = sweep_values("force_gains", force_gains, '"0.3 mA/lbf"', zero_allowed=False)
    pressures = _supplies(actuator, supply_pressures)
    positions = [float(p) for p in positions]
    if not positions:
        raise ParameterError("positions", positions, 'must list at least one, e.g. "0 in"')
    non_negative("payload_mass", payload_mass, PAYLOAD_MASS_ALLOWED)
    tests = []
    for pressure in pressures:
        supplied = _at_supply(actuator, pressure)
        for stiffness in stiffnesses:
            force = disturbance_for(supplied, stiffness)
            for damping in dampings:
                for gain in force_gains:
                    for position in positions:
                        controller = ImpedanceController(
                            Step(0.0, offset=position), stiffness=stiffness,
                            force_gain=gain, damping=damping,
                        )
                        tests.append(ImpedanceTest(supplied, controller, payload_mass, force,
                                                   position))
    return tests


def impedance_map(
    actuator: ActuatorParameters,
    *,
    stiffnesses: Sequence[float] | np.ndarray,
    dampings: Sequence[float],
    force_gains: Sequence[float],
    supply_pressures: Sequence[float],
    payload_mass: float,
    position: float = 0.0,
    duration: float = DEFAULT_DURATION,
    progress: Progress | None = None,
    executor: Executor | None = None,
) -> ImpedanceMap:
    """Measure the impedance controller (eq. 5.11) over the grid of its settings.

    Every combination of the grids is tested as in ``measure_impedance``, the payload pushed
    by ``disturbance_for`` K_x; the tests' chunks go to ``executor`` (``measure_impedances``).

    Parameters
    ----------
    actuator : ActuatorParameters
        The actuator, SI.
    stiffnesses : sequence of float
        K_x, N/m, > 0.
    dampings : sequence of float
        K_v, N s/m, >= 0.
    force_gains : sequence of float
        K_aK_F, A/N, > 0.
    supply_pressures : sequence of float
        P_s, Pa absolute (P_av and rho_av scale with it,
        ``ActuatorParameters.with_supply_pressure``).
    payload_mass : float
        The payload, kg, >= 0.
    position : float, optional
        The set-point, m (default 0).
    duration : float, optional
        Each run's length, s (default ``DEFAULT_DURATION``).
    progress : callable, optional
        Called with (done, total) as the tests' chunks complete.
    executor : Executor, optional
        Where the chunks run (default: this process, over the free cores).

    Returns
    -------
    ImpedanceMap
        One row per test, SI (the keys of ``COLUMNS``).

    Raises
    ------
    ParameterError
        For an empty grid, a value out of its range, or more tests than memory allows.
    """
    tests = impedance_tests(
        actuator, stiffnesses=stiffnesses, dampings=dampings, force_gains=force_gains,
        supply_pressures=supply_pressures, payload_mass=payload_mass, positions=(position,),
    )
    measured = measure_impedances(tests, duration=duration, progress=progress,
                                  executor=executor)
    return ImpedanceMap([_row(t, m) for t, m in zip(tests, measured, strict=True)],
                        payload_mass, duration)


@dataclass(frozen=True)
class NaturalRange:
    """The open-loop actuator's measured air spring and damping over supply, position and
    damper opening. Each row: ``supply_pressure`` Pa, ``position`` m, ``damper_opening``
    (None: removed), the fitted ``dynamic_stiffness`` N/m and ``measured_damping`` N s/m,
    ``model_stiffness`` (eq. 5.3 with k P_av, the model's own) and ``eq_5_3_stiffness``
    (eq. 5.3 with n = k at the initial 80 % of supply, the thesis's ideal line), N/m."""

    rows: list[dict[str, Any]]
    payload_mass: float
    duration: float

    def column(self, name: str) -> np.ndarray:
        """One column over all rows as an array (None as NaN)."""
        return np.array([math.nan if row[name] is None else row[name] for row in self.rows],
                        dtype=float)

    def centred(self, supply_pressure: float | None = None) -> list[dict[str, Any]]:
        """Rows with the ram centred (at ``supply_pressure`` Pa if given)."""
        return [r for r in self.rows if r["position"] == 0.0
                and (supply_pressure is None or r["supply_pressure"] == supply_pressure)]


def _with_damper(actuator: ActuatorParameters, opening: float | None) -> ActuatorParameters:
    if opening is None:
        return actuator.with_overrides(damper_installed=False)
    within(
        "damper_openings", opening, 0.0, 1.0,
        "each must be a damper valve opening a_d in (0, 1], or None for the damper removed",
        include_low=False,
    )
    return actuator.with_overrides(damper_installed=True, damper_opening=opening)


def natural_range(
    actuator: ActuatorParameters,
    *,
    supply_pressures: Sequence[float],
    positions: Sequence[float] = (0.0,),
    damper_openings: Sequence[float | None] = (None,),
    payload_mass: float,
    duration: float = 1.0,
    progress: Progress | None = None,
) -> NaturalRange:
    """Measure the open-loop actuator's natural stiffness and damping (Section 5.2).

    Zero current, spool at null, chambers at 80 % of each supply in ``supply_pressures``
    (Pa, absolute), the ram at each of ``positions`` (m), with each of ``damper_openings``
    (a_d in (0, 1], None: damper removed); the payload ``payload_mass`` kg is pushed as in
    ``measure_impedance`` by ``disturbance_for`` the model's own air stiffness there. The
    window is short (1 s by default) because leakage makes the static deflection creep:
    the fitted dynamic stiffness is the one to read, as the thesis did with an oscillating
    force ("approximate measurements", p. 85).
    """
    pressures = _supplies(actuator, supply_pressures)
    positions = [float(p) for p in positions]
    openings = list(damper_openings)
    if not positions or not openings:
        raise ParameterError("positions" if not positions else "damper_openings", [],
                             "must list at least one value")
    non_negative("payload_mass", payload_mass, PAYLOAD_MASS_ALLOWED)
    rows: list[dict[str, Any]]
    tests, rows = [], []
    for opening in openings:
        fitted = _with_damper(actuator, opening)
        for pressure in pressures:
            supplied = _at_supply(fitted, pressure)
            for position in positions:
                model = model_stiffness(supplied, position=position)
                force = toward_centre(position) * disturbance_for(
                    supplied, model, through_valve=False
                )
                tests.append(ImpedanceTest(supplied, OpenLoop(Step(0.0)), payload_mass, force,
                                           position))
                rows.append({
                    "supply_pressure": pressure, "position": position,
                    "damper_opening": opening, "model_stiffness": model,
                    "eq_5_3_stiffness": natural_stiffness(supplied, position=position),
                    "disturbance_force": force,
                })
    measured = measure_impedances(tests, duration=duration, progress=progress)
    for row, m in zip(rows, measured, strict=True):
        row.update(verdict=m.verdict, dynamic_stiffness=m.dynamic_stiffness,
                   measured_damping=m.damping, fit_error=m.fit_error,
                   creep_velocity=m.creep_velocity)
    return NaturalRange(rows, payload_mass, duration)


def end_of_travel(
    actuator: ActuatorParameters,
    rows: Sequence[dict[str, Any]],
    *,
    payload_mass: float,
    fraction: float = END_FRACTION,
    duration: float = DEFAULT_DURATION,
    progress: Progress | None = None,
) -> ImpedanceMap:
    """Repeat the tests of ``rows`` (rows of an ``ImpedanceMap`` of ``actuator``) with the ram
    and its set-point at +-``fraction`` of the half stroke (Section 5.5.1: "less stable at
    the extremes of its travel").

    The disturbance keeps its size but pushes toward the centre, away from the nearer stop,
    so that a stop is struck only by an oscillation that grows. Two rows per row given:
    the -x end first.
    """
    within("fraction", fraction, 0.0, 1.0, "must lie strictly between 0 and 1 (of the "
           "half stroke), e.g. 0.8", include_low=False, include_high=False)
    tests = []
    for row in rows:
        supplied = _at_supply(actuator, row["supply_pressure"])
        for side in (-1.0, 1.0):
            position = side * fraction * supplied.half_stroke
            controller = ImpedanceController(
                Step(0.0, offset=position), stiffness=row["stiffness"],
                force_gain=row["force_gain"], damping=row["damping"],
            )
            force = toward_centre(position) * abs(row["disturbance_force"])
            tests.append(ImpedanceTest(supplied, controller, payload_mass, force, position))
    measured = measure_impedances(tests, duration=duration, progress=progress)
    return ImpedanceMap([_row(t, m) for t, m in zip(tests, measured, strict=True)],
                        payload_mass, duration)
