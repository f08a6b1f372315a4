"""How the cost of phact's ``run_batch`` grows with batch size and with simulated duration.

Wall time and throughput of one ``run_batch`` call against the number of members (at 2 s
simulated) and against the duration (for a fixed batch), with the fitted slope of log(wall
time) against log(size) and log(duration): 1.0 is linear, below 1 means a fixed cost that
the larger runs spread. Every run records with ``Recording(interval=duration)``, so that it
keeps only two samples a member (t = 0 and the end): what is measured is integration, not
recording. Every run uses the same RK4 step, the smallest default step anywhere in the
batch spread (``fig3_14.spread_step``), so that sizes and durations are comparable. The
members are built before the clock starts. Run it alone with ``python
benchmarks/scaling.py [--quick] [--large]``.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
from fig3_14 import DURATION, batch_scales, build_simulation, spread_step
from timing import core_count

from phact.engine import RK4, Recording
from phact.simulation import run_batch

SIZES = (10, 100, 1000, 10000)
"""Batch sizes of the size table, at ``DURATION``."""
LARGE_SIZE = 100000
"""Added to the size table by ``--large``."""
DURATIONS = (0.5, 2.0, 8.0, 32.0)
"""Simulated durations of the duration table, s."""
DURATION_BATCH = 1000
"""Batch size of the duration table."""
TIME_BUDGET = 3.0
"""Each point is the best of repeats until this much wall time (s) is spent, at most 5."""
PLOT_PATH = Path(__file__).resolve().parent / "scaling.png"


def best_within(function: Callable[[], object], budget: float = TIME_BUDGET) -> tuple[float, int]:
    """Smallest wall time of repeated calls, and how many, repeating within ``budget`` s."""
    best, spent, count = math.inf, 0.0, 0
    while count < 5 and (count == 0 or spent + best <= budget):
        start = time.perf_counter()
        function()
        wall = time.perf_counter() - start
        best, spent, count = min(best, wall), spent + wall, count + 1
    return best, count


def measure(members: Sequence, duration: float, step: float) -> dict:
    """One point: ``run_batch`` of ``members`` for ``duration`` s at ``step``."""
    solver, recording = RK4(step=step), Recording(interval=duration)
    wall, repeats = best_within(lambda: run_batch(members, duration, solver, recording=recording))
    steps = round(duration / step)
    return {
        "size": len(members),
        "duration_s": duration,
        "wall_s": wall,
        "repeats": repeats,
        "throughput": len(members) * duration / wall,
        "ns_per_member_step_per_core": wall * core_count() / (len(members) * steps) * 1e9,
    }


def slope(xs: Sequence[float], ys: Sequence[float]) -> float:
    """Least-squares slope of log(y) against log(x)."""
    return float(np.polyfit(np.log(xs), np.log(ys), 1)[0])


def run_scaling(
    sizes: Sequence[int],
    durations: Sequence[float],
    duration_batch: int,
    log: Callable[[str], None] = lambda message: None,
) -> dict:
    """Both tables, their slopes, the step and the member build time."""
    step = spread_step()
    start = time.perf_counter()
    members = [build_simulation(s, m) for s, m in batch_scales(max(*sizes, duration_batch))]
    build_wall = time.perf_counter() - start
    run_batch(members[:2], 0.01, RK4(step=step), recording=Recording(interval=0.01))
    by_size = []
    for size in sizes:
        log(f"  scaling: {size} members x {DURATION:g} s...")
        by_size.append(measure(members[:size], DURATION, step))
    by_duration = []
    for duration in durations:
        log(f"  scaling: {duration_batch} members x {duration:g} s...")
        by_duration.append(measure(members[:duration_batch], duration, step))
    sizes_wall = [row["wall_s"] for row in by_size]
    durations_wall = [row["wall_s"] for row in by_duration]
    return {
        "step_s": step,
        "recording": "Recording(interval=duration): 2 samples per member",
        "member_build_s_per_member": build_wall / len(members),
        "by_size": by_size,
        "by_duration": by_duration,
        "slope_size": slope(sizes, sizes_wall),
        "slope_size_largest_two": slope(sizes[-2:], sizes_wall[-2:]),
        "slope_duration": slope(durations, durations_wall),
        "slope_duration_largest_two": slope(durations[-2:], durations_wall[-2:]),
    }


def plot(scaling: dict, path: Path) -> None:
    """Log-log wall time against size and against duration, with linear growth dashed."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(10.0, 4.2), layout="constrained")
    FigureCanvasAgg(figure)
    left, right = figure.subplots(1, 2)
    panels = (
        (left, scaling["by_size"], "size", "batch size (members)", scaling["slope_size"],
         f"{DURATION:g} s simulated"),
        (right, scaling["by_duration"], "duration_s", "simulated duration, s",
         scaling["slope_duration"], f"{scaling['by_duration'][0]['size']} members"),
    )
    for axes, rows, key, label, fitted, fixed in panels:
        xs = np.array([row[key] for row in rows], dtype=float)
        walls = np.array([row["wall_s"] for row in rows])
        axes.loglog(xs, walls, "o-", color="C0", label=f"run_batch (fitted slope {fitted:.2f})")
        axes.loglog(xs, walls[-1] * xs / xs[-1], "--", color="0.5", label="linear (slope 1)")
        for x, wall, row in zip(xs, walls, rows, strict=True):
            axes.annotate(f"{row['throughput']:,.0f}", (x, wall), textcoords="offset points",
                          xytext=(4, -12), fontsize=8)
        axes.set_xlabel(label)
        axes.set_ylabel("wall time, s")
        axes.set_title(f"phact run_batch, {fixed}", fontsize=10)
        axes.grid(True, which="both", alpha=0.3)
        axes.legend(fontsize=8, loc="upper left")
    figure.suptitle(
        f"Fig. 3-14 batch, RK4 step {scaling['step_s'] * 1e6:.1f} us, 2 samples kept per member "
        "(labels: simulated s per wall s)",
        fontsize=10,
    )
    figure.savefig(path, dpi=110)


