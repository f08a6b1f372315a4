"""The slot table (``phact.slot_table``): the one list of the composition's slots, from which the
registry's order, the actuator's parts, the parameter and state arrays and the layout come."""

from __future__ import annotations

import dataclasses
import tomllib
from pathlib import Path

import numpy as np
import pytest

import phact.system as system
from phact import slot_table
from phact.components import slots
from phact.control import PositionFeedback
from phact.loads import RigidPayload
from phact.model import actuator as model
from phact.parameters import ActuatorParameters, load_parameter_set
from phact.parameters.parts import DEFAULT_PARTS, PARTS
from phact.signals import Step

ROOT = Path(__file__).resolve().parents[2]


def test_the_registry_composes_the_tables_slots_in_its_order() -> None:
    assert [slot.name for slot in slots()] == [row.name for row in slot_table.SLOT_TABLE]
    assert [slot.order for slot in slots()] == list(range(len(slot_table.SLOT_TABLE)))


def test_the_actuators_parts_are_the_tables_parts() -> None:
    assert PARTS == ("valve", "orifice", "chamber", "line", "supply", "friction", "damper")
    assert tuple(DEFAULT_PARTS) == PARTS
    fields = {field.name for field in dataclasses.fields(ActuatorParameters)}
    missing = [part for part in PARTS if part not in fields]
    assert not missing, f"ActuatorParameters has no field for the parts {missing}"


def test_every_slots_package_is_a_layer_of_the_import_contracts() -> None:
    contracts = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
    layers = {name.strip() for layer in contracts["contracts"][0]["layers"]
              for name in layer.split("|")}
    assert {row.package for row in slot_table.SLOT_TABLE} <= layers


def test_the_layout_has_one_entry_a_field_and_says_where_each_block_starts() -> None:
    assert len(set(slot_table.LAYOUT_FIELDS)) == slot_table.N_LAYOUT
    actuator = load_parameter_set("thesis1983")
    load = RigidPayload(mass=1.2)
    controller = PositionFeedback(signal=Step(amplitude=0.01), gain=0.05)
    p = system.parameter_vector(actuator, load, controller)
    layout = p[system.LAYOUT_AT:system.LAYOUT_AT + system.N_LAYOUT]
    entries = dict(zip(slot_table.LAYOUT_FIELDS, layout, strict=True))
    components = system.slot_components(actuator, load, controller)
    at = model.N_PARAMETERS + slot_table.N_LAYOUT
    for row in slot_table.SLOT_TABLE:
        block = components[row.name].parameters()
        # Each slot's block starts where the layout says and holds its packed parameters.
        assert entries[f"{row.name}.at"] == at
        np.testing.assert_array_equal(p[at:at + block.size], block)
        at += block.size
    assert at == p.size
    assert entries["n_states"] == system.n_states(actuator, load, controller)
    assert entries["load.flag"] == 0.0 and entries["friction.flag"] == 1.0  # Coulomb sticks
    assert entries["thesis_composition"] == 1.0


def test_the_compiled_templates_constants_are_the_tables() -> None:
    kernels = system._system_kernels
    for name, entry in (("LOAD_AT", "load.at"), ("CONTROLLER_STATES_AT", "control.states_at"),
                        ("FRICTION_STICKS", "friction.flag"), ("DAMPER_KIND", "damper.kind"),
                        ("N_STATES", "n_states")):
        assert getattr(kernels, name) == system.LAYOUT_AT + slot_table.LAYOUT_FIELDS.index(entry)
    assert slot_table.layout_of("signal", 0).states_at == -1


def test_the_slot_table_is_a_dependency_of_the_compiled_system() -> None:
    # Its layout constants reach the kernels as numbers: no compiled function names the table,
    # so without it a changed table would load a system compiled for the old layout.
    assert Path(slot_table.__file__).resolve() in system.kernel_dependencies()


def test_an_unknown_slot_is_named_with_the_known_ones() -> None:
    with pytest.raises(KeyError, match=r"'sensor' is not a slot .*known: load, control"):
        slot_table.slot_row("sensor")
