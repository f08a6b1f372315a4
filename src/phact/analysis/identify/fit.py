"""Identification: named parameters of the non-linear model fitted to data by least squares.

The free parameters (:mod:`.free`) are moved, in scaled and bounded coordinates, by
``scipy.optimize.least_squares`` (trust-region reflective) to minimise the sum of squares of
every experiment's scaled misfits. Beside them each time series fits the initial values it
measures (position, pressures: :attr:`~.time_series.TimeSeriesExperiment.nuisance`), which
read off its first noisy samples would bias every estimate. The Jacobian is taken by forward
differences, all its columns of one experiment simulated together in one batch
(``run_batch``).

Uncertainty. Each channel's misfit r_c (n_c values) is divided by its scale. Where a channel's
noise is not given, its scale is set, after a first fit, to the scatter the fit leaves, and
the fit is repeated: every channel is then weighed by its own noise. At the optimum each
channel's residual variance is s_c^2 = sum(r_c^2) / (n_c - p n_c / N) (the p degrees of
freedom shared among the N residuals pro rata), and the covariance of the estimates is
(J^T W J)^-1 with W = diag(1 / s_c^2): the Gauss-Newton covariance s^2 (J^T J)^-1 with one
s^2 per channel; the parameters' block of it is their covariance with the initial states
left free. A parameter whose standard error exceeds its value, or two whose correlation
exceeds :data:`CORRELATION_LIMIT`, are not identifiable from the data, and are named.
"""

from __future__ import annotations

import datetime
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Protocol

import numpy as np
from scipy.optimize import least_squares

from phact.errors import ParameterError
from phact.parameters import ActuatorParameters

from .free import FreeParameter, free_parameters

__all__ = [
    "CORRELATION_LIMIT",
    "DIFFERENCE_STEP",
    "Experiment",
    "Identification",
    "identify",
]

DIFFERENCE_STEP = 1e-3
"""Forward-difference step of the Jacobian, relative to each scaled parameter (which starts at
1): large enough to stand above the rounding and step-location scatter of a fixed-step run,
small enough that the model is linear over it."""

FAILED_RESIDUAL = 1e3
"""Each misfit of a trial whose parameters are refused or whose run fails, in scale units:
far above any fit's, so that the optimiser steps back from it."""

NULL_SHARE = 1e-3
"""Share of a parameter in a direction the data do not see (an eigenvector of J^T W J with a
vanishing eigenvalue) above which it takes part in it."""

CORRELATION_LIMIT = 0.99
"""|correlation| of two estimates above which the data fix only a combination of the two."""

BOUND_MARGIN = 0.01
"""How far inside its bound a parameter that starts on one (a leakage of 0, a valve opening
of 1) starts, in scaled units: 1 % of its scale."""

MAX_PASSES = 3
"""Fits at most: the first with the starting scales, the others after each channel's noise
has been measured (once the scales agree with the scatter to 20 %, no further pass)."""

RESCALE_TOLERANCE = 0.2
"""A channel whose scatter is within this fraction of its scale needs no further pass."""


class Experiment(Protocol):
    """What the fit needs of an experiment (a time series, a frequency response)."""

    label: str
    channels: tuple[str, ...]
    scales: np.ndarray
    known_noise: tuple[bool, ...]
    nuisance: tuple  # of objects with name, si_unit, start, scale, low, high (SI)

    @property
    def channel_labels(self) -> tuple[str, ...]: ...
    @property
    def channel_units(self) -> tuple[str, ...]: ...
    @property
    def sizes(self) -> tuple[int, ...]: ...
    def residuals(self, actuators: Sequence[ActuatorParameters],
                  states: Sequence[Sequence[float]] | None = None,
                  ) -> list[np.ndarray | None]: ...
    def with_scales(self, scales: Sequence[float]) -> Experiment: ...


