"""Which values each run of a sweep takes: the product of its grids, times its random draws.

Each ``--vary NAME=SPEC`` is an axis (``grid``, ``values``) or a random variable
(``uniform``, ``normal``). The axes combine as a product, the first given varying slowest.
The random variables are drawn ``n`` times from one ``numpy.random.Generator`` seeded with
``seed``, one variable after the other in the order given (so that adding a variable after
the others leaves their draws as they were), and the same ``n`` draws run at every grid point:
``n`` x (grid points) runs, those of one grid point together. The same seed gives the same
runs, wherever they are computed.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from phact.errors import ParameterError

from .spec import Variation, parse_spec
from .targets import Target, resolve_target

__all__ = ["SweepPlan", "plan_sweep", "vary_items"]

VARY_EXAMPLE = 'supply_pressure="uniform(90 psi, 110 psi)"'


@dataclass(frozen=True)
class SweepPlan:
    """The swept keys, how each varies, the number of random draws and the seed."""

    targets: tuple[Target, ...]
    variations: tuple[Variation, ...]
    draws: int
    """Random draws per grid point (1 when nothing is drawn at random)."""
    seed: int

    @property
    def grid_points(self) -> int:
        """Points of the product of the axes (1 without any), counted, not made."""
        return math.prod(v.size for v in self.variations if not v.random)

    @property
    def runs(self) -> int:
        """Runs of the sweep, counted (a Python int, whatever its size: ``len`` stops at
        2**63)."""
        return self.grid_points * self.draws

    def __len__(self) -> int:
        return self.runs

    def values(self) -> np.ndarray:
        """Every run's values, SI: one row per run, one column per target."""
        axes = [v.points() for v in self.variations if not v.random]
        grid = (
            np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(axes))
            if axes else np.zeros((1, 0))
        )
        rng = np.random.default_rng(self.seed)
        random = [v.draw(rng, self.draws) for v in self.variations if v.random]
        draws = np.stack(random, axis=1) if random else np.zeros((1, 0))
        rows = np.empty((len(self), len(self.targets)))
        rows[:, [i for i, v in enumerate(self.variations) if not v.random]] = np.repeat(
            grid, draws.shape[0], axis=0
        )
        rows[:, [i for i, v in enumerate(self.variations) if v.random]] = np.tile(
            draws, (grid.shape[0], 1)
        )
        return rows


def vary_items(vary: Mapping[str, str] | Sequence[str]) -> list[tuple[str, str]]:
    """(NAME, SPEC) pairs from a mapping or from ``"NAME=SPEC"`` strings, in order."""
    if isinstance(vary, Mapping):
        return [(str(name), spec) for name, spec in vary.items()]
    if isinstance(vary, str):
        vary = [vary]
    items = []
    for text in vary:
        name, equals, spec = str(text).partition("=")
        if not equals or not name.strip() or not spec.strip():
            raise ParameterError("vary", text, f"must be NAME=SPEC, e.g. {VARY_EXAMPLE}")
        items.append((name.strip(), spec.strip()))
    return items


def plan_sweep(
    document: Mapping[str, Any],
    vary: Mapping[str, str] | Sequence[str],
    draws: int | None = None,
    seed: int = 0,
) -> SweepPlan:
    """The plan of a sweep of the scenario ``document``: ``vary`` gives each NAME its SPEC,
    ``draws`` is the number of random draws (required with uniform or normal, refused
    without), ``seed`` seeds them. ParameterError naming the NAME, ``n`` or ``seed``."""
    items = vary_items(vary)
    if not items:
        raise ParameterError("vary", None, f"give at least one NAME=SPEC, e.g. {VARY_EXAMPLE}")
    targets, variations = [], []
    keys: dict[str, str] = {}
    for name, spec in items:
        try:
            target = resolve_target(name, document)
        except ParameterError as exc:
            raise ParameterError(exc.field, spec, exc.allowed) from exc
        claimed = {target.key}
        if target.replaces is not None:
            claimed.add(".".join((*target.path[:-1], target.replaces)))
        for key in sorted(claimed & keys.keys()):
            raise ParameterError(
                f"vary[{name}]", spec, f"sets {key}, as {keys[key]} does: vary it once"
            )
        keys.update(dict.fromkeys(claimed, name))
        targets.append(target)
        variations.append(parse_spec(spec, target.kind, f"vary[{name}]"))
    random = any(v.random for v in variations)
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ParameterError("seed", seed, "must be a whole number >= 0, e.g. 1")
    if random:
        if isinstance(draws, bool) or not isinstance(draws, int) or draws < 1:
            raise ParameterError(
                "n", draws, "give the number of random draws of uniform() and normal(), a "
                "whole number >= 1, e.g. 1000",
            )
    elif draws is not None:
        raise ParameterError(
            "n", draws, "counts random draws, but no NAME varies as uniform() or normal(): a "
            "grid runs each of its points once; leave n out",
        )
    return SweepPlan(tuple(targets), tuple(variations), draws if random else 1, int(seed))
