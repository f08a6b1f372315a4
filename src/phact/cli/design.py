"""The ``phact design`` commands: full-state feedback on SOURCE's linear model (Section 6.3.2.2).

``design place --poles`` and ``design lqr --q --r`` print the gain K of I = -K (x - x_ref)
(states in the order of ``phact linearize``) and the closed-loop poles
(:mod:`phact.analysis.linear.state_feedback`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.table import Table

from phact.cli.common import (
    command_group,
    num,
    options_named,
    print_json,
    stdout_console,
    user_errors,
    warn,
)
from phact.cli.options import JsonOption, with_option_groups
from phact.cli.source import Linearization, Source, poles_table, source_lines
from phact.errors import ParameterError

if TYPE_CHECKING:
    from phact.parameters import LinearParameters

__all__ = ["design_app", "lqr", "place"]

design_app = command_group("design",
                           "Full-state feedback designs on the linear model (Sec. 6.3.2.2).")

_UNITS = {"position": "A/m", "velocity": "A/(m/s)", "load_pressure": "A/Pa",
          "spool_position": "A/m"}


def _numbers(text: str, option: str, complex_ok: bool) -> list:
    """A comma-separated list of numbers (SI; poles may be complex, e.g. "-20+20j")."""
    values = []
    for part in text.split(","):
        word = part.strip().replace(" ", "")
        try:
            values.append(complex(word) if complex_ok else float(word))
        except ValueError:
            raise ParameterError(
                option, text, 'must be numbers separated by commas, e.g. "-15,-25+25j,-25-25j"'
            ) from None
    return values


def _design_and_report(
    source: str, linearization: Linearization, as_json: bool,
    options: dict[str, tuple[str, str]], designed: Callable[[LinearParameters, bool], Any],
) -> None:
    """The design ``designed(linear parameters, spool dynamics)`` on SOURCE's linear model,
    printed; the design's errors about ``options``' fields name the user's option."""
    with user_errors():
        found = linearization.resolve(source)
        with options_named(options):
            design = designed(found.parameters, linearization.spool)
    _report(found, linearization.spool, design, as_json)


def _report(found, spool: bool, design, as_json: bool) -> None:
    problem = design.instability()
    if problem is not None:  # as `phact simulate` warns of an unstable loop
        warn(problem)
    if as_json:
        print_json({"source": found.description, "spool_dynamics": spool} | design.as_dict())
        return
    console = stdout_console()
    for line in source_lines(found, spool):
        console.print(line)
    table = Table(title="State-feedback gain K, I = -K (x - x_ref)")
    table.add_column("state")
    table.add_column("K", justify="right")
    table.add_column("unit")
    for state, value in zip(design.states, design.gain, strict=True):
        table.add_row(state, num(value), _UNITS[state])
    console.print(table)
    console.print(poles_table("Closed-loop poles", design.closed_loop_poles))


@design_app.command()
@with_option_groups
def place(
    source: Source,
    poles: Annotated[str, typer.Option("--poles", help='Closed-loop poles in rad/s, one per '
                                       'state, e.g. "-15,-25+25j,-25-25j,-300".')],
    linearization: Linearization,
    as_json: JsonOption = False,
) -> None:
    """Pole placement: the gain that puts SOURCE's closed-loop poles at --poles."""
    from phact.analysis.linear.state_feedback import place_design

    with user_errors():
        wanted = _numbers(poles, "--poles", complex_ok=True)
    _design_and_report(source, linearization, as_json, {"poles": ("--poles", poles)},
                       lambda lp, spool: place_design(lp, wanted, spool_dynamics=spool))


@design_app.command()
@with_option_groups
def lqr(
    source: Source,
    q: Annotated[str, typer.Option("--q", help='State weights, the diagonal of Q in SI '
                                   '(1/m^2, s^2/m^2, 1/Pa^2, 1/m^2), e.g. "1e4,1,0,0".')],
    r: Annotated[str, typer.Option("--r", help='Weight on the current, 1/A^2, e.g. "1e4".')],
    linearization: Linearization,
    as_json: JsonOption = False,
) -> None:
    """LQR: the gain that minimizes the integral of x' Q x + R I^2 on SOURCE's linear model."""
    from phact.analysis.linear.state_feedback import lqr_design

    with user_errors():
        weights = _numbers(q, "--q", complex_ok=False)
        (weight,) = _numbers(r, "--r", complex_ok=False)[:1]
    _design_and_report(source, linearization, as_json, {"q": ("--q", q), "r": ("--r", r)},
                       lambda lp, spool: lqr_design(lp, weights, weight, spool_dynamics=spool))
