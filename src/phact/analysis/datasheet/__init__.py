"""One actuator's datasheet: the numbers a variable-impedance actuator is compared by.

The quantities Grioli et al. (Int. J. Robotics Research, 2015) ask of a variable-impedance
actuator's datasheet, for any actuator set, natural (open loop) and controlled (the impedance
law of eq. 5.11), each from phact's own laws, linear model or virtual tests
(docs/datasheet.md defines each):

- natural (:mod:`.natural`): stiffness (eq. 5.3) centred, over the stroke and the supply
  range; the seals' and the damper's damping; no-load speed; breakaway;
- for a VSA user (:mod:`.vsa`): force-deflection curves at several presets (eq. 5.2), the
  passive deflection range and the elastic energy stored over it, peak and continuous force,
  air consumption and air power at rest and per cycle, the stiffness-change time by a supply
  change, the reflected mass;
- controlled (:mod:`.controlled`, or the compiled system's): the setting, the force loop's
  stability limit (none where there is none), stiffness and damping ranges, bandwidths, the
  Z-width continuous and sampled;
- measured on the non-linear model (:mod:`.sheet`): the step-force map and the coast tests.

Every value is SI; :attr:`Quantity.thesis_unit` is the unit the thesis would print it in, and
a view shows one system or the other (:data:`UNIT_SYSTEMS`).
"""

from .controlled import (
    GAIN_MARGIN,
    Settings,
    blocked_force_loop,
    default_force_gain,
    force_loop_transfer,
    largest_stable,
    stiffest,
)
from .natural import (
    GRID_POINTS,
    lowest_supply,
    maximum_force,
    maximum_velocity,
    natural_stiffness_grid,
)
from .quantities import GROUPS, UNIT_SYSTEMS, Datasheet, ForceDeflection, Quantity, check_units
from .sheet import CONTROLLERS, MODELS, datasheet
from .vsa import CYCLE_AMPLITUDE, CYCLE_FREQUENCY, PRESET_COUNT, force_deflection_curves, presets

__all__ = [
    "CONTROLLERS",
    "CYCLE_AMPLITUDE",
    "CYCLE_FREQUENCY",
    "GAIN_MARGIN",
    "GRID_POINTS",
    "GROUPS",
    "MODELS",
    "PRESET_COUNT",
    "UNIT_SYSTEMS",
    "Datasheet",
    "ForceDeflection",
    "Quantity",
    "Settings",
    "blocked_force_loop",
    "check_units",
    "datasheet",
    "default_force_gain",
    "force_deflection_curves",
    "force_loop_transfer",
    "largest_stable",
    "lowest_supply",
    "maximum_force",
    "maximum_velocity",
    "natural_stiffness_grid",
    "presets",
    "stiffest",
]
