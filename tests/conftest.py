"""Shared fixtures: the thesis's parameter set and payload, and small builders of runs."""

from __future__ import annotations

import pytest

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
