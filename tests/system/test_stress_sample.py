"""A fast seeded sample of the random-actuator stress script (``stress/random_actuators.py``):
100 random parameter sets spread over every example scenario, each run ending either with
finite figures or with one of phact's named endings; no NaN, no crash, no hang."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
_SPEC = importlib.util.spec_from_file_location("random_actuators",
                                               ROOT / "stress" / "random_actuators.py")
stress = importlib.util.module_from_spec(_SPEC)
sys.modules["random_actuators"] = stress  # its dataclasses look their module up
_SPEC.loader.exec_module(stress)


def test_a_hundred_random_actuators_end_finite_or_named(tmp_path) -> None:
    tally = stress.run(100, seed=7, duration=0.05, hang_after=300.0, folder=tmp_path,
                       quiet=True)
    assert tally.runs == 100
    assert tally.failures == []
    # The draws reach both outcomes: runs that complete (most of them, the thesis set being
    # well inside the drawn ranges) and sets the schema refuses by name.
    completed = tally.endings["ok"] + tally.endings["end stop"]
    assert completed >= 30
    assert sum(n for e, n in tally.endings.items() if e.startswith("invalid: ")) >= 1
    assert set(tally.endings) <= set(stress.NAMED) | {
        e for e in tally.endings if e.startswith("invalid: actuator.")}


def test_every_varied_parameter_is_a_field_of_the_set() -> None:
    from phact.parameters import FIELD_BY_NAME

    vary = stress.variations()
    assert len(vary) >= 20
    assert set(vary) <= set(FIELD_BY_NAME)
