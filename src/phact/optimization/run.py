"""An optimization from its texts to its result: one design, or a Pareto front of two figures.

:func:`optimize` reads the SOURCE and the options as ``phact optimize`` takes them (each
value with its unit), checks every one before the search starts, and runs
:mod:`.search`: with targets or one figure to minimize or maximize, differential evolution
then the polish; with two figures (``minimize=["A"], maximize=["B"]``), a Pareto front,
found by :data:`FRONT_POINTS` Chebyshev scalarizations between the two figures' own optima
(each its own seeded evolution, which finds points of a front that is not convex too),
the front being every design read that no other feasible one beats on both.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from phact.errors import ParameterError

from .design import Design, Source, apply_values, freeable, read_source
from .figures import FIGURES, figure_dimensions, resolve
from .search import UNREACHABLE, Evaluation, Problem, Search, evolve, polish
from .spec import Goal, parse_constraint, parse_free, parse_target

__all__ = ["FRONT_POINTS", "Optimization", "optimize", "problem_of"]

FRONT_POINTS = 7
"""Scalarizations a Pareto front is searched with, the two figures' own optima besides."""

POPULATION = 10
"""Designs per freed NAME in each generation (scipy's ``popsize``)."""

GENERATIONS = 30
"""Generations of the evolution at most (scipy's ``maxiter``)."""


@dataclass
class Optimization:
    """What an optimization found.

    The best design's ``values`` (SI by NAME) and ``figures`` (SI by figure as asked), whether
    it keeps every bound (``feasible``), and with two figures the front.

    Attributes
    ----------
    source : Source
        The parameter set or scenario the search started from.
    problem : Problem
        What was searched: the freed ranges, the goals and the bounds.
    best : Evaluation
        The best design's reading: its values and figures, SI.
    design : Design
        The best design, the source's with its values applied.
    evaluations : int
        How many designs were read.
    seed : int
        The seed of every evolution.
    message : str
        How the search ended, in words.
    front : list of Evaluation or None
        With two figures, the non-dominated designs, by the first figure; None with one.
    explored : list of Evaluation
        With two figures, every feasible design read.
    """

    source: Source
    problem: Problem
    best: Evaluation
    design: Design
    evaluations: int
    seed: int
    message: str
    front: list[Evaluation] | None = None
    explored: list[Evaluation] = field(default_factory=list)

    @property
    def values(self) -> dict[str, float]:
        """NAME -> SI value of the best design."""
        return dict(self.best.values)

    @property
    def figures(self) -> dict[str, float | None]:
        """FIGURE (as asked) -> SI value reached by the best design (None: it has none)."""
        return _figures_as_asked(self.problem, self.best)

    @property
    def feasible(self) -> bool:
        """Whether the best design keeps every bound and has every figure."""
        return self.best.feasible

    def as_json(self) -> dict[str, Any]:
        """``{"source", "values", "units", "figures", "figure_units", "constraints",
        "feasible", "evaluations", "seed", "message", "front"}``, every value SI."""
        units = {r.name: r.unit for r in self.problem.ranges}
        figure_units = {g.figure: _unit(g.figure, self.problem) for g in self.problem.goals}
        figure_units.update({b.figure: b.unit for b in self.problem.bounds})
        return {
            "source": self.source.text, "values": self.values, "units": units,
            "figures": self.figures, "figure_units": figure_units,
            "targets": {g.figure: g.value for g in self.problem.goals if g.kind == "target"},
            "objectives": [{"figure": g.figure, "kind": g.kind} for g in self.problem.goals
                           if g.kind != "target"],
            "constraints": [{"text": b.text, "figure": b.figure, "value": b.value,
                             "upper": b.upper, "unit": b.unit,
                             "kept": bool(v <= 0.0)} for b, v in
                            zip(self.problem.bounds, self.best.violations, strict=True)],
            "feasible": self.feasible, "evaluations": self.evaluations, "seed": self.seed,
            "message": self.message,
            "front": None if self.front is None else [
                {"values": e.values, "figures": _figures_as_asked(self.problem, e)}
                for e in self.front],
        }


def _unit(figure: str, problem: Problem) -> str:
    own = resolve(figure)
    if own in FIGURES:
        return FIGURES[own].unit
    return next((r.unit for r in problem.ranges if r.name == own), "")


def _figures_as_asked(problem: Problem, evaluation: Evaluation) -> dict[str, float | None]:
    asked = [g.figure for g in problem.goals] + [b.figure for b in problem.bounds]
    found = {}
    for name in dict.fromkeys(asked):
        value = evaluation.figures.get(resolve(name), math.nan)
        found[name] = value if math.isfinite(value) else None
    return found


