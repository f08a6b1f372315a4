"""A tabulated signal: samples (t_i, u_i) joined by straight lines, held at the ends.

What a measured drive is: a current or a command recorded at sample times, replayed into a
simulation (``phact identify`` drives the model with the record's own command column). The
value between two samples is interpolated linearly; before the first sample it is the first
value, after the last the last. The signal is continuous, so it has no jumps to place a step
boundary on (its slopes change at the samples, which a step of RK4 crosses with a local error
of second order in the step).

Its parameter block has no fixed length: ``[n, t_0 ... t_{n-1}, u_0 ... u_{n-1}]``, read by the
kernel from the parameter array itself (``ARRAY_PARAMETERS``) instead of a fixed tuple.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from phact.errors import ParameterError
from phact.signals.base import Signal
from phact.validation import first_not_increasing

__all__ = ["MIN_SAMPLES", "Tabulated"]

MIN_SAMPLES = 2
"""Fewest samples a table may have: two make a straight line."""


@njit(error_model="numpy", cache=True, inline="always")
def tabulated_value(t: float, p, at: int) -> float:
    """The table's value at ``t``: linear between samples, held beyond the ends."""
    n = int(p[at])
    times = at + 1
    values = at + 1 + n
    if t <= p[times]:
        return p[values]
    if t >= p[times + n - 1]:
        return p[values + n - 1]
    # Bisection: the sample interval [lo, hi] holding t, in log2(n) steps.
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        middle = (lo + hi) // 2
        if p[times + middle] <= t:
            lo = middle
        else:
            hi = middle
    t0 = p[times + lo]
    u0 = p[values + lo]
    return u0 + (p[values + hi] - u0) * (t - t0) / (p[times + hi] - t0)


@njit(error_model="numpy", cache=True, inline="always")
def no_jumps(t: float, p, at: int) -> float:
    """Never changes sign: a table joined by straight lines has no jump to step onto."""
    return 1.0


@dataclass(frozen=True)
class Tabulated(Signal):
    """Samples ``values`` at ``times`` (s, increasing), joined linearly and held at the ends:
    a recorded drive, built from data (``Tabulated(times, values)`` in Python, or by ``phact
    identify`` from a CSV's drive column), not in scenario files, which cannot list samples.

    Attributes
    ----------
    times : tuple of float
        The sample times, s, increasing.
    values : tuple of float
        The value at each, in the unit of what the signal drives.
    """

    times: tuple[float, ...] = ()
    values: tuple[float, ...] = ()

    KIND = "tabulated"
    PACKED = ("times", "values")
    ARRAY_PARAMETERS: ClassVar[bool] = True
    value = tabulated_value
    switch = no_jumps

    def __post_init__(self) -> None:
        times = np.asarray(self.times, dtype=float).reshape(-1)
        values = np.asarray(self.values, dtype=float).reshape(-1)
        if times.size < MIN_SAMPLES:
            raise ParameterError(
                "times", times.size,
                f"a tabulated signal needs at least {MIN_SAMPLES} samples (times and values, "
                "built from data: Tabulated(times, values) in Python, or phact identify from "
                "a CSV); a scenario file gives a step, pulse or sine instead",
            )
        if values.shape != times.shape:
            raise ParameterError(
                "values", values.size, f"must hold one value per time ({times.size})"
            )
        for name, array in (("times", times), ("values", values)):
            bad = np.flatnonzero(~np.isfinite(array))
            if bad.size:
                raise ParameterError(f"{name}[{bad[0]}]", float(array[bad[0]]),
                                     "must be a finite number")
        if times[0] < 0.0:
            raise ParameterError("times[0]", float(times[0]), "must not be negative, s")
        index = first_not_increasing(times)
        if index is not None:
            raise ParameterError(
                f"times[{index}]", float(times[index]),
                f"must be later than times[{index - 1}] = {times[index - 1]:.9g} s "
                "(sample times increase strictly)",
            )
        object.__setattr__(self, "times", tuple(times.tolist()))
        object.__setattr__(self, "values", tuple(values.tolist()))

    def parameters(self) -> np.ndarray:
        """``[n, times..., values...]``, SI: the block its kernel reads from the array."""
        return np.concatenate([[float(len(self.times))], self.times, self.values])

    def __call__(self, t: float) -> float:
        return float(np.interp(t, self.times, self.values))
