"""Random valid actuators: thousands of random parameter sets in every example scenario, run in
batches, each run's ending counted: a finite result, or one of phact's named endings.

    .venv/bin/python stress/random_actuators.py                 # 10,000 sets (docs/reliability.md)
    .venv/bin/python stress/random_actuators.py --sets 500 --seed 3

Each example scenario (``examples/*.toml``, every kind of load and controller there is) gets
its share of the sets, run as one sweep (``phact.sweeps.sweep``, the compiled batch): every
continuous actuator parameter drawn uniformly between ``1/SPREAD`` and ``SPREAD`` times its
thesis value, fractions (discharge coefficients, the damper opening) uniformly in
[0.05, 1], and the duration cut to ``--duration``. A run ends one of four ways:

* ``ok``: every figure finite (a settling time may be missing: a run that never settles);
* a named ending: "end stop", a chamber emptied to vacuum or a diverged integration (phact's
  ``PhysicalRangeError``), or "invalid: <key>" (the set breaks a rule of the schema, e.g. a
  supply below atmospheric: phact's ``ParameterError``, said before anything runs);
* a failure: a non-finite figure in a run that says ``ok``, a status phact does not name, an
  exception other than phact's errors (a crash), or a batch past ``--hang-after`` seconds.

The script exits 1 if any run fails. ``tests/system/test_stress_sample.py`` runs 100 seeded sets of
it in every test run; the figures of the full run are in docs/reliability.md.
"""

from __future__ import annotations

import argparse
import math
import signal
import sys
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.toml"))
SPREAD = 1.5
"""Each positive parameter is drawn within a factor of SPREAD of the thesis value."""
NAMED = ("ok", "end stop", "pressure_left fell to vacuum", "pressure_right fell to vacuum",
         "diverged (a state became NaN or infinite)")
"""The endings a run may have besides "invalid: ..."."""
MAY_BE_MISSING = ("settling_time_s",)
"""Figures that may be NaN in a good run (a run that never settles has none)."""


class HangError(Exception):
    """A batch ran past the time allowed."""


@dataclass
class Tally:
    """How the runs ended, and what failed (which must stay empty)."""

    runs: int = 0
    endings: Counter = field(default_factory=Counter)
    failures: list[str] = field(default_factory=list)
    slowest_batch_s: float = 0.0
    elapsed_s: float = 0.0


def variations(seed_spread: float = SPREAD) -> dict[str, str]:
    """The sweep's --vary of every continuous actuator parameter, in SI."""
    from phact.parameters import ACTUATOR_FIELDS, THESIS_SET, load_parameter_set

    thesis = load_parameter_set(THESIS_SET)
    vary = {}
    for spec in ACTUATOR_FIELDS:
        value = getattr(thesis, spec.name, None)
        if spec.constraint == "bool" or not isinstance(value, float):
            continue
        unit = f" {spec.si_unit}" if spec.si_unit else ""
        if spec.constraint == "fraction":
            vary[spec.name] = f"uniform(0.05{unit}, 1{unit})"
        elif spec.constraint == "at_least_one":
            vary[spec.name] = "uniform(1.05, 1.67)"  # from nearly isothermal to monatomic
        elif value == 0.0:
            continue
        else:
            low, high = value / seed_spread, value * seed_spread
            vary[spec.name] = f"uniform({low!r}{unit}, {high!r}{unit})"
    return vary


def _example_with_duration(example: Path, duration: float, folder: Path) -> Path:
    """A copy of ``example`` in ``folder`` with the given duration; a parameter file it names
    by a relative path is named by its absolute one, so the copy still finds it."""
    def rewritten(line: str) -> str:
        if line.startswith("duration ="):
            return f'duration = "{duration} s"'
        name = line.split("=", 1)[1].strip().strip('"') if line.startswith("parameters =") else ""
        if name.endswith(".toml") and not Path(name).is_absolute():
            return f'parameters = "{(example.parent / name).resolve().as_posix()}"'
        return line

    lines = [rewritten(line) for line in example.read_text().splitlines()]
    path = folder / example.name
    path.write_text("\n".join(lines) + "\n")
    return path