def problem_of(source: Source, free: Sequence[str], target: Sequence[str] = (),
               minimize: Sequence[str] = (), maximize: Sequence[str] = (),
               constraint: Sequence[str] = ()) -> Problem:
    """The problem the texts ask for, each checked (ParameterError naming the option)."""
    names = freeable(source)
    free_kinds = {name: (dimension, _si(dimension)) for name, dimension in names.items()}
    if not free:
        raise ParameterError("--free", "", 'free at least one NAME, e.g. --free '
                             '"supply_pressure=50 psi..150 psi"')
    ranges = tuple(parse_free(text, free_kinds) for text in free)
    seen: set[str] = set()
    for r in ranges:
        bare = r.name.removeprefix("actuator.")
        if bare in seen:
            raise ParameterError("--free", r.name, "is freed twice")
        seen.add(bare)
    kinds = figure_dimensions(names)
    goals = [parse_target(text, kinds) for text in target]
    goals += [Goal(_checked(f, kinds, "--minimize"), "minimize", None, "") for f in minimize]
    goals += [Goal(_checked(f, kinds, "--maximize"), "maximize", None, "") for f in maximize]
    if not goals:
        raise ParameterError("--target", "", "say what to aim at: --target FIGURE=VALUE, "
                             "--minimize FIGURE or --maximize FIGURE")
    objectives = [g for g in goals if g.kind != "target"]
    if objectives and len(objectives) != len(goals):
        raise ParameterError("--target", target[0], "give targets or figures to minimize or "
                             "maximize, not both (a bound is --constraint)")
    if len(objectives) > 2:
        raise ParameterError("--minimize", objectives[2].figure, "at most two figures to "
                             "minimize or maximize (two give a Pareto front)")
    bounds = tuple(parse_constraint(text, kinds) for text in constraint)
    base = source.design
    for r in ranges:  # each end of each range must make a design the set accepts
        for end in (r.low, r.high):
            try:
                apply_values(base, {r.name: end})
            except ParameterError as refused:
                raise ParameterError("--free", r.text, f"{end:.6g} {r.unit} is refused: "
                                     f"{refused.allowed}") from refused
    return Problem(base, ranges, tuple(goals), bounds)


def _si(dimension: str) -> str:
    from phact.units import si_unit

    return si_unit(dimension)


def _checked(figure: str, kinds: dict[str, tuple[str, str]], option: str) -> str:
    from .spec import figure_dimension

    figure_dimension(figure, kinds, option)
    return figure


def optimize(
    source: str | Path | Source,
    free: Sequence[str],
    *,
    target: Sequence[str] = (),
    minimize: Sequence[str] = (),
    maximize: Sequence[str] = (),
    constraint: Sequence[str] = (),
    seed: int = 0,
    population: int = POPULATION,
    generations: int = GENERATIONS,
    executor: object | None = None,
) -> Optimization:
    """Search the freed NAMEs of ``source`` for the design that meets or optimizes its goals.

    The goals are ``target`` texts to meet, or one figure to minimize or maximize, keeping
    every ``constraint``; two figures to minimize or maximize give a Pareto front. Texts are as
    ``phact optimize`` takes them, with units.

    >>> found = optimize("thesis1983", ["supply_pressure=30 psi..150 psi"],
    ...                  target=["natural_stiffness_centred=500 lbf/ft"])  # doctest: +SKIP

    Parameters
    ----------
    source : str, Path or Source
        A parameter set (name or file) or a scenario file.
    free : sequence of str
        The freed NAMEs and their ranges, "NAME=LOW..HIGH".
    target : sequence of str, optional
        "FIGURE=VALUE" texts to meet.
    minimize : sequence of str, optional
        Figures to minimize.
    maximize : sequence of str, optional
        Figures to maximize.
    constraint : sequence of str, optional
        "FIGURE<=VALUE" or "FIGURE>=VALUE" texts to keep.
    seed : int, optional
        Seeds every evolution, >= 0 (default 0).
    population : int, optional
        The differential evolution's population per freed NAME, >= 4 (default
        ``POPULATION``).
    generations : int, optional
        Its generations, >= 1 (default ``GENERATIONS``).
    executor : Executor, optional
        Reads the batches on a cluster (e.g. ``phact.cluster_executor("local:2")``); default
        this process.

    Returns
    -------
    Optimization
        The best design's values and figures (SI), and with two figures the front.

    Raises
    ------
    ParameterError
        For a text that does not parse, an unknown NAME or figure, or a seed, population or
        generations out of range.
    """
    source = source if isinstance(source, Source) else read_source(source)
    problem = problem_of(source, free, target, minimize, maximize, constraint)
    for option, value, low in (("--seed", seed, 0), ("--population", population, 4),
                               ("--generations", generations, 1)):
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            raise ParameterError(option, value, f"must be a whole number >= {low}")
    objectives = [g for g in problem.goals if g.kind != "target"]
    if len(objectives) == 2:
        return _front(source, problem, seed, population, generations, executor)
    search = Search(problem, executor)
    result = evolve(search, seed=seed, population=population, generations=generations)
    best = polish(search, result.x)
    (found,) = search.read(best[None])
    targets = all(g.kind == "target" for g in problem.goals)
    method = " and ".join((["least squares"] if targets else [])
                          + (["SLSQP"] if problem.bounds or not targets else []))
    polished = "improved it" if not np.array_equal(best, np.clip(result.x, 0.0, 1.0)) else (
        "kept its best")
    message = (f"differential evolution, {result.nit} generations "
               f"({str(result.message).rstrip('.').lower()}); the {method} polish {polished}")
    return Optimization(source, problem, found, apply_values(problem.design, found.values),
                        search.count, seed, message)


