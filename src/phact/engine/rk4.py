"""Fixed-step fourth-order Runge-Kutta, compiled with numba, for one system or a batch.

As in the thesis, the step is fixed. Discrete events (stick/slip, end stops, input jumps,
range checks) are located inside the step from the system's guard functions and applied by
its ``post_step`` kernel, with the modes held constant between events, so a stuck ram stays
exactly stuck. The compiled loops themselves are in ``phact.engine.rk4_kernels``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

import numpy as np

from phact.engine import rk4_kernels
from phact.errors import ParameterError
from phact.kernel_cache import generate_module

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

    @property
    def failed(self) -> bool:
        """True if a post-step check stopped the run early."""
        return self.steps_done < self.steps_planned


@cache
def compile_rk4(kernels) -> tuple:
    """The compiled single-run and batch integrators for one system's kernels (cached on
    disk by numba through a generated module, see ``phact.kernel_cache``)."""
    module = generate_module(
        "rk4",
        rk4_kernels,
        {
            "N_STATES": kernels.n_states,
            "N_GUARDS": kernels.n_guards,
            "rhs": ("module", kernels.module_name, "rhs"),
            "post_step": ("module", kernels.module_name, "post_step"),
            "outputs": ("module", kernels.module_name, "outputs"),
            "guards": ("module", kernels.module_name, "guards"),
        },
    )
    return module.integrate, module.integrate_batch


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
        integrate, _ = compile_rk4(kernels)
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
        return RawTrajectory(recorded, y, mode, int(done), n_steps)

    def integrate_batch(self, kernels, y0s, mode0s, ps, duration: float) -> list[RawTrajectory]:
        """Integrate many parameter sets of one system in parallel over the cores."""
        _, integrate_batch = compile_rk4(kernels)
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
                outs[b][~np.isnan(outs[b][:, 0])], finals[b], modes[b], int(done[b]), n_steps
            )
            for b in range(count)
        ]
