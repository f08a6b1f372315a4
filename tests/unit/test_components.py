"""The component registry: every kind documented and registered with keys that fill its fields.

A new component written outside phact, in its own file, run from a scenario file: the
walkthrough of docs/architecture.md, run by tests/system/test_walkthrough.py."""

from __future__ import annotations

from pathlib import Path

import pytest

import phact.system  # noqa: F401  (registers the built-in components)
from phact.components import Component, component_class, kinds, kinds_table
from phact.errors import ScenarioError
from phact.scenario import parse_scenario

ROOT = Path(__file__).resolve().parents[2]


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


@pytest.mark.parametrize("kind", ["9-push+signal_path", "pousée é²+signal_path", 'a"; import os #'])
def test_a_variants_kernel_is_named_so_the_compiled_system_can_import_it(kind: str) -> None:
    # A plugin's KIND becomes the composed kernel's name, which the generated system imports
    # by name: it must be a plain identifier, and the user's text no code.
    from phact.control import variants
    from phact.kernel_cache import import_line

    kernel = variants._composed(variants._current, kind, "current", demand=None,
                                LAW_SIZE=0, PATH_END=0)
    name = kernel.py_func.__name__
    assert name.isidentifier() and name.isascii() and name.endswith("_current")
    line = import_line(kernel, "alias")
    compile(line, "<generated>", "exec")
    assert line == f"from phact.control.variants import {name} as alias"
