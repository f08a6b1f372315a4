"""Fixed-step fourth-order Runge-Kutta, compiled with numba, for one system or a batch.

As in the thesis, the step is fixed. A system's stiff linear blocks (a pneumatic line's
waves: ``SystemKernels.linear_part``) are propagated exactly within it, the rest by RK4
(``phact.engine.exponential``), so that they do not set the step. Discrete events (stick/slip,
end stops, input jumps, range checks) are located inside the step from the system's guard
functions and applied by its ``post_step`` kernel, with the modes held constant between
events, so a stuck ram stays exactly stuck. The compiled loops themselves are in
``phact.engine._rk4_kernels``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import cache
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from phact.engine import _rk4_kernels
from phact.engine.exponential import empty_plan, plan_of, stacked_plans
from phact.engine.solver import Kernels, RawTrajectory, Recording, Summary, check_duration
from phact.engine.threads import over_threads
from phact.errors import ParameterError
from phact.kernel_cache import generate_module, kernel_files
from phact.validation import positive

__all__ = ["RK4", "compile_rk4", "precompile", "stepping_loop"]


@cache
def _integrators(kernels: Kernels) -> ModuleType:
    """The generated module of a system's integrators (compiled and cached on disk by numba,
    see ``phact.kernel_cache``)."""
    bindings = [
        "",
        "# ---- bindings of this system (generated) ----",
        f"N_GUARDS = {kernels.n_guards!r}",
        *(
            f"from {kernels.module_name} import {name} as {name}"
            for name in (
                "rhs", "post_step", "write_row", "guards", "track", "trace", "close_summary"
            )
        ),
    ]
    source = Path(_rk4_kernels.__file__).read_text() + "\n".join(bindings) + "\n"
    dependencies = kernel_files(vars(_rk4_kernels).values())
    return generate_module("rk4", source, dependencies)


def compile_rk4(kernels: Kernels) -> tuple[Any, Any, Any]:
    """The compiled single-run and batch integrators of a system's kernels (cached on disk by
    numba through a generated module, see ``phact.kernel_cache``)."""
    module = _integrators(kernels)
    return module.integrate, module.integrate_batch, module.summarize_batch


def stepping_loop(kernels: Kernels) -> Any:
    """The compiled loop that ``integrate`` runs, ``steps``, on buffers its caller gives: for
    code that compiles it into machine code of its own (the native FMU,
    ``phact.fmu.machine_code``), so that it steps exactly as ``phact simulate`` does."""
    return _integrators(kernels).steps


def _rows(rows: int, width: int, count: int | None = None) -> np.ndarray:
    """Room for ``rows`` recorded rows of ``width`` channels (``count`` runs of them), the time
    column NaN until a row is written: only that column need be filled."""
    shape = (rows, width) if count is None else (count, rows, width)
    out = np.empty(shape)
    out[..., 0] = np.nan
    return out


def _written(out: np.ndarray) -> np.ndarray:
    """The rows the integrator wrote, in order from the first (a view): those before the
    first whose time is still NaN."""
    unwritten = np.flatnonzero(np.isnan(out[:, 0]))
    return out[: unwritten[0]] if unwritten.size else out


def precompile(kernels: Kernels, y0: np.ndarray, mode0: np.ndarray, p: np.ndarray,
               summaries: bool = True) -> None:
    """Compile (or load from the disk cache) the single-run and batch integrators of
    ``kernels`` now, with one step of the system ``y0``/``mode0``/``p``: worker processes
    started afterwards load them instead of compiling them again. ``summaries=False`` leaves
    out the summary batch (``summarize_batch``), for work that never summarizes (the
    thesis's reproductions): it is compiled on first use instead, and a first run from an
    empty cache is spared its compilation (about a tenth of the integrators')."""
    solver, recording = RK4(step=1e-6), Recording(interval=1e-6)
    solver.integrate(kernels, y0, mode0, p, 1e-6, recording)
    solver.integrate_batch(kernels, y0[None, :], mode0[None, :], p[None, :], 1e-6, recording)
    if summaries:
        solver.summarize_batch(kernels, y0[None, :], mode0[None, :], p[None, :], 1e-6,
                               Summary())


@dataclass(frozen=True)
class RK4:
    """Fixed-step RK4 solver with a ``step`` (s).

    Attributes
    ----------
    step : float or None
        The step, s, > 0. None (default) lets the simulation choose one from the system's
        fastest time scale (``phact.model.timescales.default_step``), shortened so that it
        divides the record interval (or the duration): samples fall on steps and a run ends
        exactly at its duration.
    exponential : bool or None
        How a system's linear blocks (a line's waves) are stepped: None (default), by the
        exponential step where RK4 would not integrate them well enough at this step
        (``phact.engine.exponential.rk4_suffices``), else by RK4 itself; True, always by the
        exponential step; False, always by RK4 (as before there was one).
    """

    step: float | None = None
    exponential: bool | None = None

    def __post_init__(self) -> None:
        if self.step is not None:
            positive("step", self.step, 'must be a positive time step, e.g. "20 us"')
        if not (self.exponential is None or isinstance(self.exponential, bool)):
            raise ParameterError("exponential", self.exponential,
                                 "must be None (where RK4 would not do), True or False")

    def _plan(self, kernels: Kernels, p: np.ndarray, step: float) -> np.ndarray:
        """The linear plan of one run at ``step`` s, as ``exponential`` says."""
        if self.exponential is False:
            return empty_plan()
        return plan_of(kernels.linear_part(p), step, forced=self.exponential is True)

    def _plans(self, kernels: Kernels, ps: np.ndarray) -> np.ndarray:
        """The linear plans of a batch's rows at this step, stacked."""
        if self.exponential is False:
            return np.zeros((ps.shape[0], empty_plan().size))
        # Called after plan(), which refuses a solver whose step is still None.
        return stacked_plans(kernels.linear_parts(ps), self.step,  # type: ignore[arg-type]
                             forced=self.exponential is True)

    def for_run(self, default_step: float, duration: float, recording: Recording) -> RK4:
        """This solver with its step filled in (``default_step`` s if it has none)."""
        if self.step is not None:
            return self
        check_duration(duration)
        # A run shorter than the default step is one step of its own length.
        step = min(default_step, duration)
        # The step divides the record interval (or the duration), so that samples fall on
        # steps at the interval asked for: a shorter interval shortens the step to it.
        span = recording.interval or duration
        step = span / math.ceil(span / step - 1e-9)
        return replace(self, step=step)

    def plan(self, duration: float, recording: Recording) -> tuple[int, int, int]:
        """(steps, record every how many steps, recorded rows) for ``duration`` seconds."""
        check_duration(duration)
        if self.step is None:
            raise ParameterError("step", None, "must be set (Simulation.run chooses a default)")
        if self.step > duration:
            raise ParameterError(
                "step", self.step, f"must not exceed the duration ({duration} s)"
            )
        n_steps = round(duration / self.step)
        record_every = max(1, round(recording.spacing(duration) / self.step))
        # The first row, one every record_every steps, and the last step's (a run that
        # stops early, or one whose record interval does not divide it, ends on a row).
        rows = n_steps // record_every + 1 + 1
        return n_steps, record_every, rows

    def integrate(
        self, kernels: Kernels, y0: np.ndarray, mode0: np.ndarray, p: np.ndarray,
        duration: float, recording: Recording, scale: np.ndarray | None = None,
    ) -> RawTrajectory:
        """Integrate one system from ``y0`` for ``duration`` s (``scale`` is unused: a
        fixed-step method has no tolerances)."""
        integrate, _, _ = compile_rk4(kernels)
        n_steps, record_every, rows = self.plan(duration, recording)
        out = _rows(rows, kernels.n_outputs(p))
        p = np.ascontiguousarray(p, dtype=float)
        y, mode, done = integrate(
            np.ascontiguousarray(y0, dtype=float),
            np.ascontiguousarray(mode0, dtype=float),
            p,
            self._plan(kernels, p, self.step),  # type: ignore[arg-type]  # plan() refused None
            0.0,
            self.step,
            n_steps,
            record_every,
            out,
        )
        return RawTrajectory(_written(out), y, mode, int(done), n_steps)

    def resume(
        self, kernels: Kernels, y: np.ndarray, mode: np.ndarray, p: np.ndarray, t0: float,
        n_steps: int, step: float | None = None,
    ) -> RawTrajectory:
        """Continue one system from time ``t0`` (s), state ``y`` and modes ``mode`` by
        ``n_steps`` steps of ``step`` s (default: this solver's step), the way ``integrate``
        steps: a run cut into pieces at step boundaries gives the run's trajectory. Its
        ``outputs`` are the rows at ``t0`` and at the end (where a failed run stopped); zero
        steps give the outputs at ``t0``. What a co-simulation slave steps with
        (``phact.fmu``)."""
        dt = self.step if step is None else step
        positive("step", dt, "must be a positive time step, e.g. \"20 us\"")
        integrate, _, _ = compile_rk4(kernels)
        count = int(n_steps)
        out = np.full((2, kernels.n_outputs(p)), np.nan)
        p = np.ascontiguousarray(p, dtype=float)
        y_end, mode_end, done = integrate(
            np.ascontiguousarray(y, dtype=float),
            np.ascontiguousarray(mode, dtype=float),
            p,
            # positive() above refused a None step (a solver not yet ready for a run).
            self._plan(kernels, p, dt),  # type: ignore[arg-type]
            float(t0),
            float(dt),  # type: ignore[arg-type]
            count,
            max(count, 1),
            out,
        )
        return RawTrajectory(out[~np.isnan(out[:, 0])], y_end, mode_end, int(done), count)

    def integrate_batch(
        self, kernels: Kernels, y0s: np.ndarray, mode0s: np.ndarray, ps: np.ndarray,
        duration: float, recording: Recording, scales: Sequence[np.ndarray | None] | None = None,
    ) -> list[RawTrajectory]:
        """Integrate many parameter sets in parallel over the free cores (rows of the arrays,
        ``phact.engine.threads``)."""
        _, integrate_batch, _ = compile_rk4(kernels)
        n_steps, record_every, rows = self.plan(duration, recording)
        count = y0s.shape[0]
        width = max(kernels.n_outputs(p) for p in ps)
        outs = _rows(rows, width, count)
        finals = np.empty((count, y0s.shape[1]))
        modes = np.empty((count, mode0s.shape[1]))
        done = np.zeros(count, dtype=np.int64)
        y0s = np.ascontiguousarray(y0s, dtype=float)
        mode0s = np.ascontiguousarray(mode0s, dtype=float)
        ps = np.ascontiguousarray(ps, dtype=float)
        plans = self._plans(kernels, ps)
        over_threads(
            lambda start, stop: integrate_batch(
                y0s, mode0s, ps, plans, 0.0, self.step, n_steps, record_every, outs, finals,
                modes, done, start, stop,
            ),
            count,
        )
        # Each member's rows are written from the first on: those before the NaNs (views).
        return [
            RawTrajectory(
                _written(outs[b])[:, : kernels.n_outputs(ps[b])],
                finals[b][: kernels.n_states(ps[b])],
                modes[b],
                int(done[b]),
                n_steps,
            )
            for b in range(count)
        ]

    def summarize_batch(
        self, kernels: Kernels, y0s: np.ndarray, mode0s: np.ndarray, ps: np.ndarray,
        duration: float, summary: Summary, scales: Sequence[np.ndarray | None] | None = None,
    ) -> np.ndarray:
        """Every row's summary, in parallel over the free cores: (rows,
        ``kernels.n_summary``)."""
        _, _, summarize_batch = compile_rk4(kernels)
        n_steps, record_every, rows = self.plan(duration, summary.as_recording())
        count = y0s.shape[0]
        summaries = np.full((count, kernels.n_summary), np.nan)
        y0s = np.ascontiguousarray(y0s, dtype=float)
        mode0s = np.ascontiguousarray(mode0s, dtype=float)
        ps = np.ascontiguousarray(ps, dtype=float)
        plans = self._plans(kernels, ps)
        samples = np.empty((count, rows))
        over_threads(
            lambda start, stop: summarize_batch(
                y0s, mode0s, ps, plans, 0.0, self.step, n_steps, record_every, samples,
                summary.settling_band, summaries, start, stop,
            ),
            count,
        )
        return summaries
