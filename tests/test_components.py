"""The component registry: every kind documented, and a new component is one module."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import phact.system  # noqa: F401  (registers the built-in components)
from phact.components import Component, component_class, kinds, kinds_table
from phact.errors import ScenarioError
from phact.scenario import parse_scenario

ROOT = Path(__file__).resolve().parents[1]


def test_docs_table_of_kinds_is_the_registry() -> None:
    written = (ROOT / "docs" / "components.md").read_text()
    assert written.strip() == kinds_table().strip(), (
        "docs/components.md is stale: regenerate it with `phact kinds --markdown > "
        "docs/components.md`"
    )


def test_every_built_in_kind_is_registered_with_keys_that_fill_its_fields() -> None:
    expected = {
        "load": {"immobilized", "mass", "tethered", "shaken", "free_mass"},
        "control": {"open_loop", "position", "feedback", "impedance"},
        "signal": {"step", "pulse", "sine"},
    }
    for slot, names in expected.items():
        assert set(kinds(slot)) >= names
        for kind in kinds(slot):
            cls = component_class(slot, kind)
            fields = set(cls.__dataclass_fields__)
            # A kind that designs its fields from its keys (from_scenario: a state feedback
            # placed on the linear model) reads keys that are no fields of its own.
            designed = cls.from_scenario.__func__ is not Component.from_scenario.__func__
            if not designed:
                assert {key.target for key in cls.KEYS} <= fields, kind
            assert set(cls.PACKED) <= fields, kind


def test_an_unknown_kind_lists_the_registered_ones() -> None:
    data = {
        "duration": "0.1 s", "actuator": {"parameters": "thesis1983"},
        "load": {"kind": "spring"}, "control": {"kind": "open_loop", "current": "1 mA"},
    }
    with pytest.raises(ScenarioError) as error:
        parse_scenario(data)
    assert error.value.field == "load.kind"
    for kind in kinds("load"):
        assert repr(kind) in str(error.value)


NEW_COMPONENT = '''
"""A constant push on the ram: a load written outside phact, as a user would."""

from dataclasses import dataclass

from numba import njit

from phact.components import Key
from phact.loads.base import Load
from phact.units import FORCE


@njit(error_model="numpy", cache=True, inline="always")
def push_force(t, x, v, states, parameters):
    return parameters[0]


@dataclass(frozen=True)
class ConstantPush(Load):
    """A constant force ``push`` N along +x on the ram."""

    push: float = 0.0

    KIND = "constant_push"
    KEYS = (Key("push", FORCE, "the push along +x", 0.0),)
    PACKED = ("push",)
    force = push_force
'''

USE_IT = '''
import json
import numpy as np
import constant_push  # the new module: importing it registers the kind
from phact.components import kinds_table
from phact.loads import ShakenPayload
from phact.scenario import parse_scenario
from phact.simulation import Simulation

scenario = parse_scenario({
    "duration": "0.05 s",
    "actuator": {"parameters": "thesis1983"},
    "load": {"kind": "constant_push", "push": "20 lbf", "velocity": "0 in/s"},
    "control": {"kind": "open_loop", "current": "0 mA"},
})
pushed = scenario.run()
# The same physics through a built-in load: a steady push of the same size.
same = Simulation(
    scenario.simulation.actuator, ShakenPayload(force_offset=scenario.simulation.load.push),
    scenario.simulation.controller, scenario.simulation.initial,
).run(scenario.duration, scenario.solver, scenario.recording)
print(json.dumps({
    "equal": all(np.array_equal(pushed[n], same[n]) for n in pushed.channels),
    "moved": float(pushed["position"][-1] - pushed["position"][0]),
    "documented": "constant_push" in kinds_table(),
}))
'''


@pytest.mark.slow
def test_a_new_load_is_one_module_usable_from_scenario_files_and_docs(tmp_path: Path) -> None:
    """Written outside phact, registered by importing it, then run from a scenario document:
    it recompiles the one system once (hence its own cache) and matches a built-in load of the
    same physics bit for bit."""
    (tmp_path / "constant_push.py").write_text(textwrap.dedent(NEW_COMPONENT))
    env = {
        **os.environ, "PYTHONPATH": str(tmp_path), "PHACT_CACHE_DIR": str(tmp_path / "cache"),
    }
    done = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(USE_IT)], env=env, capture_output=True,
        text=True, timeout=600, cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    found = json.loads(done.stdout.strip().splitlines()[-1])
    assert found["equal"]
    assert found["documented"]
    # With the spool at null, 20 lbf is above the thesis set's stiction (7.02 lbf, Table
    # 3-IV's f_stat = 0.052 of A_p P*): the ram breaks away along +x.
    assert found["moved"] > 0.0
