"""Integrators: a compiled fixed-step RK4 (single and batch) and a SciPy adaptive reference.

The engine knows nothing of actuators: it integrates any system given as compiled kernels
(``phact.system.SystemKernels``) with a state array, a discrete-mode array and a parameter
array. A solver is a value you pass to ``Simulation.run``, not a mode you switch.
"""

from phact.engine.reference import ScipyReference
from phact.engine.rk4 import RK4, RawTrajectory

__all__ = ["RK4", "RawTrajectory", "ScipyReference"]
