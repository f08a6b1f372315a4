"""Regenerate the stored validation traces from the tight SciPy reference, showing the change.

    .venv/bin/python tests/validation/regenerate.py            # show the diff, write the traces
    .venv/bin/python tests/validation/regenerate.py --check    # show the diff only

One trace per example scenario (``examples/*.toml``): its first ``TRACE_SPAN`` seconds,
sampled every ``TRACE_SPAN / TRACE_SAMPLES`` s, integrated by ``ScipyReference`` (LSODA,
rtol 1e-9, the guards' events located by root finding), with its provenance in the file's
comment lines. ``tests/integration/test_validation_traces.py`` compares every test run against
them. Run this only on purpose, after a change to the model that is meant to change its
trajectories; the table it prints (each channel's largest change, as a fraction of its range
over the trace) is what to quote in the commit message.
"""

from __future__ import annotations

import argparse
import datetime
import subprocess
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
EXAMPLES = ROOT / "examples"

TRACE_SPAN = 0.3
"""Seconds of each example kept (the whole example if it is shorter)."""
TRACE_SAMPLES = 60
"""Intervals between samples of a trace (so TRACE_SAMPLES + 1 rows)."""
CHANNELS = ("time", "position", "velocity", "pressure_left", "pressure_right",
            "spool_position", "current", "sensor_force")
RTOL = 1e-9


def trace_path(example: Path) -> Path:
    """Where the trace of ``example`` is stored."""
    return HERE / f"{example.stem}.csv"


def span(example: Path) -> tuple[float, float]:
    """(duration, record interval) of the trace of ``example``, s."""
    from phact.scenario import load_scenario

    duration = min(load_scenario(example).duration, TRACE_SPAN)
    return duration, duration / TRACE_SAMPLES


def compute(example: Path, solver=None):
    """The trace of ``example`` (a SimulationResult of CHANNELS): with ``solver``, else the
    tight SciPy reference, sampled every ``span(example)[1]`` s."""
    from phact.engine import Recording, ScipyReference
    from phact.scenario import load_scenario

    duration, interval = span(example)
    solver = ScipyReference(rtol=RTOL) if solver is None else solver
    recording = Recording(interval=interval, channels=CHANNELS[1:])
    return load_scenario(example).simulation.run(duration, solver, recording)


def read(path: Path) -> dict[str, np.ndarray]:
    """A stored trace: channel name (without its unit) -> values."""
    lines = [line for line in path.read_text().splitlines() if not line.startswith("#")]
    header = lines[0].split(",")
    data = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    return {CHANNELS[i]: data[:, i] for i in range(len(header))}


def channel_range(values: np.ndarray) -> float:
    """A channel's range over the trace, the scale of its tolerance (1 if it is constant)."""
    spread = float(np.max(values) - np.min(values))
    return spread if spread > 0.0 else max(float(np.max(np.abs(values))), 1.0)


def differences(old: dict[str, np.ndarray], new) -> dict[str, float]:
    """Each channel's largest |new - old| as a fraction of its range in ``old``."""
    out = {}
    for name in CHANNELS[1:]:
        a, b = old[name], np.asarray(new[name])
        if a.shape != b.shape:
            out[name] = float("inf")
            continue
        out[name] = float(np.max(np.abs(b - a)) / channel_range(a))
    return out


def _provenance(example: Path) -> list[str]:
    import numba
    import scipy

    import phact

    try:
        commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                                capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown"
    duration, interval = span(example)
    return [
        f"# phact validation trace of examples/{example.name}: its first {duration:g} s, "
        f"a sample every {interval:g} s (SI units)",
        f"# solver: ScipyReference(method='LSODA', rtol={RTOL:g}), events located by root "
        "finding",
        f"# made by phact {getattr(phact, '__version__', '?')} at git {commit}, numba "
        f"{numba.__version__}, scipy {scipy.__version__}, Python {sys.version.split()[0]}, "
        f"on {datetime.date.today().isoformat()}",
        "# regenerate on purpose only: python tests/validation/regenerate.py",
    ]


def write(example: Path, result) -> Path:
    """Store ``result`` as the trace of ``example`` (every value to the last bit)."""
    from phact.result import column_name

    path = trace_path(example)
    header = ",".join(column_name(n, result.units[n]) for n in CHANNELS)
    rows = zip(*(np.asarray(result[n]) for n in CHANNELS), strict=True)
    body = [",".join(repr(float(v)) for v in row) for row in rows]
    path.write_text("\n".join([*_provenance(example), header, *body]) + "\n")
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="show the diff, write nothing")
    args = parser.parse_args(argv)
    worst = 0.0
    print(f"{'trace':32} {'channel':16} {'largest change / range':>24}")
    for example in sorted(EXAMPLES.glob("*.toml")):
        new = compute(example)
        path = trace_path(example)
        if path.exists():
            for name, change in differences(read(path), new).items():
                worst = max(worst, change)
                print(f"{example.stem:32} {name:16} {change:24.3e}")
        else:
            print(f"{example.stem:32} {'(new trace)':16}")
        if not args.check:
            write(example, new)
    print(f"largest change of any channel: {worst:.3e} of its range"
          + ("" if args.check else "; traces written"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
