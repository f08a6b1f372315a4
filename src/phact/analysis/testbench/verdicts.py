"""The words an impedance test's verdict is said in: one set for the table, the plot and the docs.

Every place that names how a step-force test ended (``phact impedance-map``'s table and its
``map.csv``/``map.json``, the stability maps' legends, the README and docs/impedance.md) uses
these constants and their meanings, so that a user reads the same word everywhere. The rules
that choose one are :func:`phact.analysis.testbench.impedance_test.measure_impedance`'s.
"""

from __future__ import annotations

__all__ = [
    "CHAMBER_EMPTIED",
    "DIVERGED",
    "END_STOP",
    "GROWS",
    "LIMIT_CYCLE",
    "NEVER_MOVED",
    "SETTLED",
    "STABLE_VERDICTS",
    "STILL_DRIFTING",
    "STILL_RINGING",
    "VERDICTS",
]

SETTLED = "settled"
STILL_RINGING = "still ringing"
STILL_DRIFTING = "still drifting"
NEVER_MOVED = "never moved"
LIMIT_CYCLE = "limit cycle"
GROWS = "grows"
END_STOP = "end stop"
CHAMBER_EMPTIED = "chamber emptied"
DIVERGED = "diverged"

VERDICTS: dict[str, str] = {
    SETTLED: "stable and settled: the late oscillation is within 5 % of the peak deflection",
    STILL_RINGING: "stable, still oscillating at the end of the window, but decaying",
    STILL_DRIFTING: "stable, no oscillation left, but still drifting (a slow mode or leakage)",
    NEVER_MOVED: "the ram never moved: friction held it and the controller did not free it",
    LIMIT_CYCLE: "unstable: a sustained oscillation (late amplitude within 20 % of the mid one)",
    GROWS: "unstable: the oscillation grows",
    END_STOP: "unstable: the ram struck an end stop",
    CHAMBER_EMPTIED: "a chamber pressure fell to vacuum (PhysicalRangeError)",
    DIVERGED: "the integration diverged (a state became NaN or infinite)",
}
"""Every verdict of a measurement, in the order tables and legends list them, and what it
means."""

STABLE_VERDICTS = (SETTLED, STILL_RINGING, STILL_DRIFTING)
"""Verdicts of a stable test: nothing grows or is sustained, the ram stays off the stops."""
