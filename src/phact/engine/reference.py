"""SciPy adaptive integration of the same kernels, with event location: the accuracy reference.

Between discrete events the system is smooth, so it is integrated with ``solve_ivp`` at tight
tolerances; each sign change of a guard function (a ram coming to rest or breaking free,
reaching an end stop, a pressure reaching zero) ends the segment at the located instant,
the state is advanced a few nanoseconds past it, and the same ``post_step`` kernel that the
RK4 engine uses decides the new modes.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy.integrate import solve_ivp

from phact.engine.limits import current_limits
from phact.engine.solver import Kernels, RawTrajectory, Recording, Summary, check_duration
from phact.errors import ParameterError, PhactError, WorkLimitError
from phact.validation import within

__all__ = ["ScipyReference"]

_MAX_EVENTS = 200_000
_RHS_PER_STEP = 4
"""Right-hand sides per RK4 step: the adaptive solver's budget is the step limit's cost."""
_METHODS = ("LSODA", "RK45", "DOP853", "Radau", "BDF", "RK23")


@dataclass(frozen=True)
class ScipyReference:
    """``solve_ivp`` with ``method`` at relative tolerance ``rtol``.

    The absolute tolerance of each state is ``rtol`` times its scale (given by the system).
    Samples are interpolated at the recording's instants from the dense output.

    Attributes
    ----------
    method : str
        A ``solve_ivp`` method: "LSODA" (default), "RK45", "DOP853", "Radau", "BDF" or "RK23".
    rtol : float
        The relative tolerance, in (0, 0.01) (default 1e-9).
    event_nudge : float
        How far past each located event (a guard's sign change) the state is advanced, s
        (default 1e-8).
    max_evaluations : int or None
        A run stops with WorkLimitError after this many right-hand sides; None (default):
        four per step of the step limit in force, what RK4 makes at that limit (see
        ``phact.engine.limits``).
    """

    method: str = "LSODA"
    rtol: float = 1e-9
    event_nudge: float = 1e-8
    max_evaluations: int | None = None

    def __post_init__(self) -> None:
        if self.method not in _METHODS:
            raise ParameterError("method", self.method, f"must be a solve_ivp method: {_METHODS}")
        within("rtol", self.rtol, 0.0, 1e-2, "must lie in (0, 0.01)", include_low=False,
               include_high=False)

    def for_run(self, default_step: float, duration: float, recording: Recording
                ) -> ScipyReference:
        """Itself, with the evaluation limit in force filled in (it travels to workers)."""
        if self.max_evaluations is not None:
            return self
        return replace(self, max_evaluations=_RHS_PER_STEP * current_limits().max_steps)

    def integrate_batch(
        self, kernels: Kernels, y0s: np.ndarray, mode0s: np.ndarray, ps: np.ndarray,
        duration: float, recording: Recording, scales: Sequence[np.ndarray | None] | None = None,
    ) -> list[RawTrajectory]:
        """Each row in turn (SciPy has no compiled batch)."""
        scales = [None] * len(y0s) if scales is None else scales
        return [
            self.integrate(kernels, y0, mode0, p, duration, recording, scale)
            for y0, mode0, p, scale in zip(y0s, mode0s, ps, scales, strict=True)
        ]

    def summarize_batch(
        self, kernels: Kernels, y0s: np.ndarray, mode0s: np.ndarray, ps: np.ndarray,
        duration: float, summary: Summary, scales: Sequence[np.ndarray | None] | None = None,
    ) -> np.ndarray:
        """Each row's summary from its recorded samples (extrema over the samples)."""
        recording = summary.as_recording()
        raws = self.integrate_batch(kernels, y0s, mode0s, ps, duration, recording, scales)
        return np.stack([
            kernels.summarize_rows(raw.outputs, raw.final_modes, summary.settling_band)
            for raw in raws
        ])

    def integrate(
        self, kernels: Kernels, y0: np.ndarray, mode0: np.ndarray, p: np.ndarray,
        duration: float, recording: Recording, scale: np.ndarray | None = None,
    ) -> RawTrajectory:
        """Integrate one system from ``y0`` for ``duration`` s."""
        check_duration(duration)
        p = np.ascontiguousarray(p, dtype=float)
        n_states = kernels.n_states(p)
        y = np.array(y0, dtype=float)[:n_states]
        mode = np.array(mode0, dtype=float)
        scale = np.ones_like(y) if scale is None else np.asarray(scale, dtype=float)[:n_states]
        atol = self.rtol * scale
        spacing = recording.spacing(duration)
        record_times = np.arange(0.0, duration + 0.5 * spacing, spacing)
        rows = np.full((record_times.size + 1, kernels.n_outputs(p)), np.nan)
        next_row = 0
        t = 0.0
        status = kernels.post_step(t, y, mode, p)
        dy = np.empty_like(y)
        guard_values = np.empty(kernels.n_guards)

        budget = self.max_evaluations or _RHS_PER_STEP * current_limits().max_steps
        evaluations = [0]

        def fun(time: float, state: np.ndarray) -> np.ndarray:
            evaluations[0] += 1
            if evaluations[0] > budget:
                raise WorkLimitError(
                    f"SciPy {self.method} made {budget:.3g} right-hand-side evaluations by "
                    f"t = {time:.6g} s of {duration:.6g} s, the work limit of one run. Shorten "
                    "the duration, loosen rtol, or raise the limit (--max-steps, or "
                    "PHACT_MAX_STEPS) if you mean it."
                )
            kernels.rhs(time, state, mode, p, dy)
            return dy.copy()

        def guard(index: int) -> Callable[[float, np.ndarray], float]:
            def event(time: float, state: np.ndarray) -> float:
                kernels.guards(time, state, mode, p, guard_values)
                return guard_values[index]

            # solve_ivp reads an event's attribute ``terminal`` (its documented protocol).
            event.terminal = True  # type: ignore[attr-defined]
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
