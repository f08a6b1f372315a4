"""Features of a time response: steady value, response time, time to rest, limit cycles."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from phact.errors import ParameterError


def _window(time: np.ndarray, start: float, end: float | None) -> np.ndarray:
    end = time[-1] if end is None else end
    mask = (time >= start) & (time <= end)
    if not mask.any():
        raise ParameterError("window", (start, end), "contains no samples of the response")
    return mask


def steady_value(time: np.ndarray, signal: np.ndarray, last: float = 0.05) -> float:
    """Mean of ``signal`` over the final ``last`` seconds."""
    return float(np.mean(signal[_window(time, time[-1] - last, None)]))


def crossing_time(time: np.ndarray, signal: np.ndarray, level: float, rising: bool) -> float:
    """First time (s) at which ``signal`` reaches ``level`` going up (``rising``) or down,
    linearly interpolated between the samples either side (so that it does not depend on
    the record's spacing to first order); NaN if it never does."""
    direction = 1.0 if rising else -1.0
    crossed = (np.asarray(signal) - level) * direction >= 0.0
    if not crossed.any():
        return float("nan")
    index = int(np.argmax(crossed))
    if index == 0:
        return float(time[0])
    before, after = signal[index - 1], signal[index]
    share = (level - before) / (after - before)
    return float(time[index - 1] + share * (time[index] - time[index - 1]))


def response_time(
    time: np.ndarray, signal: np.ndarray, fraction: float = 0.9, start: float = 0.0
) -> float:
    """First time after ``start`` (s, measured from ``start``) at which ``signal`` has covered
    ``fraction`` of its change from its value at ``start`` to its steady value
    (interpolated between samples)."""
    mask = _window(time, start, None)
    t, y = time[mask], signal[mask]
    initial, final = y[0], steady_value(time, signal)
    target = initial + fraction * (final - initial)
    return crossing_time(t, y, target, rising=final >= initial) - start


def time_to_rest(time: np.ndarray, velocity: np.ndarray, after: float) -> float:
    """Time from ``after`` (s) until the ram comes to rest for good (velocity exactly zero to
    the end of the record); NaN if it is still moving at the end."""
    mask = _window(time, after, None)
    t, v = time[mask], velocity[mask]
    moving = np.nonzero(v != 0.0)[0]
    if moving.size == 0:
        return 0.0
    last = moving[-1]
    if last == v.size - 1:
        return float("nan")
    return float(t[last + 1] - after)


def deceleration_time(time: np.ndarray, velocity: np.ndarray, after: float) -> float:
    """Time from ``after`` (s) until the velocity first reaches or crosses zero; NaN if never.

    The deceleration of Section 3.3.5.3: how long the ram takes to stop after the drive ends.
    """
    mask = _window(time, after, None)
    t, v = time[mask], velocity[mask]
    moving_sign = np.sign(v[0])
    if moving_sign == 0.0:
        return 0.0
    return crossing_time(t, v, 0.0, rising=moving_sign < 0.0) - after


@dataclass(frozen=True)
class LimitCycle:
    """A sustained oscillation: peak-to-peak amplitude (signal units), period (s), count."""

    amplitude: float
    period: float
    cycles: int

    @property
    def exists(self) -> bool:
        """True if at least two full cycles were seen."""
        return self.cycles >= 2


def limit_cycle(time: np.ndarray, signal: np.ndarray, after: float) -> LimitCycle:
    """Characterise the oscillation of ``signal`` about its mean after ``after`` seconds."""
    mask = _window(time, after, None)
    t, y = time[mask], signal[mask]
    centred = y - np.mean(y)
    rising = np.nonzero((centred[:-1] < 0.0) & (centred[1:] >= 0.0))[0]
    if rising.size < 3:
        return LimitCycle(float(np.ptp(y)), float("nan"), max(rising.size - 1, 0))
    period = float(np.mean(np.diff(t[rising])))
    span = (t >= t[rising[0]]) & (t <= t[rising[-1]])
    return LimitCycle(float(np.ptp(y[span])), period, int(rising.size - 1))


def peak(signal: np.ndarray) -> float:
    """Largest absolute value of ``signal``, with its sign."""
    return float(signal[np.argmax(np.abs(signal))])
