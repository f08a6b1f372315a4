"""The scoreboard of the hardware's observations: per parameter set, how many the set reproduces.

Each :class:`~phact.experiments.base.Observation` is one thing the thesis says its rig did,
with the criterion written from those words, phact's measurement and a verdict
(``VERDICTS``). The report counts the verdicts per set on its first screen and lists every
observation, its quote, criterion, measurement and reason folded under one line.
"""

from __future__ import annotations

import re
from collections import Counter
from collections.abc import Iterable, Sequence
from html import escape

from phact.experiments.base import VERDICTS, Observation

__all__ = [
    "NONE_SCORED", "observation_anchor", "observation_label", "scoreboard_html",
    "verdict_counts", "verdict_line",
]

NONE_SCORED = "no observations of the hardware are scored for this set yet"
"""What the first screen says of a set without observations."""


def observation_anchor(observation: Observation) -> str:
    """The page's anchor of one observation of one set (a name may be scored on two)."""
    return "o-" + re.sub(r"[^A-Za-z0-9_.-]+", "_",
                         f"{observation.parameter_set}-{observation.name}")


def observation_label(observation: Observation) -> str:
    """"4.4.2 coasts at ten psig": the section and the slug of its name, in words."""
    _, section, slug = observation.name.split(".", 2)
    return f"{section.replace('_', '.')} {slug.replace('_', ' ')}"


def verdict_counts(observations: Iterable[Observation]) -> dict[str, Counter]:
    """Parameter set -> verdict -> number of observations, sets in order of appearance."""
    counts: dict[str, Counter] = {}
    for observation in observations:
        counts.setdefault(observation.parameter_set, Counter())[observation.verdict] += 1
    return counts


def _verdict_class(verdict: str) -> str:
    return "v-" + verdict.replace(" ", "-")


def verdict_line(counts: Counter | None, anchor: str | None = None) -> str:
    """"40 observations: 20 reproduced · 10 partly · ..." (every verdict, zeros too), or the
    plain sentence that there are none; ``anchor`` links the list."""
    total = sum(counts.values()) if counts else 0
    if not total:
        return f'<span class="plain-empty">{escape(NONE_SCORED)}</span>'
    assert counts is not None
    badges = " · ".join(
        f'<span class="badge {_verdict_class(v)}"><b>{counts[v]}</b> {escape(v)}</span>'
        for v in VERDICTS)
    words = f"{total} observation{'s' * (total != 1)}"
    label = f'<a href="#{escape(anchor)}">{words}</a>' if anchor else words
    return f"{label}: {badges}"


def _observation(observation: Observation) -> str:
    fields = [("quote", f"<q>{escape(observation.quote)}</q>"),
              ("criterion", escape(observation.criterion)),
              ("measured", escape(observation.measured) or "—"),
              ("verdict", escape(observation.verdict))]
    if observation.reason:
        fields.append(("reason", escape(observation.reason)))
    fields.append(("source", escape(observation.source)))
    body = "".join(f"<dt>{k}</dt><dd>{v}</dd>" for k, v in fields)
    slug = observation.name.removeprefix("observation.")
    anchor = escape(observation_anchor(observation))
    return (
        f'<details class="o" id="{anchor}"><summary>'
        f'<span class="badge {_verdict_class(observation.verdict)}">'
        f"{escape(observation.verdict)}</span> · {escape(observation.source)} · "
        f"<code>{escape(slug)}</code></summary><div class=\"more\"><dl>{body}</dl></div>"
        "</details>"
    )


def scoreboard_html(observations: Sequence[Observation], parameter_sets: Sequence[str],
                    anchor_of: dict[str, str]) -> str:
    """Every set's observations, verdict counts first, each observation folded; a set of
    ``parameter_sets`` without any says so. ``anchor_of`` names each set's list's anchor."""
    by_set: dict[str, list[Observation]] = {}
    for observation in observations:
        by_set.setdefault(observation.parameter_set, []).append(observation)
    counts = verdict_counts(observations)
    sets = list(parameter_sets) + [s for s in by_set if s not in parameter_sets]
    parts = []
    for parameter_set in sets:
        listed = sorted(by_set.get(parameter_set, []),
                        key=lambda o: (VERDICTS.index(o.verdict), o.name))
        items = "".join(_observation(o) for o in listed)
        parts.append(
            f'<div class="obs" id="{escape(anchor_of[parameter_set])}"><h3>'
            f"{escape(parameter_set)}</h3><p>{verdict_line(counts.get(parameter_set))}</p>"
            f"{items}</div>")
    if not observations:
        parts.insert(0, "<p class=\"plain-empty\">No reproduction in this report scores an "
                        "observation of the thesis's hardware yet.</p>")
    return "".join(parts)
