"""The slot table: every place a component fills, in the order the compiled system composes them.

One row a slot. From the rows come the composition's order (the docs' table of kinds, the
dispatchers), the actuator's parts a parameter set chooses (``[valve]`` ... ``[damper]``), the
order of the components' blocks in the parameter array and of their states in the state array,
and the *layout* block the compiled system reads at run time: for each slot its kind code and
where its parameters start, for a slot with states where they start, and the flag a slot's
kinds carry (a load that locks the ram, a friction law that sticks); then the composition's
number of states and whether it is the thesis's own (``phact.system``). Nothing here imports a
component: the table is data, read by the component packages' slots and by the system.

A package outside phact adds a slot by one row: a :class:`SlotRow` named by an entry point of
the group ``phact.slots`` (:data:`ENTRY_POINT_GROUP`), read when this module is first imported,
so that the layout and every module generated from the table include it. Such a row is an
*extension*: held by the scenario (its own ``[<name>]`` table, ``Simulation(extensions=...)``),
absent (kind code 0: no parameters, no states) where a composition does not name it, and it
acts through its *hook* (:data:`HOOKS`), the one place of the system its kinds act, so that
no call of it is written by hand (``phact.slot_hooks``).
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib.metadata import entry_points
from typing import NamedTuple

from phact.errors import PluginError

__all__ = [
    "BUILT_IN_SLOTS",
    "ENTRY_POINT_GROUP",
    "EXTENSION_ROWS",
    "HOOKS",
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
    system (the model's stick/slip and locked-ram logic reads it); ``hook``: the one place in
    the system where its kinds act (one of :data:`HOOKS`), for a slot whose calls are
    generated rather than written into ``phact/_system_kernels.py`` (an extension's).
    """

    name: str
    package: str
    part: bool = False
    states: bool = True
    flag: str | None = None
    hook: str | None = None


HOOKS: tuple[str, ...] = ("ram_force",)
"""The places a hooked slot's kinds act. ``ram_force``: a force on the ram, N, added to the
load's push wherever the system sums it (its kinds give ``force`` and, with states,
``derivatives``, with the load's arguments: ``t, x, v, states, parameters``)."""

ENTRY_POINT_GROUP = "phact.slots"
"""The entry-point group whose points each name a :class:`SlotRow` (``"mypackage.slot:ROW"``)."""

BUILT_IN_SLOTS: tuple[SlotRow, ...] = (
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
"""phact's own slots, each with its calls written into ``phact/_system_kernels.py``."""


def _installed_rows() -> tuple[SlotRow, ...]:
    """The rows the installed distributions' ``phact.slots`` entry points name, by name.

    A row's module is imported here, while this module is being imported: it may import
    :class:`SlotRow` from here, and nothing of phact that reads the table."""
    rows: list[SlotRow] = []
    taken = {row.name for row in BUILT_IN_SLOTS}
    for point in sorted(entry_points(group=ENTRY_POINT_GROUP), key=lambda p: p.name):
        dist = getattr(point, "dist", None)
        label = f"{dist.name} {dist.version}" if dist is not None else "an unknown distribution"
        where = f"entry point {point.name!r} ({ENTRY_POINT_GROUP}) of {label}"
        try:
            row = point.load()
        except Exception as exc:
            raise PluginError(where, point.value, f"fails to import: {type(exc).__name__}: "
                              f"{exc}; fix or uninstall that distribution") from exc
        problem = (
            "must name a phact.slot_table.SlotRow" if not isinstance(row, SlotRow)
            else f"names the slot {row.name!r}, which is taken" if row.name in taken
            else f"has the hook {row.hook!r}; known: {', '.join(HOOKS)}"
            if row.hook not in HOOKS
            else "is a part (part=True): only phact's own parts are held by the actuator"
            if row.part
            else "has a flag: only phact's own slots' flags are read by the model"
            if row.flag else None
        )
        if problem is not None:
            raise PluginError(where, point.value, problem)
        if not row.name.isidentifier() or not row.name.isascii():
            raise PluginError(where, point.value, f"names the slot {row.name!r}: a slot's name "
                              "is an ASCII identifier (its dispatchers are named by it)")
        taken.add(row.name)
        rows.append(row)
    return tuple(rows)


EXTENSION_ROWS: tuple[SlotRow, ...] = _installed_rows()
"""The installed packages' slots (``phact.slots`` entry points), each hooked."""

SLOT_TABLE: tuple[SlotRow, ...] = BUILT_IN_SLOTS + EXTENSION_ROWS
"""The slots in the order the system composes them: their blocks follow the actuator's
parameters (and the layout) in this order, and their states the actuator's five; the
extensions' last."""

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
