"""The benchmarks still run against the code they measure (the engine's signatures change).

Not a timing test: one repeat, and what is asserted is what the benchmark itself checks
beside its times, that the thesis's composition gives the same trajectory bit for bit in its
specialized system and in the one system.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"


@pytest.mark.slow
def test_per_step_runs_and_both_systems_agree_bit_for_bit(monkeypatch) -> None:
    monkeypatch.syspath_prepend(str(BENCHMARKS))
    import per_step

    figures = per_step.measure(repeats=1)
    assert figures["identical"] is True
    sys.modules.pop("per_step", None)
