"""The search: SciPy's seeded differential evolution over the freed ranges, then a local polish.

Each freed NAME is searched on [0, 1], even in its range (in log where the range spans a
decade or more). The population goes to the figures in batches (``vectorized``: one call per
generation, cut into chunks on an executor, a Dask cluster's with ``--cluster``), and each
design is read once (a cache by its coordinates). Bounds are scipy ``NonlinearConstraint``s
on the same batches, so differential evolution keeps feasible designs over infeasible ones
(Lampinen's rule); a design whose figure does not exist (NaN) or whose values the set refuses
breaks every bound and scores :data:`UNREACHABLE`.

The objective: for targets, the sum of squared relative misses ((f - t)/|t|)^2; for one
figure to minimize or maximize, the figure (negated to maximize). The polish starts from the
evolution's best: for targets, least squares (trust region reflective) on the relative misses;
with bounds, or for one figure, SLSQP with the bounds as inequalities; each with
forward-difference Jacobians evaluated as one batch of N + 1 designs. The best feasible of
the start and the polished designs is kept.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import (
    NonlinearConstraint,
    differential_evolution,
    least_squares,
    minimize,
)

from phact.errors import ParameterError

from .design import Design, apply_values
from .figures import evaluate_chunk, resolve
from .spec import Bound, Goal, Range

__all__ = ["UNREACHABLE", "Evaluation", "Problem", "Search", "evolve", "polish"]

UNREACHABLE = 1e30
"""The objective of a design whose figures cannot be read (a refused value, no figure)."""

_STEP = 1e-6
"""Forward-difference step of the polish's Jacobians, in the [0, 1] coordinates."""


@dataclass(frozen=True)
class Problem:
    """What is searched: the base design, the freed ranges, the goals (targets, or one or two
    figures to minimize or maximize) and the bounds."""

    design: Design
    ranges: tuple[Range, ...]
    goals: tuple[Goal, ...]
    bounds: tuple[Bound, ...] = ()

    @property
    def figures(self) -> tuple[str, ...]:
        """Every figure read (their own names), goals first."""
        names = [resolve(g.figure) for g in self.goals] + [resolve(b.figure)
                                                             for b in self.bounds]
        return tuple(dict.fromkeys(names))

    def values(self, shares: np.ndarray) -> dict[str, float]:
        """NAME -> SI value at the coordinates ``shares`` in [0, 1]."""
        return {r.name: r.value(float(np.clip(u, 0.0, 1.0)))
                for r, u in zip(self.ranges, shares, strict=True)}


@dataclass
class Evaluation:
    """One design's reading: its values (SI), figures (SI, NaN: none), objective and bound
    violations (<= 0: kept); ``refused`` the reason where the set refused the values."""

    values: dict[str, float]
    figures: dict[str, float]
    objective: float
    violations: np.ndarray
    refused: str | None = None

    @property
    def feasible(self) -> bool:
        """Built, every figure read, every bound kept."""
        return self.refused is None and bool(np.all(self.violations <= 0.0)) and all(
            math.isfinite(v) for v in self.figures.values())


def _objective(problem: Problem, figures: dict[str, float]) -> float:
    targets = [g for g in problem.goals if g.kind == "target"]
    if targets:
        misses = _misses(problem, figures)
        return float(np.sum(misses**2)) if np.all(np.isfinite(misses)) else UNREACHABLE
    goal = problem.goals[0]
    value = figures[resolve(goal.figure)]
    if not math.isfinite(value):
        return UNREACHABLE
    return value if goal.kind == "minimize" else -value


def _misses(problem: Problem, figures: dict[str, float]) -> np.ndarray:
    """The relative misses (f - t)/|t| of the targets (a target of 0: the plain miss)."""
    return np.array([(figures[resolve(g.figure)] - g.value) / (abs(g.value) or 1.0)
                     for g in problem.goals if g.kind == "target"])


@dataclass
class Search:
    """Reads designs in batches and keeps every reading (by coordinates) and the count.

    ``executor`` maps :func:`~.figures.evaluate_chunk` over chunks of ``chunk`` designs
    (None: this process, the whole batch one chunk); ``objective`` scores a design's figures
    (default: the problem's, or one of several for a Pareto front)."""

    problem: Problem
    executor: object | None = None
    chunk: int | None = None
    objective: Callable[[dict[str, float]], float] | None = None
    seen: dict[bytes, Evaluation] = field(default_factory=dict)
    count: int = 0

    def score(self, figures: dict[str, float]) -> float:
        """The search's objective of ``figures``."""
        return (self.objective or (lambda f: _objective(self.problem, f)))(figures)

    def read(self, shares: np.ndarray) -> list[Evaluation]:
        """The evaluations of the designs at the rows of ``shares`` (S x N), reading the
        figures of those not seen yet as one batch."""
        shares = np.atleast_2d(np.asarray(shares, float))
        keys = [np.clip(row, 0.0, 1.0).tobytes() for row in shares]
        todo: dict[bytes, tuple[dict[str, float], Design | None, str | None]] = {}
        for key, row in zip(keys, shares, strict=True):
            if key in self.seen or key in todo:
                continue
            values = self.problem.values(row)
            try:
                todo[key] = (values, apply_values(self.problem.design, values), None)
            except ParameterError as refused:
                todo[key] = (values, None, str(refused))
        built = [(key, design) for key, (_, design, _) in todo.items() if design is not None]
        readings = self._figures([design for _, design in built])
        found = dict(zip([key for key, _ in built], readings, strict=True))
        names = self.problem.figures
        for key, (values, _, refused) in todo.items():
            figures = found.get(key, dict.fromkeys(names, math.nan))
            self.seen[key] = self._evaluation(values, figures, refused)
            self.count += 1
        for key in keys:  # scored by the search's objective now (a front changes it)
            seen = self.seen[key]
            seen.objective = UNREACHABLE if seen.refused is not None else self.score(
                seen.figures)
        return [self.seen[key] for key in keys]

    def _evaluation(self, values, figures, refused) -> Evaluation:
        bounds = self.problem.bounds
        violations = np.array([
            b.violation(figures[resolve(b.figure)]) if math.isfinite(
                figures[resolve(b.figure)]) else UNREACHABLE for b in bounds])
        objective = UNREACHABLE if refused is not None else self.score(figures)
        if refused is not None:
            violations = np.full(len(bounds), UNREACHABLE)
        return Evaluation(values, figures, objective, violations, refused)

    def _figures(self, designs: Sequence[Design]) -> list[dict[str, float]]:
        if not designs:
            return []
        names = self.problem.figures
        if self.executor is None:
            return evaluate_chunk((designs, names, None))
        size = self.chunk or max(1, math.ceil(len(designs) / max(_threads(self.executor), 1)))
        chunks = [(designs[i:i + size], names, None) for i in range(0, len(designs), size)]
        return [row for part in self.executor.map(evaluate_chunk, chunks) for row in part]