@dataclass(frozen=True, eq=False)
class Identification:
    """The outcome of :func:`identify`, SI throughout.

    Attributes
    ----------
    actuator : ActuatorParameters
        The fitted set; the sources of the freed parameters say where they come from.
    free : tuple of FreeParameter
        The freed parameters (their NAMEs are ``names``, their SI units ``units``).
    estimate : numpy.ndarray
        Each free parameter's estimate, in its SI unit.
    standard_error : numpy.ndarray
        Each estimate's standard error, in its SI unit.
    covariance : numpy.ndarray
        The estimates' covariance (the parameters' block, the initial states left free).
    correlation : numpy.ndarray
        Their correlation, 1 on the diagonal, NaN where undefined.
    channels : tuple of str
        The fitted channels, every experiment's in turn.
    channel_units : tuple of str
        Their SI units.
    noise : numpy.ndarray
        Per channel, the standard deviation of its misfit at the optimum, in its unit.
    rms : numpy.ndarray
        Per channel, its rms misfit over the scale it was weighed by (1 where the given noise
        is what is left).
    residuals : int
        How many residuals were fitted.
    evaluations : int
        How many misfit evaluations the fit made.
    passes : int
        How many passes of the fit (each after rescaling the channels to their noise).
    converged : bool
        Whether the last pass's least-squares converged.
    message : str
        That pass's message (SciPy's).
    data : tuple of str
        The experiments' labels.
    states : tuple of str
        The records' initial values fitted beside the parameters.
    state_units : tuple of str
        Their SI units.
    state_estimate : numpy.ndarray
        Their estimates.
    state_error : numpy.ndarray
        Their standard errors.
    warnings : tuple of str
        The parameters the data do not identify, and any other doubt.
    """

    actuator: ActuatorParameters
    free: tuple[FreeParameter, ...]
    estimate: np.ndarray
    standard_error: np.ndarray
    covariance: np.ndarray
    correlation: np.ndarray
    channels: tuple[str, ...]
    channel_units: tuple[str, ...]
    noise: np.ndarray
    rms: np.ndarray
    residuals: int
    evaluations: int
    passes: int
    converged: bool
    message: str
    data: tuple[str, ...]
    states: tuple[str, ...] = ()
    state_units: tuple[str, ...] = ()
    state_estimate: np.ndarray = field(default_factory=lambda: np.zeros(0))
    state_error: np.ndarray = field(default_factory=lambda: np.zeros(0))
    warnings: tuple[str, ...] = field(default=())

    @property
    def names(self) -> tuple[str, ...]:
        """The free parameters' NAMEs."""
        return tuple(p.name for p in self.free)

    @property
    def units(self) -> tuple[str, ...]:
        """Their SI units."""
        return tuple(p.si_unit for p in self.free)

    @property
    def start(self) -> np.ndarray:
        """Their starting values, SI."""
        return np.array([p.start for p in self.free])

    def as_dict(self) -> dict[str, object]:
        """JSON-ready (SI; an infinite standard error is None)."""
        return {
            "data": list(self.data),
            "parameters": [
                {"name": p.name, "unit": p.si_unit, "start": p.start, "estimate": float(e),
                 "standard_error": _finite(s)}
                for p, e, s in zip(self.free, self.estimate, self.standard_error, strict=True)
            ],
            "correlation": [[_finite(c) for c in row] for row in self.correlation],
            "initial_state": [
                {"name": n, "unit": u, "estimate": float(e), "standard_error": _finite(s)}
                for n, u, e, s in zip(self.states, self.state_units, self.state_estimate,
                                      self.state_error, strict=True)
            ],
            "channels": [
                {"channel": c, "unit": u, "noise": float(n), "rms_over_scale": float(r)}
                for c, u, n, r in zip(self.channels, self.channel_units, self.noise, self.rms,
                                      strict=True)
            ],
            "residuals": self.residuals,
            "evaluations": self.evaluations,
            "passes": self.passes,
            "converged": self.converged,
            "message": self.message,
            "warnings": list(self.warnings),
        }


def _finite(value: float) -> float | None:
    return float(value) if np.isfinite(value) else None