def _sense(goal: Goal) -> float:
    return 1.0 if goal.kind == "minimize" else -1.0


def _front(source: Source, problem: Problem, seed: int, population: int, generations: int,
           executor: object | None) -> Optimization:
    """Two figures: each one's optimum, then Chebyshev scalarizations between them."""
    first, second = problem.goals
    names = (resolve(first.figure), resolve(second.figure))
    senses = (_sense(first), _sense(second))
    search = Search(problem, executor)

    def signed(figures: dict[str, float]) -> tuple[float, float]:
        a, b = (figures[n] * s for n, s in zip(names, senses, strict=True))
        return a, b

    ends = []
    for index in (0, 1):
        search.objective = (lambda f, i=index: _finite(signed(f)[i]))
        result = evolve(search, seed=seed + index, population=population,
                        generations=generations)
        ends.append(search.read(polish(search, result.x)[None])[0])
    ideal = np.array([signed(ends[0].figures)[0], signed(ends[1].figures)[1]])
    nadir = np.array([signed(ends[1].figures)[0], signed(ends[0].figures)[1]])
    span = np.where(np.abs(nadir - ideal) > 0.0, np.abs(nadir - ideal), 1.0)
    def chebyshev(figures: dict[str, float], w: np.ndarray) -> float:
        gap = (np.array(signed(figures)) - ideal) / span
        if not np.all(np.isfinite(gap)):
            return UNREACHABLE
        return float(np.max(w * gap) + 1e-3 * np.sum(w * gap))

    for k, weight in enumerate(np.linspace(0.0, 1.0, FRONT_POINTS + 2)[1:-1]):
        weights = np.array([weight, 1.0 - weight])
        search.objective = (lambda f, w=weights: chebyshev(f, w))
        evolve(search, seed=seed + 2 + k, population=population, generations=generations)
    explored = [e for e in search.seen.values() if e.feasible]
    front = _non_dominated(explored, signed)
    front.sort(key=lambda e: e.figures[names[0]])
    # The design written: the front's point of equal weights, the balanced compromise.
    balanced = np.array([0.5, 0.5])
    chosen = min(front, key=lambda e: chebyshev(e.figures, balanced)) if front else ends[0]
    return Optimization(source, problem, chosen, apply_values(problem.design, chosen.values),
                        search.count, seed, f"Pareto front of {len(front)} designs",
                        front, explored)


def _finite(value: float) -> float:
    return value if math.isfinite(value) else UNREACHABLE


def _non_dominated(points: list[Evaluation],
                   signed: Callable[[dict[str, float]], tuple[float, float]]
                   ) -> list[Evaluation]:
    """The points no other beats on both signed figures (smaller is better), one of each
    tie: sorted by the first, each kept whose second is below every earlier one's."""
    if not points:
        return []
    scored = np.array([signed(p.figures) for p in points])
    order = np.lexsort((scored[:, 1], scored[:, 0]))
    front, lowest = [], math.inf
    for index in order:
        if scored[index, 1] < lowest:
            lowest = scored[index, 1]
            front.append(points[index])
    return front
