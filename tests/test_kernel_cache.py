"""Generated kernel modules: one per composition, named by a hash of sources and bindings."""

from __future__ import annotations

from phact import system_kernels
from phact.control import OpenLoop, PositionFeedback
from phact.kernel_cache import generate_module, source_fingerprint
from phact.loads import Immobilized, RigidPayload
from phact.signals import Pulse, Step
from phact.system import build_kernels


def _bindings(locked: bool) -> dict[str, object]:
    return {
        "LOCKED": locked,
        "N_STATES": 5,
        "load_force": RigidPayload.force,
        "signal_value": Step.value,
    }


def test_same_bindings_give_the_same_module_and_others_a_new_one() -> None:
    first = generate_module("system", system_kernels, _bindings(False))
    again = generate_module("system", system_kernels, _bindings(False))
    other = generate_module("system", system_kernels, _bindings(True))
    assert first is again
    assert first.__name__ != other.__name__
    assert first.LOCKED is False and other.LOCKED is True
    assert source_fingerprint()[:8] not in ("", "00000000")


def test_generated_module_binds_the_components_kernels() -> None:
    module = generate_module("system", system_kernels, _bindings(False))
    assert module.load_force is RigidPayload.force
    assert module.signal_value is Step.value
    # The template itself stays unbound.
    assert system_kernels.load_force is not RigidPayload.force


def test_each_composition_gets_its_own_kernels() -> None:
    held = build_kernels(Immobilized, OpenLoop, Step, 0, 0)
    moving = build_kernels(RigidPayload, PositionFeedback, Pulse, 3, 1)
    assert held.module_name != moving.module_name
    assert held.rhs is not moving.rhs
    assert build_kernels(Immobilized, OpenLoop, Step, 0, 0) is held