class _Problem:
    """The misfit as a function of the scaled coordinates, with its Jacobian, cached.

    The coordinates are the free parameters', then each experiment's nuisance values (its
    initial state), each divided by its scale.
    """

    def __init__(self, start: ActuatorParameters, free: Sequence[FreeParameter],
                 experiments: Sequence[Experiment]) -> None:
        self.start, self.free = start, tuple(free)
        self.experiments = list(experiments)
        self.nuisance = [state for e in self.experiments for state in e.nuisance]
        everything = [*self.free, *self.nuisance]
        self.scale = np.array([item.scale for item in everything])
        self.low = np.array([item.low for item in everything]) / self.scale
        self.high = np.array([item.high for item in everything]) / self.scale
        x0 = np.array([item.start for item in everything]) / self.scale
        # Trust-region reflective cannot leave a start that sits on a bound (its scaling by
        # the distance to the bound stops every step): such a start moves BOUND_MARGIN in.
        x0 = np.where(x0 <= self.low, self.low + BOUND_MARGIN, x0)
        self.x0 = np.where(x0 >= self.high, self.high - BOUND_MARGIN, x0)
        self.size = sum(sum(e.sizes) for e in self.experiments)
        self.cache: dict[bytes, np.ndarray | None] = {}
        self.evaluations = 0

    def actuator(self, x: np.ndarray) -> ActuatorParameters:
        actuator = self.start
        for parameter, value, scale in zip(self.free, x, self.scale, strict=False):
            actuator = parameter.applied(actuator, float(value) * scale)
        return actuator

    def _states(self, x: np.ndarray) -> list[np.ndarray]:
        """Each experiment's nuisance values at ``x``, SI."""
        values = x[len(self.free):] * self.scale[len(self.free):]
        out, at = [], 0
        for experiment in self.experiments:
            out.append(values[at:at + len(experiment.nuisance)])
            at += len(experiment.nuisance)
        return out

    def evaluate(self, points: Sequence[np.ndarray]) -> list[np.ndarray | None]:
        """The concatenated misfits at each point, None where a trial fails; one batch per
        experiment for all the points."""
        kept: list[tuple[ActuatorParameters, list[np.ndarray]] | None] = []
        for x in points:
            try:
                kept.append((self.actuator(x), self._states(x)))
            except ParameterError:
                kept.append(None)
        valid = [k for k in kept if k is not None]
        self.evaluations += len(valid)
        # Each experiment's nuisance values, an array each (read as a sequence of floats).
        parts = [iter(e.residuals([a for a, _ in valid],
                                  [states[i] for _, states in valid]))  # type: ignore[misc]
                 if valid else iter(()) for i, e in enumerate(self.experiments)]
        out: list[np.ndarray | None] = []
        for k in kept:
            if k is None:
                out.append(None)
                continue
            blocks = [next(part) for part in parts]
            out.append(None if any(b is None for b in blocks)
                       else np.concatenate(blocks))  # type: ignore[arg-type]  # none is None
        return out

    def fun(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        key = x.tobytes()
        if key not in self.cache:
            self.cache[key] = self.evaluate([x])[0]
        found = self.cache[key]
        return np.full(self.size, FAILED_RESIDUAL) if found is None else found

    def jac(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        base = self.fun(x)
        steps = DIFFERENCE_STEP * np.maximum(1.0, np.abs(x))
        # Step towards the inside of the bounds.
        steps = np.where(x + steps > self.high, -steps, steps)
        unit = np.eye(x.size)
        columns = self.evaluate([x + step * e for step, e in zip(steps, unit, strict=True)])
        retry = [i for i, c in enumerate(columns) if c is None]
        if retry:
            again = self.evaluate([x - steps[i] * unit[i] for i in retry])
            for i, column in zip(retry, again, strict=True):
                columns[i] = column
                steps[i] = -steps[i]
        jacobian = np.zeros((self.size, x.size))
        for i, column in enumerate(columns):
            if column is not None:
                jacobian[:, i] = (column - base) / steps[i]
        return jacobian

    def rescaled(self, experiments: Sequence[Experiment]) -> None:
        self.experiments = list(experiments)
        self.cache.clear()


def _channel_slices(experiments: Sequence[Experiment]) -> list[slice]:
    slices, at = [], 0
    for experiment in experiments:
        for size in experiment.sizes:
            slices.append(slice(at, at + size))
            at += size
    return slices


def _rescaled(experiments: Sequence[Experiment], rms: np.ndarray) -> list[Experiment] | None:
    """Experiments whose unknown-noise channels are scaled by the scatter left, or None if
    every such channel's scale already agrees with it."""
    out, index, changed = [], 0, False
    for experiment in experiments:
        count = len(experiment.channels)
        ratio = rms[index:index + count]
        known = np.asarray(experiment.known_noise, dtype=bool)
        needs = ~known & (np.abs(ratio - 1.0) > RESCALE_TOLERANCE) & (ratio > 0.0)
        changed |= bool(np.any(needs))
        factor = np.where(~known & (ratio > 0.0), ratio, 1.0)
        out.append(experiment.with_scales(experiment.scales * factor))
        index += count
    return out if changed else None


def _covariance(jacobian: np.ndarray, residual: np.ndarray, slices: Sequence[slice],
                scale: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(covariance of the SI estimates, each channel's residual variance s_c^2, the
    directions of the scaled coordinates the data do not see, one column each)."""
    n, p = jacobian.shape
    variance = np.array([np.sum(residual[s] ** 2) / max((s.stop - s.start) * (1 - p / n), 1.0)
                         for s in slices])
    weights = np.concatenate([np.full(s.stop - s.start, 1.0 / max(v, 1e-300))
                              for s, v in zip(slices, variance, strict=True)])
    information = jacobian.T @ (jacobian * weights[:, None])
    eigenvalues, vectors = np.linalg.eigh(information)
    largest = float(np.max(eigenvalues)) if eigenvalues.size else 0.0
    good = eigenvalues > max(largest, 0.0) * 1e-12
    if largest <= 0.0:
        good[:] = False
    covariance = (vectors[:, good] / eigenvalues[good]) @ vectors[:, good].T
    # A parameter with a share in a direction the data do not see has no finite variance.
    null = vectors[:, ~good]
    # A parameter the data do not change with at all is a direction of its own: kept apart,
    # so that the directions of several such parameters do not mix in the eigenvectors.
    unseen = np.diag(information) <= max(float(np.max(np.diag(information))), 0.0) * 1e-24
    if np.any(unseen) and null.size:
        rest = null.copy()
        rest[unseen] = 0.0
        basis, kept, _ = np.linalg.svd(rest, full_matrices=False)
        null = np.concatenate([np.eye(p)[:, unseen], basis[:, kept > 0.5]], axis=1)
    blind = np.any(np.abs(null) > NULL_SHARE, axis=1) | unseen
    covariance[blind, :] = np.inf
    covariance[:, blind] = np.inf
    return covariance * np.outer(scale, scale), variance, null


def _blind_warnings(names: Sequence[str], null: np.ndarray) -> list[str]:
    """A sentence per direction the data do not see: one parameter they do not change with,
    or a combination of several of which they fix only the rest."""
    found = []
    for vector in null.T:
        members = [name for name, share in zip(names, vector, strict=True)
                   if abs(share) > NULL_SHARE]
        if len(members) == 1:
            found.append(f"{members[0]} is not identifiable from these data: they do not "
                         "change with it (its variance is infinite)")
        elif members:
            found.append(f"{' and '.join(members)} are not identifiable from these data one "
                         "by one: changed together in one proportion they leave the data as "
                         "they are (their variances are infinite); free fewer of them")
    return found


def _warnings(free: Sequence[FreeParameter], estimate: np.ndarray, error: np.ndarray,
              correlation: np.ndarray, converged: bool, message: str) -> list[str]:
    found: list[str] = []
    for parameter, value, sigma in zip(free, estimate, error, strict=True):
        if not np.isfinite(sigma):
            continue  # named with the direction the data do not see
        if sigma > abs(value):
            found.append(f"{parameter.name} is not identifiable from these data: its standard "
                         f"error {sigma:.3g} {parameter.si_unit} exceeds its value "
                         f"{value:.3g}".rstrip())
        for bound in (parameter.low, parameter.high):
            if np.isfinite(bound) and abs(value - bound) <= 1e-6 * parameter.scale:
                found.append(f"{parameter.name} ended on its bound {bound:.6g} "
                             f"{parameter.si_unit}: the data push it past what it may be")
    for i in range(len(free)):
        for j in range(i + 1, len(free)):
            r = correlation[i, j]
            if np.isfinite(r) and abs(r) > CORRELATION_LIMIT:
                found.append(f"{free[i].name} and {free[j].name} are correlated (r = {r:.4f}): "
                             "the data fix only a combination of them; free one of them, or "
                             "add a record that tells them apart")
    if not converged:
        found.append(f"the fit stopped before converging ({message}); its estimates are the "
                     "best found")
    return found


def identify(
    actuator: ActuatorParameters,
    experiments: Sequence[Experiment],
    names: Sequence[str],
    start: Mapping[str, float] | None = None,
    max_evaluations: int = 60,
    progress: Callable[[str], None] | None = None,
) -> Identification:
    """Fit the parameters ``names`` of ``actuator`` to ``experiments`` (module docstring).

    Parameters
    ----------
    actuator : ActuatorParameters
        The set it starts from, SI.
    experiments : sequence of Experiment
        The records to fit (:func:`time_series_experiment`, :func:`frequency_experiment`).
    names : sequence of str
        The parameters to free (see :func:`~.free.free_parameters`).
    start : mapping of str to float, optional
        Starting values (SI) other than the set's, by name.
    max_evaluations : int, optional
        Bounds the misfit evaluations of each pass (each Jacobian costs one batch more);
        default 60.
    progress : callable, optional
        Told of each pass, in words.

    Returns
    -------
    Identification
        The estimates, their uncertainties and the fitted set.

    Raises
    ------
    ParameterError
        For bad names, no experiment, fewer residuals than free parameters, or a simulation
        that fails at the starting values.
    """
    if not experiments:
        raise ParameterError("data", "none", "give at least one record to identify from")
    started, free = free_parameters(actuator, names, start)
    problem = _Problem(started, free, experiments)
    if problem.size <= problem.x0.size:
        raise ParameterError("data", f"{problem.size} residuals",
                             f"too few to fit {problem.x0.size} values; give longer records")
    x = problem.x0
    if problem.evaluate([x])[0] is None:
        raise ParameterError(
            "--free", ",".join(names),
            "the simulation fails at the starting values (a chamber empties, or the set "
            "refuses them): check the parameter set, the load and the records' units",
        )
    slices = _channel_slices(problem.experiments)
    solution = None
    passes = 0
    for passes in range(1, MAX_PASSES + 1):
        if progress is not None:
            progress(f"pass {passes}: fitting {', '.join(names)}")
        solution = least_squares(problem.fun, x, jac=problem.jac,
                                 bounds=(problem.low, problem.high), method="trf",
                                 x_scale=1.0, max_nfev=max_evaluations)
        x = solution.x
        residual = problem.fun(x)
        rms = np.array([np.sqrt(np.mean(residual[s] ** 2)) for s in slices])
        rescaled = _rescaled(problem.experiments, rms)
        if rescaled is None or passes == MAX_PASSES:
            break
        problem.rescaled(rescaled)
    assert solution is not None
    residual = problem.fun(x)
    covariance, variance, null = _covariance(problem.jac(x), residual, slices,
                                             problem.scale)
    with np.errstate(invalid="ignore"):
        error = np.sqrt(np.diag(covariance))
        correlation = covariance / np.outer(error, error)
    correlation[~np.isfinite(correlation)] = np.nan
    np.fill_diagonal(correlation, 1.0)
    estimate = x * problem.scale
    p = len(free)
    scales = np.concatenate([e.scales for e in problem.experiments])
    labels = tuple(label for e in problem.experiments for label in e.channel_labels)
    units = tuple(unit for e in problem.experiments for unit in e.channel_units)
    data = tuple(e.label for e in problem.experiments)
    converged = bool(solution.status > 0)
    fitted = _with_sources(problem.actuator(x), free, error[:p], data)
    return Identification(
        actuator=fitted, free=free, estimate=estimate[:p], standard_error=error[:p],
        covariance=covariance[:p, :p], correlation=correlation[:p, :p], channels=labels,
        channel_units=units, noise=np.sqrt(variance) * scales, rms=np.sqrt(variance),
        residuals=problem.size, evaluations=problem.evaluations, passes=passes,
        converged=converged, message=str(solution.message), data=data,
        states=tuple(state.name for state in problem.nuisance),
        state_units=tuple(state.si_unit for state in problem.nuisance),
        state_estimate=estimate[p:], state_error=error[p:],
        warnings=tuple(_blind_warnings([*names, *(s.name for s in problem.nuisance)], null)
                       + _warnings(free, estimate[:p], error[:p], correlation[:p, :p],
                                   converged, str(solution.message))),
    )


def identified_source(data: Sequence[str], sigma: float, unit: str,
                      day: datetime.date | None = None) -> str:
    """The source of an identified value: the data, the tool and date, and its 1-sigma."""
    day = datetime.date.today() if day is None else day
    spread = (f"+- {sigma:.3g} {unit}".rstrip() if np.isfinite(sigma)
              else "+- inf (not identifiable)")
    return (f"identified from {', '.join(data)} (phact identify, {day.isoformat()}): "
            f"{spread} (1 sigma)")


def _with_sources(actuator: ActuatorParameters, free: Sequence[FreeParameter],
                  error: np.ndarray, data: Sequence[str]) -> ActuatorParameters:
    sources = dict(actuator.sources)
    for parameter, sigma in zip(free, error, strict=True):
        sources[parameter.name] = identified_source(data, float(sigma), parameter.si_unit)
    return replace(actuator, sources=sources)