def run(sets: int, seed: int, duration: float, hang_after: float, folder: Path,
        chunk: int = 256, quiet: bool = False) -> Tally:
    """``sets`` random sets spread over the examples; the tally of their endings."""
    from phact.errors import PhactError
    from phact.sweeps import sweep

    tally = Tally()
    vary = variations()
    share = [sets // len(EXAMPLES) + (i < sets % len(EXAMPLES)) for i in range(len(EXAMPLES))]

    def alarm(signum, frame):
        raise HangError

    previous = signal.signal(signal.SIGALRM, alarm)
    start = time.perf_counter()
    try:
        for index, (example, count) in enumerate(zip(EXAMPLES, share, strict=True)):
            if count == 0:
                continue
            path = _example_with_duration(example, duration, folder)
            began = time.perf_counter()
            signal.setitimer(signal.ITIMER_REAL, hang_after)
            try:
                frame = sweep(path, vary, n=count, seed=seed + index, chunk=chunk)
            except HangError:
                tally.failures.append(f"{example.stem}: batch still running after {hang_after} s")
                continue
            except PhactError as exc:  # a whole batch refused: a named error, but unexpected
                tally.failures.append(f"{example.stem}: batch refused: {exc}")
                continue
            except Exception as exc:  # a crash: what this script counts
                tally.failures.append(f"{example.stem}: crash {type(exc).__name__}: {exc}")
                continue
            finally:
                signal.setitimer(signal.ITIMER_REAL, 0.0)
            tally.slowest_batch_s = max(tally.slowest_batch_s, time.perf_counter() - began)
            _count(example.stem, frame, tally)
            if not quiet:
                print(f"{example.stem:32} {count:6d} runs in {time.perf_counter() - began:6.1f} s",
                      flush=True)
    finally:
        signal.signal(signal.SIGALRM, previous)
    tally.elapsed_s = time.perf_counter() - start
    return tally


def _count(name: str, frame, tally: Tally) -> None:
    from phact.sweeps.output import INVALID, status_group

    figures = [c for c in frame.columns if c.endswith(("_m", "_n", "_s", "_pa", "_m_per_s"))
               and c not in MAY_BE_MISSING and frame[c].dtype.kind == "f"]
    for row_index, status in enumerate(frame["status"]):
        tally.runs += 1
        group = status_group(status)
        tally.endings[group] += 1
        if status.startswith(INVALID):
            continue
        if status not in NAMED:
            tally.failures.append(f"{name} run {row_index}: unnamed status {status!r}")
            continue
        if status in ("ok", "end stop"):
            values = frame.iloc[row_index][figures].to_numpy(dtype=float)
            if not np.all(np.isfinite(values)):
                bad = [c for c, v in zip(figures, values, strict=True) if not math.isfinite(v)]
                tally.failures.append(f"{name} run {row_index}: {status} with non-finite {bad}")


def main(argv: list[str] | None = None) -> int:
    import tempfile

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sets", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=2024)
    parser.add_argument("--duration", type=float, default=0.2, help="s of each run")
    parser.add_argument("--hang-after", type=float, default=600.0,
                        help="s a batch may take before it counts as a hang")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as folder:
        tally = run(args.sets, args.seed, args.duration, args.hang_after, Path(folder))
    print(f"\n{tally.runs} runs of {len(EXAMPLES)} example scenarios in {tally.elapsed_s:.0f} s "
          f"(slowest batch {tally.slowest_batch_s:.1f} s); endings:")
    for ending, count in tally.endings.most_common():
        print(f"  {count:6d}  {ending}")
    print(f"failures (NaN or infinity, crashes, hangs, unnamed endings): {len(tally.failures)}")
    for failure in tally.failures[:20]:
        print("  " + failure)
    return 1 if tally.failures else 0


if __name__ == "__main__":
    sys.exit(main())
