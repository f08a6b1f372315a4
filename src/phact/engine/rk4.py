"""Fixed-step fourth-order Runge-Kutta, compiled with numba, for one system or a batch.

As in the thesis, the step is fixed. Discrete events (stick/slip, end stops, range checks)
are applied by the system's ``post_step`` kernel after every step, with the modes held
constant within a step, so a stuck ram stays exactly stuck.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

import numpy as np
from numba import njit, prange

from phact.errors import ParameterError

DEFAULT_RECORD_INTERVAL = 1e-4
"""Spacing of recorded samples of the SciPy reference, s."""

DEFAULT_SAMPLES = 2000
"""Recorded samples per run when no record interval is given."""


@dataclass(frozen=True)
class RawTrajectory:
    """What an integrator returns: recorded output rows, final state and how it ended."""

    outputs: np.ndarray
    final_state: np.ndarray
    final_modes: np.ndarray
    steps_done: int
    steps_planned: int
    step: float

    @property
    def failed(self) -> bool:
        """True if a post-step check stopped the run early."""
        return self.steps_done < self.steps_planned


_EVENT_OVERSHOOT = 0.01
"""An event is placed this fraction of the remaining step past its interpolated instant, so
that the state handed to ``post_step`` lies just beyond the switching surface."""


@cache
def compile_rk4(rhs, post_step, outputs, guards, n_states: int, n_outputs: int, n_guards: int):
    """Build the compiled single-run and batch integrators for one system's kernels.

    Events: the system's guard functions are evaluated after every step; if one changes
    sign, the step is redone to the (linearly interpolated) crossing, ``post_step`` switches
    the modes there, and the rest of the step is taken under the new modes. Without this a
    stick or breakaway would only be noticed at the end of a step, an O(dt) timing error.
    """

    @njit(error_model="numpy", cache=False, inline="always")
    def advance(t, y0, y, mode, p, h, k1, k2, k3, k4, stage):
        half = 0.5 * h
        rhs(t, y0, mode, p, k1)
        for j in range(n_states):
            stage[j] = y0[j] + half * k1[j]
        rhs(t + half, stage, mode, p, k2)
        for j in range(n_states):
            stage[j] = y0[j] + half * k2[j]
        rhs(t + half, stage, mode, p, k3)
        for j in range(n_states):
            stage[j] = y0[j] + h * k3[j]
        rhs(t + h, stage, mode, p, k4)
        sixth = h / 6.0
        for j in range(n_states):
            y[j] = y0[j] + sixth * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])

    # The rarely taken event path calls a separate (not inlined) copy, keeping the hot loop
    # small.
    advance_to_event = njit(error_model="numpy", cache=False)(
        getattr(advance, "py_func", advance)
    )

    @njit(error_model="numpy", cache=False)
    def integrate(y0, mode0, p, t0, dt, n_steps, record_every, out):
        y = y0.copy()
        start = y0.copy()
        mode = mode0.copy()
        k1 = np.empty(n_states)
        k2 = np.empty(n_states)
        k3 = np.empty(n_states)
        k4 = np.empty(n_states)
        stage = np.empty(n_states)
        before = np.empty(n_guards)
        after = np.empty(n_guards)
        outputs(t0, y, mode, p, out[0], k1)
        row = 1
        guards(t0, y, mode, p, before)
        for i in range(n_steps):
            t = t0 + i * dt
            for j in range(n_states):
                start[j] = y[j]
            advance(t, start, y, mode, p, dt, k1, k2, k3, k4, stage)
            guards(t + dt, y, mode, p, after)
            fraction = 2.0
            for j in range(n_guards):
                if (before[j] < 0.0) != (after[j] < 0.0):
                    crossing = before[j] / (before[j] - after[j])
                    if crossing < fraction:
                        fraction = crossing
            if fraction < 1.0:
                fraction += _EVENT_OVERSHOOT * (1.0 - fraction)
                h = fraction * dt
                advance_to_event(t, start, y, mode, p, h, k1, k2, k3, k4, stage)
                status = post_step(t + h, y, mode, p)
                if status == 0.0:
                    for j in range(n_states):
                        start[j] = y[j]
                    advance_to_event(t + h, start, y, mode, p, dt - h, k1, k2, k3, k4, stage)
            status = post_step(t + dt, y, mode, p)
            if status != 0.0:
                if row < out.shape[0]:
                    outputs(t + dt, y, mode, p, out[row], k1)
                return y, mode, i + 1
            guards(t + dt, y, mode, p, before)
            if (i + 1) % record_every == 0 and row < out.shape[0]:
                outputs(t + dt, y, mode, p, out[row], k1)
                row += 1
        return y, mode, n_steps

    @njit(parallel=True, cache=False)
    def integrate_batch(y0s, mode0s, ps, t0, dt, n_steps, record_every, outs, finals, modes, done):
        for b in prange(y0s.shape[0]):
            y, mode, steps = integrate(
                y0s[b], mode0s[b], ps[b], t0, dt, n_steps, record_every, outs[b]
            )
            finals[b] = y
            modes[b] = mode
            done[b] = steps

    return integrate, integrate_batch


@dataclass(frozen=True)
class RK4:
    """Fixed-step RK4 solver: ``step`` (s) and the spacing of recorded samples (s).

    ``step=None`` lets the simulation choose one from the system's fastest time scale
    (``phact.model.timescales.default_step``), shortened so that it divides
    ``record_interval``; ``record_interval=None`` records about ``DEFAULT_SAMPLES`` samples
    per run. Samples are taken every whole number of steps nearest the interval.
    """

    step: float | None = None
    record_interval: float | None = None

    def __post_init__(self) -> None:
        if self.step is not None and (not math.isfinite(self.step) or self.step <= 0.0):
            raise ParameterError("step", self.step, "must be a positive time step, e.g. \"20 us\"")
        if self.record_interval is not None and (
            not math.isfinite(self.record_interval) or self.record_interval <= 0.0
        ):
            raise ParameterError(
                "record_interval", self.record_interval, "must be a positive time, e.g. \"0.1 ms\""
            )

    def plan(self, duration: float) -> tuple[int, int, int]:
        """(steps, record every how many steps, recorded rows) for ``duration`` seconds."""
        if not math.isfinite(duration) or duration <= 0.0:
            raise ParameterError("duration", duration, "must be a positive time, e.g. \"0.3 s\"")
        if self.step is None:
            raise ParameterError("step", None, "must be set (Simulation.run chooses a default)")
        if self.step > duration:
            raise ParameterError(
                "step", self.step, f"must not exceed the duration ({duration} s)"
            )
        n_steps = round(duration / self.step)
        interval = self.record_interval or duration / DEFAULT_SAMPLES
        record_every = max(1, round(interval / self.step))
        rows = n_steps // record_every + 1 + 1
        return n_steps, record_every, rows

    def integrate(self, kernels, y0, mode0, p, duration: float, scale=None) -> RawTrajectory:
        """Integrate one system from ``y0`` for ``duration`` s (``scale`` is unused: a
        fixed-step method has no tolerances)."""
        integrate, _ = compile_rk4(
            kernels.rhs, kernels.post_step, kernels.outputs, kernels.guards,
            kernels.n_states, kernels.n_outputs, kernels.n_guards,
        )
        n_steps, record_every, rows = self.plan(duration)
        out = np.full((rows, kernels.n_outputs), np.nan)
        y, mode, done = integrate(
            np.ascontiguousarray(y0, dtype=float),
            np.ascontiguousarray(mode0, dtype=float),
            np.ascontiguousarray(p, dtype=float),
            0.0,
            self.step,
            n_steps,
            record_every,
            out,
        )
        recorded = out[~np.isnan(out[:, 0])]
        return RawTrajectory(recorded, y, mode, int(done), n_steps, self.step)

    def integrate_batch(self, kernels, y0s, mode0s, ps, duration: float) -> list[RawTrajectory]:
        """Integrate many parameter sets of one system in parallel over the cores."""
        _, integrate_batch = compile_rk4(
            kernels.rhs, kernels.post_step, kernels.outputs, kernels.guards,
            kernels.n_states, kernels.n_outputs, kernels.n_guards,
        )
        n_steps, record_every, rows = self.plan(duration)
        count = y0s.shape[0]
        outs = np.full((count, rows, kernels.n_outputs), np.nan)
        finals = np.empty((count, kernels.n_states))
        modes = np.empty((count, mode0s.shape[1]))
        done = np.zeros(count, dtype=np.int64)
        integrate_batch(
            np.ascontiguousarray(y0s, dtype=float),
            np.ascontiguousarray(mode0s, dtype=float),
            np.ascontiguousarray(ps, dtype=float),
            0.0,
            self.step,
            n_steps,
            record_every,
            outs,
            finals,
            modes,
            done,
        )
        return [
            RawTrajectory(
                outs[b][~np.isnan(outs[b][:, 0])], finals[b], modes[b], int(done[b]), n_steps,
                self.step,
            )
            for b in range(count)
        ]
