"""Shared fixtures: the thesis's parameter set and payload, and the command line's checks."""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from typing import Any

import pytest
from typer.testing import CliRunner, Result

from phact.cli import EXIT_USER_ERROR, app
from phact.loads import RigidPayload
from phact.parameters import ActuatorParameters, load_parameter_set, load_payload


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "slow: runs a full reproduction (minutes)")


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


# ----- the command line ---------------------------------------------------------------------


def _flat(text: str) -> str:
    return " ".join(text.split())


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
    """Output with rich's line wrapping undone: ``flat(result.stdout)``."""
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