def _threads(executor) -> int:
    threads = getattr(executor, "threads", None)
    return int(threads()) if callable(threads) else 1


def evolve(search: Search, *, seed: int, population: int, generations: int,
           tolerance: float = 1e-6):
    """Differential evolution (best1bin, Latin hypercube start, seeded) on the search's
    problem in [0, 1]^N, the population read as one batch per generation; returns scipy's
    result (``x`` the best coordinates)."""
    problem = search.problem
    n = len(problem.ranges)

    def energies(shares: np.ndarray) -> np.ndarray:  # shares: N x S
        return np.array([e.objective for e in search.read(shares.T)])

    constraints = ()
    if problem.bounds:
        def violations(shares: np.ndarray) -> np.ndarray:  # N x S -> M x S
            rows = search.read(np.atleast_2d(shares.T) if shares.ndim > 1 else shares[None])
            return np.array([e.violations for e in rows]).T

        constraints = (NonlinearConstraint(violations, -np.inf, 0.0),)
    return differential_evolution(
        energies, [(0.0, 1.0)] * n, seed=seed, popsize=population, maxiter=generations,
        tol=tolerance, polish=False, vectorized=True, updating="deferred",
        constraints=constraints, init="latinhypercube",
    )


def polish(search: Search, start: np.ndarray) -> np.ndarray:
    """A local search from ``start`` (coordinates in [0, 1]^N); the better feasible of the
    two is returned. Jacobians by forward differences, each one batch of N + 1 designs."""
    problem = search.problem
    start = np.clip(np.asarray(start, float), 0.0, 1.0)
    n = start.size

    def difference(u, read):
        u = np.clip(u, 0.0, 1.0)
        steps = _steps(u, n)
        rows = search.read(np.vstack([u, *steps]))
        base = read(rows[0])
        return np.column_stack([(read(row) - base) / (step - u)[i]
                                for i, (row, step) in enumerate(zip(rows[1:], steps,
                                                                    strict=True))])

    targets = all(g.kind == "target" for g in problem.goals)
    methods = ([_least_squares] if targets else []) + (
        [_slsqp] if problem.bounds or not targets else [])
    candidates = []
    for method in methods:  # least squares solves the misses to round-off; SLSQP keeps bounds
        try:
            candidates.append(method(search, start, difference))
        except (ValueError, ArithmeticError, np.linalg.LinAlgError):
            continue
    best, best_value = start, search.read(start[None])[0]
    for candidate in candidates:
        (found,) = search.read(candidate[None])
        if found.feasible and (not best_value.feasible
                               or found.objective <= best_value.objective):
            best, best_value = candidate, found
    return best


def _least_squares(search: Search, start: np.ndarray, difference) -> np.ndarray:
    """Trust-region reflective least squares on the targets' relative misses, in [0, 1]^N."""
    problem = search.problem

    def misses(u):
        return _misses(problem, search.read(np.clip(u, 0.0, 1.0))[0].figures)

    found = least_squares(misses, start, bounds=(0.0, 1.0), method="trf",
                          jac=lambda u: difference(u, lambda e: _misses(problem, e.figures)),
                          xtol=1e-14, ftol=1e-14, gtol=1e-14, max_nfev=50)
    return np.clip(found.x, 0.0, 1.0)


def _slsqp(search: Search, start: np.ndarray, difference) -> np.ndarray:
    """SLSQP on the objective with the bounds as inequalities, in [0, 1]^N."""
    problem = search.problem
    n = start.size

    def value(u):
        return search.read(np.clip(u, 0.0, 1.0))[0].objective

    cons = [{"type": "ineq",
             "fun": lambda u: -search.read(np.clip(u, 0.0, 1.0))[0].violations,
             "jac": lambda u: -difference(u, lambda e: e.violations)}] if problem.bounds else []
    found = minimize(value, start, method="SLSQP", bounds=[(0.0, 1.0)] * n,
                     jac=lambda u: difference(u, lambda e: np.array([e.objective]))[0],
                     constraints=cons, options={"maxiter": 50, "ftol": 1e-14})
    return np.clip(found.x, 0.0, 1.0)


def _steps(u: np.ndarray, n: int) -> list[np.ndarray]:
    return [np.clip(u + _STEP * np.eye(n)[i] * (1.0 if u[i] + _STEP <= 1.0 else -1.0), 0.0,
                    1.0) for i in range(n)]
