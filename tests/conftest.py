"""Shared fixtures (the thesis's parameter set and payload), the lookup of a metric, the
command line's checks, and the headless browser the page tests drive; the tiers (unit,
integration, system) and their time limits are tests/tiers.py's, a plugin of this file."""

from __future__ import annotations

import json
import math
import os
import shutil
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import pytest
import tiers
from typer.testing import CliRunner, Result

from phact.cli import EXIT_USER_ERROR, app
from phact.experiments.base import Metric, Reproduction
from phact.loads import RigidPayload
from phact.parameters import ActuatorParameters, load_parameter_set, load_payload


def pytest_configure(config: pytest.Config) -> None:
    # tiers is imported above phact, so that it counts phact's imports too (tests/tiers.py).
    config.pluginmanager.register(tiers, "phact-tiers")


@pytest.fixture(scope="session")
def thesis() -> ActuatorParameters:
    """The thesis1983 parameter set (Table 3-IV made dimensional)."""
    return load_parameter_set("thesis1983")


@pytest.fixture(scope="session")
def frictionless(thesis: ActuatorParameters) -> ActuatorParameters:
    """The thesis set with every friction level at zero (smooth dynamics)."""
    return thesis.without_friction()


@pytest.fixture(scope="session")
def payload() -> RigidPayload:
    """The thesis's payload (Table 4-I, 0.32 slug)."""
    thesis_payload = load_payload("thesis1983")
    return RigidPayload(mass=thesis_payload.mass, damping=thesis_payload.damping)


def metric(source: Reproduction | Path, *name: str) -> Metric:
    """The metric called ``name`` in a reproduction or in a ``metrics.json`` file.

    ``name`` is the metric's name or its dot-separated parts as separate keys,
    ``metric(rep, "table4_1", case, "damping_ratio")``; a JSON ``null`` comes back as NaN
    for ``ours`` and None elsewhere. A name not there fails the test, naming what is.
    """
    wanted = ".".join(name)
    if isinstance(source, Reproduction):
        found = {m.name: m for m in source.metrics}
    else:
        found = {r["name"]: _from_record(r) for r in json.loads(Path(source).read_text())
                 if r.get("kind", "metric") == "metric"}
    if wanted not in found:
        pytest.fail(f"no metric {wanted!r}; there are: {', '.join(found)}")
    return found[wanted]


def _from_record(record: dict) -> Metric:
    ours = record["ours"]
    return Metric(
        record["name"], math.nan if ours is None else ours, record["unit"], record["source"],
        thesis=record["thesis"], note=record.get("note", ""),
        thesis_unit=record.get("thesis_unit", ""),
        ours_in_thesis_unit=record.get("ours_in_thesis_unit"),
        thesis_in_thesis_unit=record.get("thesis_in_thesis_unit"),
        expected=record.get("expected"), expected_formula=record.get("expected_formula", ""),
        explained_by=record.get("explained_by", ""),
        parameter_set=record.get("parameter_set", "thesis1983"),
    )


# ----- the command line ---------------------------------------------------------------------


FOLDED = 80
"""A line this long with no space in it is a word rich folded (a long path, 80 columns when
the output is no terminal): the next line goes on with the same word."""


def _flat(text: str) -> str:
    words: list[str] = []
    folded = False
    for line in text.splitlines():
        if folded and words and line.strip():
            words[-1] += line.strip()
        else:
            words.append(line)
        folded = len(line) >= FOLDED and " " not in line.strip()
    return " ".join(" ".join(words).split())


def _assert_user_error(result: Result, *expected: str) -> None:
    assert result.exit_code == EXIT_USER_ERROR, result.output
    assert isinstance(result.exception, SystemExit)
    assert "Traceback" not in result.output
    flat = _flat(result.stderr)
    assert flat.startswith("error:")
    for text in expected:
        assert text in flat


def _cli_json(args: Sequence[str]) -> dict[str, Any]:
    result = CliRunner().invoke(app, list(args))
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)  # fails unless stdout is one JSON document and nothing else


@pytest.fixture(scope="session")
def flat() -> Callable[[str], str]:
    """Output with rich's line wrapping undone, a folded word made whole again:
    ``flat(result.stdout)``."""
    return _flat


@pytest.fixture(scope="session")
def assert_user_error() -> Callable[..., None]:
    """``assert_user_error(result, *texts)``: the command exited 2 with a one-line red message
    on stderr (no traceback) that contains each of ``texts``."""
    return _assert_user_error


@pytest.fixture(scope="session")
def cli_json() -> Callable[[Sequence[str]], dict[str, Any]]:
    """``cli_json(args)``: run ``phact args`` (it must succeed) and parse its stdout as the one
    JSON document it prints."""
    return _cli_json


def chromium() -> str:
    """Debian's chromium (or ``PHACT_CHROMIUM``) for Playwright's ``executable_path``, once
    Playwright is importable; else the test is skipped naming the fix, or fails where
    ``PHACT_REQUIRE_BROWSER=1`` (CI's ``.ci/run`` sets it after installing chromium)."""
    found = os.environ.get("PHACT_CHROMIUM") or shutil.which("chromium") \
        or shutil.which("chromium-browser")
    required = os.environ.get("PHACT_REQUIRE_BROWSER") == "1"
    fix = ("needs Debian's chromium for the browser test: apt-get update && apt-get install "
           "-y chromium (or PHACT_CHROMIUM=/path/to/chromium); .ci/run installs it")
    if found is None:
        if required:
            pytest.fail(f"PHACT_REQUIRE_BROWSER=1 but no chromium: {fix}")
        pytest.skip(fix)
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        message = 'needs Playwright for Python: pip install -e ".[test]"'
        if required:
            pytest.fail(f"PHACT_REQUIRE_BROWSER=1 but {message}")
        pytest.skip(message)
    return found


CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu"]
"""How the browser tests start chromium (as root in CI, without a GPU)."""
