"""SciPy adaptive integration of the same kernels, with event location: the accuracy reference.

Between discrete events the system is smooth, so it is integrated with ``solve_ivp`` at tight
tolerances; each sign change of a guard function (a ram coming to rest or breaking free,
reaching an end stop, a pressure reaching zero) ends the segment at the located instant,
the state is advanced a few nanoseconds past it, and the same ``post_step`` kernel that the
RK4 engine uses decides the new modes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from phact.engine.rk4 import DEFAULT_RECORD_INTERVAL, RawTrajectory
from phact.errors import ParameterError, PhactError

_MAX_EVENTS = 200_000


@dataclass(frozen=True)
class ScipyReference:
    """``solve_ivp`` with ``method`` at relative tolerance ``rtol``.

    The absolute tolerance of each state is ``rtol`` times its scale (given by the system).
    """

    method: str = "LSODA"
    rtol: float = 1e-9
    record_interval: float = DEFAULT_RECORD_INTERVAL
    event_nudge: float = 1e-8

    def __post_init__(self) -> None:
        if self.method not in ("LSODA", "RK45", "DOP853", "Radau", "BDF", "RK23"):
            raise ParameterError("method", self.method, "must be a solve_ivp method name")
        if not (0.0 < self.rtol < 1e-2):
            raise ParameterError("rtol", self.rtol, "must lie in (0, 0.01)")

    def integrate(self, kernels, y0, mode0, p, duration: float, scale=None) -> RawTrajectory:
        """Integrate one system from ``y0`` for ``duration`` s."""
        if not math.isfinite(duration) or duration <= 0.0:
            raise ParameterError("duration", duration, "must be a positive time")
        y = np.array(y0, dtype=float)
        mode = np.array(mode0, dtype=float)
        p = np.ascontiguousarray(p, dtype=float)
        scale = np.ones_like(y) if scale is None else np.asarray(scale, dtype=float)
        atol = self.rtol * scale
        record_times = np.arange(0.0, duration + 0.5 * self.record_interval, self.record_interval)
        rows = np.full((record_times.size + 1, kernels.n_outputs), np.nan)
        next_row = 0
        t = 0.0
        status = kernels.post_step(t, y, mode, p)
        dy = np.empty_like(y)
        guard_values = np.empty(kernels.n_guards)

        def fun(time, state):
            kernels.rhs(time, state, mode, p, dy)
            return dy.copy()

        def guard(index):
            def event(time, state):
                kernels.guards(time, state, mode, p, guard_values)
                return guard_values[index]

            event.terminal = True
            return event

        events = [guard(i) for i in range(kernels.n_guards)]
        for _ in range(_MAX_EVENTS):
            if status != 0.0 or t >= duration:
                break
            solution = solve_ivp(
                fun, (t, duration), y, method=self.method, rtol=self.rtol, atol=atol,
                events=events, dense_output=True,
            )
            if solution.status == -1:
                raise PhactError(f"SciPy {self.method} failed at t = {t:.6g} s: {solution.message}")
            end = float(solution.t[-1])
            while next_row < record_times.size and record_times[next_row] <= end:
                when = record_times[next_row]
                kernels.outputs(when, solution.sol(when), mode, p, rows[next_row], dy)
                next_row += 1
            y = np.array(solution.y[:, -1])
            t = end
            if solution.status == 1:
                kernels.rhs(t, y, mode, p, dy)
                y = y + self.event_nudge * dy
                t += self.event_nudge
                status = kernels.post_step(t, y, mode, p)
                # Leave the switching surface under the new modes, so that the next segment
                # does not start exactly on a guard's zero.
                kernels.rhs(t, y, mode, p, dy)
                y = y + self.event_nudge * dy
                t += self.event_nudge
        else:
            raise PhactError(f"more than {_MAX_EVENTS} discrete events before t = {t:.6g} s")
        if status != 0.0:
            kernels.outputs(t, y, mode, p, rows[next_row], dy)
        recorded = rows[~np.isnan(rows[:, 0])]
        planned = record_times.size
        done = planned if status == 0.0 else max(next_row, 1) - 1
        return RawTrajectory(recorded, y, mode, done, planned)
