"""The slot table (``phact.slot_table``): the one list of the composition's slots, from which the
registry's order, the actuator's parts, the parameter and state arrays and the layout come."""

from __future__ import annotations

import dataclasses
import re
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


class _Point:
    """An entry point of ``phact.slots`` as importlib.metadata gives one (a stand-in)."""

    def __init__(self, name: str, row: object) -> None:
        self.name, self.value, self._row = name, f"fake.{name}:ROW", row

    def load(self) -> object:
        return self._row


def _installed(monkeypatch: pytest.MonkeyPatch, *rows: object) -> tuple:
    points = [_Point(f"point{i}", row) for i, row in enumerate(rows)]
    monkeypatch.setattr(slot_table, "entry_points", lambda group: points)
    return slot_table._installed_rows()


def test_an_installed_row_is_an_extension_after_phacts_own(monkeypatch) -> None:
    row = slot_table.SlotRow("tether", "groundspring.tether", states=False, hook="ram_force")
    assert _installed(monkeypatch, row) == (row,)
    assert slot_table.SLOT_TABLE[:len(slot_table.BUILT_IN_SLOTS)] == slot_table.BUILT_IN_SLOTS
    assert all(row.hook is None for row in slot_table.BUILT_IN_SLOTS)


@pytest.mark.parametrize(("row", "said"), [
    ("not a row", "must name a phact.slot_table.SlotRow"),
    (slot_table.SlotRow("load", "x", hook="ram_force"), "'load', which is taken"),
    (slot_table.SlotRow("tether", "x"), "has the hook None; known: ram_force"),
    (slot_table.SlotRow("tether", "x", hook="ram_force", part=True), "is a part"),
    (slot_table.SlotRow("tether", "x", hook="ram_force", flag="F"), "has a flag"),
    (slot_table.SlotRow("te-ther", "x", hook="ram_force"), "an ASCII identifier"),
])
def test_an_installed_row_phact_cannot_compose_is_refused(monkeypatch, row, said) -> None:
    from phact.errors import PluginError

    with pytest.raises(PluginError, match=re.escape(said)):
        _installed(monkeypatch, row)


def test_without_a_hooked_row_the_hooks_are_the_identity() -> None:
    from phact import slot_hooks

    source = "\n".join(slot_hooks.hooks_source({row.name for row in slot_table.SLOT_TABLE}))
    # No + 0.0 into the thesis's arithmetic: the load's push comes back as it went in.
    assert "def with_ram_forces(t, x, v, y, p, push):" in source
    body = source.split("def with_ram_forces")[1].split("@njit")[0]
    assert [line.strip() for line in body.splitlines()[2:] if line.strip()] == ["return push"]
    assert "_HOOKED_" not in source


def test_a_hooked_row_gets_its_generated_calls(monkeypatch) -> None:
    from phact import slot_hooks

    row = slot_table.SlotRow("tether", "groundspring.tether", states=False, hook="ram_force")
    monkeypatch.setattr(slot_table, "SLOT_TABLE", (*slot_table.SLOT_TABLE, row))
    source = "\n".join(slot_hooks.hooks_source({"load", "tether"}))
    assert "slot_table.layout_of('tether', LAYOUT_AT)" in source
    assert "        push = push + tether_force(kind, t, x, v, y, 0, p, int(p[_HOOKED_0_AT]))" \
        in source
    assert "    if kind != 0.0:" in source  # an empty slot adds nothing
    assert repr(row) in source  # a changed row is another module, compiled afresh
    # A slot no kind of which is registered has no dispatchers to call.
    assert "tether_force" not in "\n".join(slot_hooks.hooks_source({"load"}))


def test_the_template_calls_the_hooks_where_the_loads_force_is_summed() -> None:
    template = Path(system._system_kernels.__file__).read_text()
    assert template.count("with_ram_forces(") == 2  # rhs and force_from_load
    assert template.count("ram_force_derivatives(") == 1


def test_an_empty_extension_slot_is_refused_by_name_when_unknown() -> None:
    actuator = load_parameter_set("thesis1983")
    from phact.errors import ParameterError

    with pytest.raises(ParameterError, match="'tether'"):
        system.slot_components(actuator, RigidPayload(mass=1.0),
                               PositionFeedback(signal=Step(amplitude=0.0), gain=1.0),
                               {"tether": None})  # type: ignore[dict-item]


def test_an_unknown_extension_slot_is_a_parameter_error_naming_it() -> None:
    """Simulation(extensions=...) names a slot no installed row adds, or is no mapping: the
    error names the field and the installed slots (it was a KeyError from phact.system, or
    an AttributeError for a list, or 'a registered component of the slot "nosuch"')."""
    from phact.errors import ParameterError
    from phact.simulation import InitialState, Simulation

    thesis = load_parameter_set("thesis1983")
    parts = (thesis, RigidPayload(mass=1.0), PositionFeedback(signal=Step(amplitude=0.0), gain=1.0),
             InitialState.at_null(thesis))
    with pytest.raises(ParameterError, match="is no extension slot") as caught:
        Simulation(*parts, extensions={"nosuch": RigidPayload(mass=1.0)})
    assert caught.value.field == "extensions.nosuch"
    with pytest.raises(ParameterError, match="must map extension slots") as caught:
        Simulation(*parts, extensions=["nosuch"])  # type: ignore[arg-type]
    assert caught.value.field == "extensions"
    with pytest.raises(ParameterError, match="are no extension slots") as caught:
        system.parameter_vector(*parts[:3], {"nosuch": RigidPayload(mass=1.0)})
    assert caught.value.field == "extensions"
