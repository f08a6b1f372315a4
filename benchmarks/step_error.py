"""How far the fixed-step RK4 engine is from the tight reference, on every example scenario.

For each scenario in ``examples/`` this runs its first second (or its whole duration, if
shorter) with the SciPy reference (LSODA, rtol = 1e-10, events located by root finding) and
with RK4 at the default step and at 1.5, 2 and 3 times it, on the same record, and prints the
largest position difference as a fraction of the stroke and the largest sensor-force
difference as a fraction of the run's peak sensor force (the reading at t = 0 excluded: a
release carries a force there that the record does not show moving).

    python benchmarks/step_error.py            # every example
    python benchmarks/step_error.py catch      # the examples whose file name contains "catch"

Not a test: it takes a minute or two, and the numbers are for a person to read (they are
quoted in the README's "Numerical choices").
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import phact
from phact.engine import RK4, Recording, ScipyReference

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
FACTORS = (1.0, 1.5, 2.0, 3.0)
"""Steps tried, as multiples of the default step."""

LONGEST = 1.0
"""Longest stretch of a scenario compared, s."""

SAMPLES = 500
"""About this many recorded samples per run."""


def _errors(path: Path) -> tuple[str, float, list[tuple[float, float]]]:
    """(name, default step in s, [(position error / stroke, force error / peak)] per factor)."""
    scenario = phact.load_scenario(path)
    simulation = scenario.simulation
    duration = min(scenario.duration, LONGEST)
    default = simulation.default_step()
    # A record interval that every step tried divides, so samples fall on steps for each.
    base = 6.0 * default
    interval = base * max(1, round(duration / SAMPLES / base))
    recording = Recording(interval=interval)
    reference = simulation.run(duration, ScipyReference(rtol=1e-10), recording)
    stroke = 2.0 * simulation.actuator.half_stroke
    peak_force = max(1.0, float(np.max(np.abs(reference["sensor_force"][1:]))))
    rows = []
    for factor in FACTORS:
        result = simulation.run(duration, RK4(step=default * factor), recording)
        n = min(len(result.time), len(reference.time))
        position = np.max(np.abs(result["position"][:n] - reference["position"][:n]))
        force = np.max(np.abs(result["sensor_force"][1:n] - reference["sensor_force"][1:n]))
        rows.append((float(position) / stroke, float(force) / peak_force))
    return path.stem, default, rows


def main(selection: str = "") -> None:
    header = " | ".join(f"x{factor:g}: position/stroke, force/peak" for factor in FACTORS)
    print(f"{'example':34s} {'step':>9s}  {header}")
    for path in sorted(EXAMPLES.glob("*.toml")):
        if selection not in path.stem:
            continue
        name, default, rows = _errors(path)
        cells = " | ".join(f"{p:9.1e}, {f:8.1e}" for p, f in rows)
        print(f"{name:34s} {default * 1e6:7.1f}us  {cells}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "")
