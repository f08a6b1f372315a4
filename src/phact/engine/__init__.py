"""Integrators: a compiled fixed-step RK4 (single and batch) and a SciPy adaptive reference.

The engine knows nothing of actuators: it integrates any system given as compiled kernels
(``phact.system.SystemKernels``) with a state array, a discrete-mode array and a parameter
array. A solver is a value you pass to ``Simulation.run`` (behind the protocol
:class:`~phact.engine.solver.Solver`), and so is what to record (:class:`Recording`).
"""

from phact.engine.executor import Executor, LocalExecutor
from phact.engine.reference import ScipyReference
from phact.engine.rk4 import RK4
from phact.engine.solver import DEFAULT_SAMPLES, RawTrajectory, Recording, Solver, Summary

__all__ = [
    "DEFAULT_SAMPLES",
    "RK4",
    "Executor",
    "LocalExecutor",
    "RawTrajectory",
    "Recording",
    "ScipyReference",
    "Solver",
    "Summary",
]
