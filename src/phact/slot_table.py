"""The slot table: every place a component fills, in the order the compiled system composes them.

One row a slot. From the rows come the composition's order (the docs' table of kinds, the
dispatchers), the actuator's parts a parameter set chooses (``[valve]`` ... ``[damper]``), the
order of the components' blocks in the parameter array and of their states in the state array,
and the *layout* block the compiled system reads at run time: for each slot its kind code and
where its parameters start, for a slot with states where they start, and the flag a slot's
kinds carry (a load that locks the ram, a friction law that sticks); then the composition's
number of states and whether it is the thesis's own (``phact.system``). Nothing here imports a
component: the table is data, read by the component packages' slots and by the system.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

__all__ = [
    "LAYOUT_FIELDS",
    "N_LAYOUT",
    "PARTS",
    "SLOT_TABLE",
    "SlotLayout",
    "SlotRow",
    "layout_fields",
    "layout_of",
    "slot_order",
    "slot_row",
]


@dataclass(frozen=True)
class SlotRow:
    """One slot of the composition.

    ``name`` is the slot's (its ``Slot.name``, and the parameter set's table for a part);
    ``package`` the package whose modules are its kinds; ``part``: held by the actuator
    (``ActuatorParameters.<name>``, chosen by the parameter set) rather than by the scenario;
    ``states``: its kinds may have states of their own, so the layout keeps their offset;
    ``flag``: a boolean class attribute of its kinds that the layout carries for the compiled
    system (the model's stick/slip and locked-ram logic reads it).
    """

    name: str
    package: str
    part: bool = False
    states: bool = True
    flag: str | None = None


SLOT_TABLE: tuple[SlotRow, ...] = (
    SlotRow("load", "phact.loads", flag="LOCKED"),
    SlotRow("control", "phact.control"),
    SlotRow("signal", "phact.signals", states=False),
    SlotRow("valve", "phact.valves", part=True),
    SlotRow("orifice", "phact.orifices", part=True, states=False),
    SlotRow("chamber", "phact.chambers", part=True),
    SlotRow("line", "phact.lines", part=True),
    SlotRow("supply", "phact.supplies", part=True),
    SlotRow("friction", "phact.friction", part=True, flag="STICKS"),
    SlotRow("damper", "phact.dampers", part=True),
)
"""The slots in the order the system composes them: their blocks follow the actuator's
parameters (and the layout) in this order, and their states the actuator's five."""

PARTS: tuple[str, ...] = tuple(row.name for row in SLOT_TABLE if row.part)
"""The actuator's parts: the parameter set's tables and the ActuatorParameters fields."""


class SlotLayout(NamedTuple):
    """Where a slot's entries sit in the layout block (indices into the parameter array;
    -1 for an entry the slot has not)."""

    kind: int
    at: int
    states_at: int
    flag: int


def layout_fields() -> tuple[str, ...]:
    """The layout block's entries in order: ``<slot>.kind``, ``<slot>.at``, then
    ``<slot>.states_at`` for a slot with states and ``<slot>.flag`` for one with a flag,
    slot by slot; then ``n_states`` and ``thesis_composition``."""
    fields: list[str] = []
    for row in SLOT_TABLE:
        fields += [f"{row.name}.kind", f"{row.name}.at"]
        fields += [f"{row.name}.states_at"] if row.states else []
        fields += [f"{row.name}.flag"] if row.flag else []
    return (*fields, "n_states", "thesis_composition")


LAYOUT_FIELDS = layout_fields()
N_LAYOUT = len(LAYOUT_FIELDS)


def slot_row(name: str) -> SlotRow:
    """The row of the slot ``name``."""
    for row in SLOT_TABLE:
        if row.name == name:
            return row
    known = ", ".join(row.name for row in SLOT_TABLE)
    raise KeyError(f"{name!r} is not a slot of phact.slot_table (known: {known})")


def slot_order(name: str) -> int:
    """The slot's place in the composition (its ``Slot.order``)."""
    return SLOT_TABLE.index(slot_row(name))


def layout_of(name: str, layout_at: int) -> SlotLayout:
    """Where the slot ``name``'s entries sit, the layout block starting at ``layout_at``."""
    row = slot_row(name)

    def index(field: str) -> int:
        key = f"{row.name}.{field}"
        return layout_at + LAYOUT_FIELDS.index(key) if key in LAYOUT_FIELDS else -1

    return SlotLayout(index("kind"), index("at"), index("states_at"), index("flag"))
