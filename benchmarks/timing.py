"""How the benchmarks measure: best-of timing, position error against a reference, machine."""

from __future__ import annotations

import math
import os
import platform
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np


def best_of(function: Callable[[], object], repeats: int) -> tuple[float, object]:
    """Smallest wall time of ``repeats`` calls, s, and the last call's result."""
    best, result = math.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
    return best, result


def max_error_percent(times, positions, ref_times, ref_positions, stroke: float) -> float:
    """max |x - x_ref| over the samples within the reference's span, % of the stroke."""
    times = np.asarray(times)
    inside = times <= ref_times[-1] + 1e-12
    x_ref = np.interp(times[inside], ref_times, ref_positions)
    return float(np.max(np.abs(np.asarray(positions)[inside] - x_ref)) / stroke * 100.0)


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def load_average() -> str:
    try:
        return " ".join(f"{v:.2f}" for v in os.getloadavg())
    except OSError:
        return "n/a"


def core_count() -> int:
    """Cores this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def machine_info() -> dict:
    import control
    import numba
    import scipy

    return {
        "cpu": cpu_model(),
        "cores": core_count(),
        "numba_threads": numba.get_num_threads(),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
        "control": control.__version__,
        "load_average_at_start": load_average(),
    }