def table_lines(scaling: dict) -> list[str]:
    """The two tables as text."""
    lines = []
    for title, rows in (("batch size", scaling["by_size"]), ("duration", scaling["by_duration"])):
        lines.append(
            f"{'size':>8} {'duration s':>10} {'wall s':>9} {'sim s / wall s':>15} "
            f"{'ns/member-step/core':>20} {'repeats':>8}   (by {title})"
        )
        for row in rows:
            lines.append(
                f"{row['size']:>8} {row['duration_s']:>10g} {row['wall_s']:>9.4f} "
                f"{row['throughput']:>15,.0f} {row['ns_per_member_step_per_core']:>20.0f} "
                f"{row['repeats']:>8}"
            )
    lines.append(
        f"log-log slope of wall time: {scaling['slope_size']:.2f} against size "
        f"({scaling['slope_size_largest_two']:.2f} between the two largest), "
        f"{scaling['slope_duration']:.2f} against duration "
        f"({scaling['slope_duration_largest_two']:.2f} between the two longest); 1.0 is linear"
    )
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="sizes up to 1000, batch of 100")
    parser.add_argument("--large", action="store_true", help=f"add {LARGE_SIZE} members")
    parser.add_argument("--plot", type=Path, default=None, help=f"default {PLOT_PATH}")
    args = parser.parse_args(argv)
    sizes = SIZES[:3] if args.quick else SIZES
    sizes = (*sizes, LARGE_SIZE) if args.large else sizes
    durations = DURATIONS[:3] if args.quick else DURATIONS
    scaling = run_scaling(
        sizes, durations, 100 if args.quick else DURATION_BATCH,
        lambda message: print(message, file=sys.stderr, flush=True),
    )
    print("\n".join(table_lines(scaling)))
    plot(scaling, args.plot or PLOT_PATH)
    return 0


if __name__ == "__main__":
    sys.exit(main())
