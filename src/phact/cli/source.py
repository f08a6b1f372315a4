"""The SOURCE argument of the linear-model commands: its options, its resolution, its poles.

``linearize``, ``bode``, ``rlocus``, ``fit-frf``, ``zwidth`` and ``design`` take a SOURCE (a
linear set, an actuator set or a scenario) and the options that say how to linearize it
(:class:`Linearization`); :func:`resolve` parses those options and hands them to
:func:`phact.analysis.linear.source.linear_source`, naming the option in every error. The
poles of the model are printed the same way by each command.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import numpy as np
import typer
from rich.table import Table

from phact.cli.common import num, optional_quantity, options_named
from phact.cli.options import OptionGroup
from phact.errors import ParameterError

if TYPE_CHECKING:
    from phact.analysis.linear.source import AtRest, LinearSource, SteadyVelocity

__all__ = [
    "SOURCE_HELP",
    "CaseOption",
    "DampingVelocityOption",
    "Linearization",
    "PressureOption",
    "Source",
    "VelocityOption",
    "plot_title",
    "poles_table",
    "resolve",
    "source_lines",
]

SOURCE_HELP = (
    'A linear set (thesis1983_linear, or a .toml with kind = "linear"), an actuator parameter '
    "set (thesis1983, or a .toml) or a scenario .toml."
)

Source = Annotated[str, typer.Argument(help=SOURCE_HELP, show_default=False)]


@dataclass(frozen=True)
class Linearization(OptionGroup):
    """The options that say how to linearize SOURCE (``--case``, the operating point, the
    spool lag), as every linear-model command takes them; :meth:`resolve` applies them."""

    case: Annotated[
        str | None,
        typer.Option("--case", help="Case of a linear set, e.g. no_damper, damper_1.0, "
                     "damper_0.63 (default: the first)."),
    ] = None
    pressure: Annotated[
        str | None,
        typer.Option("--pressure", help='Chamber pressure (absolute) to linearize at, e.g. '
                     '"100 psi" (default: 80 % of supply).'),
    ] = None
    damping_velocity: Annotated[
        str | None,
        typer.Option("--damping-velocity", help='Linearize the damper about this velocity '
                     '(eq. 5.7), e.g. "0.88 ft/s" (default: none; at rest the damper adds '
                     'nothing).'),
    ] = None
    velocity: Annotated[
        str | None,
        typer.Option("--velocity", help='Linearize at this steady velocity (a static operating '
                     'point), e.g. "0.5 ft/s".'),
    ] = None
    spool: Annotated[
        bool, typer.Option("--spool/--no-spool", help="Include the spool lag T (eq. 4.5).")
    ] = True

    def resolve(self, source: str) -> LinearSource:
        """SOURCE linearized as these options say (:func:`resolve`)."""
        return resolve(source, self.case, self.pressure, self.damping_velocity, self.velocity)


# fit-frf lists these apart, its own --spool among them.
CaseOption, PressureOption, DampingVelocityOption, VelocityOption = (
    Linearization.option(name) for name in ("case", "pressure", "damping_velocity", "velocity"))

_SPEED = "[length]/[time]"

# The linearization's own fields, and the option that sets each.
_LINEARIZE_FIELDS = {
    "operating_point.pressure_left": "--pressure",
    "operating_point.pressure_right": "--pressure",
    "damping_velocity": "--damping-velocity",
    "velocity": "--velocity",
}


def _point(
    pressure: str | None, damping_velocity: str | None, velocity: str | None
) -> AtRest | SteadyVelocity | None:
    """The operating point the options ask for (None: none given, the default)."""
    from phact.analysis.linear.source import AtRest, SteadyVelocity
    from phact.units import parse_quantity

    if velocity is not None:
        for option, value, why in (
            ("--pressure", pressure, "a steady velocity sets the chamber pressures itself"),
            ("--damping-velocity", damping_velocity,
             "a moving point's damper is linearized about its own velocity"),
        ):
            if value is not None:
                raise ParameterError(option, value, f"cannot be combined with --velocity: {why}")
        return SteadyVelocity(parse_quantity(velocity, _SPEED, "--velocity"))
    if pressure is None and damping_velocity is None:
        return None
    return AtRest(optional_quantity(pressure, "[pressure]", "--pressure"),
                  optional_quantity(damping_velocity, _SPEED, "--damping-velocity"))


def resolve(
    source: str,
    case: str | None = None,
    pressure: str | None = None,
    damping_velocity: str | None = None,
    velocity: str | None = None,
) -> LinearSource:
    """SOURCE and the options that say how to linearize it, as a linear model.

    At rest with both chambers at ``pressure`` (absolute, e.g. "100 psi"; default 80 % of
    supply) and the damper about ``damping_velocity`` ("0.88 ft/s", eq. 5.7), or at the steady
    ``velocity`` ("0.5 ft/s"). Every problem raises ParameterError naming the option as written.
    """
    from phact.analysis.linear.source import linear_source

    point = _point(pressure, damping_velocity, velocity)
    given = {option: text for option, text in (
        ("--pressure", pressure), ("--damping-velocity", damping_velocity),
        ("--velocity", velocity)) if text is not None}
    names: dict[str, str | tuple[str, object]] = {"source": "SOURCE", "case": ("--case", case)}
    if given:
        names["point"] = next(iter(given.items()))
    names |= {field: (option, given[option]) for field, option in _LINEARIZE_FIELDS.items()
              if option in given}
    with options_named(names):
        return linear_source(source, case, point)


def source_lines(source: LinearSource, spool: bool) -> list[str]:
    """Where the model comes from and its operating point, one line each."""
    spool_text = "with spool dynamics (eq. 4.5)" if spool else "without spool dynamics (z = K_s I)"
    return [f"Source: {source.description}; {spool_text}",
            f"Operating point: {source.parameters.operating_point}"]


def plot_title(what: str, source: str, found: LinearSource) -> str:
    """A figure title short enough for the figure: what, the model's name and the file."""
    from phact.parameters import is_parameter_file

    where = f" ({Path(source).name})" if is_parameter_file(source) else ""
    return f"{what}: {found.parameters.name}{where}"


def poles_table(title: str, poles: Sequence[complex] | np.ndarray) -> Table:
    """Poles sorted, each with its size in rad/s and Hz and its damping ratio ζ."""
    table = Table(title=title)
    for column in ("real [rad/s]", "imag [rad/s]", "|p| [rad/s]", "|p| [Hz]", "ζ"):
        table.add_column(column, justify="right")
    for p in np.sort_complex(np.asarray(poles, complex)):
        size = abs(p)
        zeta = num(-p.real / size, 3) if size > 0 else "—"
        table.add_row(num(p.real), num(p.imag), num(size), num(size / (2 * math.pi)), zeta)
    return table
