"""The thesis's observations of its hardware: catalogue, measurements on each set, scoreboard.

``catalogue.toml`` holds each observation's words and criterion; ``data_chapter3`` to
``data_chapter6`` measure what they need on a set (reproductions ``observations<chapter>_<set>``)
and hold each observation's verdict; :func:`score` judges them all from the report's metrics.
"""

from phact.experiments.observations import (  # noqa: F401  (their verdicts register)
    data_chapter3,
    data_chapter4,
    data_chapter5,
    data_chapter5_verdicts,
    data_chapter6,
)
from phact.experiments.observations.catalogue import catalogue
from phact.experiments.observations.scoreboard import SCOREBOARD, score

__all__ = ["SCOREBOARD", "catalogue", "score"]
