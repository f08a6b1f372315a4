"""Hooks: the one place a slot from outside phact acts in the system, its calls generated.

phact's own slots each act somewhere of their own in the physics, so their dispatchers are
called by hand in ``phact/_system_kernels.py``. A slot added by a row of the slot table
(``phact.slot_table``, an installed package's ``phact.slots`` entry point) names a *hook*
instead, and the template calls the hook's generated functions at its one place:

- ``ram_force``: ``with_ram_forces(t, x, v, y, p, push)`` is the load's push plus each hooked
  slot's force on the ram, N, wherever the system sums the load's force (``rhs``,
  ``force_at_rest``); ``ram_force_derivatives(t, x, v, y, p, dy)`` writes their states' rates.
  Its kinds give the load's kernels' shape: ``force(t, x, v, states, parameters) -> N`` and
  ``derivatives(t, x, v, states, parameters) -> rates`` (:data:`RAM_FORCE_ROLES`).

A composition that leaves a hooked slot empty has its kind code 0 there, and the generated
call adds nothing then (a branch on the code, not a ``+ 0.0``). Without a hooked row the
functions are the identity and a no-op, so the system does the thesis's floating-point
operations in the thesis's order, bit for bit.
"""

from __future__ import annotations

from numba import njit

from phact import slot_table
from phact.components import Role, Slot
from phact.errors import ComponentError

__all__ = [
    "RAM_FORCE_ROLES",
    "check_hooked_slot",
    "hook_roles",
    "hooks_source",
    "no_ram_force",
]

RAM_FORCE_ROLES: tuple[Role, ...] = (
    Role("force", "t, x, v, states, parameters", "0.0"),
    Role("derivatives", "t, x, v, states, parameters", "()", rates=True),
)
"""The kernels of a ``ram_force`` slot's kinds: its force on the ram (N) from the time ``t``
(s), the ram's position ``x`` (m) and velocity ``v`` (m/s), its own states and parameters;
and its states' rates."""

_ROLES = {"ram_force": RAM_FORCE_ROLES}


def hook_roles(hook: str) -> tuple[Role, ...]:
    """The roles of a slot acting at ``hook`` (one of ``phact.slot_table.HOOKS``), for its
    ``Slot(name, description, hook_roles(hook), order=slot_order(name))``."""
    if hook not in _ROLES:
        raise KeyError(f"{hook!r} is no hook (known: {', '.join(_ROLES)})")
    return _ROLES[hook]


@njit(error_model="numpy", cache=True, inline="always")
def no_ram_force(t: float, x: float, v: float, states: tuple, parameters: tuple) -> float:
    """No force on the ram: a ``ram_force`` slot's default kernel, N."""
    return 0.0


def check_hooked_slot(slot: Slot) -> None:
    """Refuse (ComponentError) a registered slot of a hooked row whose roles are not its
    hook's: the generated calls pass the hook's arguments."""
    row = next((row for row in slot_table.SLOT_TABLE if row.name == slot.name), None)
    if row is None or row.hook is None:
        return
    if slot.roles != _ROLES[row.hook]:
        raise ComponentError(
            f"{slot.name} slot", slot.roles,
            f"must have the roles of its hook {row.hook!r}: "
            f"phact.slot_hooks.hook_roles({row.hook!r})",
        )


def _constants(number: int, row: slot_table.SlotRow) -> str:
    return (f"_HOOKED_{number}_KIND, _HOOKED_{number}_AT, _HOOKED_{number}_STATES_AT, _ = "
            f"slot_table.layout_of({row.name!r}, LAYOUT_AT)")


def _call(number: int, row: slot_table.SlotRow, role: str) -> str:
    """The call of the hooked slot's dispatcher for ``role``, with its kind code and offsets
    (a slot without states reads none: offset 0)."""
    states_at = f"int(p[_HOOKED_{number}_STATES_AT])" if row.states else "0"
    return (f"{row.name}_{role}(kind, t, x, v, y, {states_at}, p, "
            f"int(p[_HOOKED_{number}_AT]){', dy' if role == 'derivatives' else ''})")


def hooks_source(dispatched: set[str]) -> list[str]:
    """The generated module's lines for every hook: the table's rows (so that a changed row
    gives another module, compiled afresh), each hooked slot's layout constants, and the
    functions the template calls at each hook's place, calling the dispatchers of the hooked
    slots among ``dispatched`` (a slot no kind of which is registered is empty everywhere)."""
    hooked = [(number, row) for number, row in enumerate(
        row for row in slot_table.SLOT_TABLE
        if row.hook == "ram_force" and row.name in dispatched)]
    lines = ["", "# ---- hooks of the slot table (generated) ----",
             *(f"# {row!r}" for row in slot_table.SLOT_TABLE),
             *(_constants(number, row) for number, row in hooked)]
    force = ["    return push"]
    rates = ["    return"]
    if hooked:
        force = []
        rates = []
        for number, row in hooked:
            # Kind code 0: the composition leaves the slot empty, and nothing is added.
            for body, role in ((force, "force"), (rates, "derivatives")):
                body += [f"    kind = p[_HOOKED_{number}_KIND]", "    if kind != 0.0:"]
                body.append(f"        push = push + {_call(number, row, role)}"
                            if role == "force" else f"        {_call(number, row, role)}")
        force.append("    return push")
    header = '@njit(error_model="numpy", cache=True, inline="always")'
    return [
        *lines, "", "",
        header,
        "def with_ram_forces(t, x, v, y, p, push):",
        '    """The load\'s ``push`` plus every ``ram_force`` slot\'s force on the ram, N."""',
        *force, "", "",
        header,
        "def ram_force_derivatives(t, x, v, y, p, dy):",
        '    """The rates of every ``ram_force`` slot\'s states into ``dy``."""',
        *rates,
    ]
