"""The ``phact zwidth`` command: the passive region (Z-width) of the impedance law on SOURCE.

The inner force loop K_aK_F of eq. 5.11 closed around SOURCE's port, the outer stiffness and
damping law continuous and sampled at ``--rate`` with a zero-order hold and one sample of
computation delay (:mod:`phact.analysis.linear.passivity`). The port is the linear model of
eqs. 4.3-4.5 (:mod:`phact.cli.source`) where it describes SOURCE's parts, else the compiled
system's own, linearized numerically at rest
(:func:`phact.experiments.chapter6.merit.numerical_port`): an actuator set with a line or
another valve (``thesis1983_rig``), which ``linearize`` refuses, still has a Z-width.
"""

from __future__ import annotations

import math
from typing import Annotated

import numpy as np
import typer
from rich.table import Table

from phact.cli.common import (
    app,
    check_outputs,
    options_named,
    print_json,
    stdout_console,
    user_errors,
)
from phact.cli.options import JsonOption, plot_option, with_option_groups
from phact.cli.source import Linearization, Source, plot_title, source_lines
from phact.errors import ParameterError

__all__ = ["zwidth"]

_POINTS = 13
_COLUMNS = 8
MODELS = ("auto", "linear", "compiled")
"""``--model``: auto is the linear model where it describes SOURCE's parts, else compiled."""
# The options that say how to linearize: the compiled port is taken at rest, at the null
# pressure, with the set's own spool, so they have no meaning there.
_LINEAR_ONLY = ("--case", "--pressure", "--damping-velocity", "--velocity", "--no-spool")


def _rate_hz(text: str) -> float:
    from phact.units import parse_quantity

    try:
        value = float(text)
    except ValueError:
        value = parse_quantity(text, "1/[time]", "--rate")
    if not np.isfinite(value) or value <= 0.0:
        raise ParameterError("--rate", text, 'must be a sample rate > 0, e.g. "1 kHz"')
    return value


def _force_gain(text: str | None, found) -> float:
    from phact.units import parse_quantity

    if text is not None:
        return parse_quantity(text, "[current]/[force]", "--force-gain")
    if found.gains is not None and found.gains.force > 0.0:
        return found.gains.force
    raise ParameterError(
        "--force-gain", None,
        'is needed: SOURCE has no force loop; give the inner loop\'s K_aK_F, e.g. "2e-6 A/N"',
    )


def _wants_compiled(source: str, model: str) -> bool:
    """Whether the port comes from the compiled system (``--model``, auto: the linear model
    where the source is an actuator set whose parts it describes, or not an actuator set)."""
    from phact.analysis.linear.source import source_kind
    from phact.parameters import load_parameter_set

    if model not in MODELS:
        raise ParameterError("--model", model, "must be " + ", ".join(MODELS))
    if model == "linear":
        return False
    kind = source_kind(source)
    if kind != "actuator":
        if model == "compiled":
            raise ParameterError(
                "--model", model,
                f"compiled applies to an actuator parameter set; {source} is "
                + ("a linear set" if kind == "linear" else "a scenario")
                + ": leave --model out",
            )
        return False
    return model == "compiled" or not load_parameter_set(source).thesis_parts


class _Compiled:
    """The compiled system's port of an actuator set, as ``phact zwidth`` reports it."""

    def __init__(self, source: str, force_gain: str | None, given: dict[str, bool]) -> None:
        from phact.analysis.linear.linearize import linearize
        from phact.experiments.chapter6.merit import numerical_port
        from phact.parameters import load_parameter_set, load_payload
        from phact.units import parse_quantity

        for option, present in given.items():
            if present:
                raise ParameterError(
                    option, None,
                    "applies to the linear model; the compiled system's port is taken at "
                    "rest, chambers at the null pressure 0.8 P_s, with the set's own spool "
                    "(leave it out, or give --model linear on a set the linear model "
                    "describes)",
                )
        if force_gain is None:
            raise ParameterError(
                "--force-gain", None,
                "is needed: an actuator set has no force loop; give the inner loop's K_aK_F, "
                'e.g. "0.1 mA/lbf"',
            )
        actuator = load_parameter_set(source)
        payload = load_payload(source)
        self.mass = 0.0 if payload is None else payload.mass
        self.gain = parse_quantity(force_gain, "[current]/[force]", "--force-gain")
        self.port = numerical_port(actuator, self.gain, self.mass)
        # The grid about the same scales as the linear model's (the air spring A_p^2/C_air and
        # B_o of the set with the thesis's parts), so both models map the same (K, B).
        self.scales = linearize(actuator.with_thesis_parts(), payload)
        parts = ("its own parts" if actuator.thesis_parts
                 else "parts the linear model does not describe")
        self.description = (
            f"actuator set {source} ({parts}), carrying {self.mass:.4g} kg: the compiled "
            "system's port, linearized numerically at rest (friction removed, chambers at "
            "0.8 P_s)"
        )
        self.lines = [f"Source: {self.description}",
                      "Model: compiled system (numerical Jacobian), not the linear model of "
                      "eqs. 4.3-4.5"]


def _map_table(label: str, zw) -> Table:
    """Passive (x) or not (.) at each stiffness (rows) and damping (columns), narrow enough
    for an 80-column terminal: no vertical rules, numbers never cut (the values in full are
    in --json)."""
    from rich import box

    table = Table(title=f"Z-width, {label} (x: passive)", box=box.SIMPLE_HEAD,
                  pad_edge=False, show_edge=False)
    table.add_column("K [N/m]", justify="right", no_wrap=True)
    for b in zw.damping:
        # "4.1e+02" written "4.1e2": nine columns of dampings then fit 80 columns.
        label = f"{b:.2g}".replace("e+0", "e").replace("e+", "e")
        table.add_column(label, justify="center", no_wrap=True)
    for k, row in zip(zw.stiffness, zw.passive, strict=True):
        table.add_row(f"{k:.3g}", *("x" if p else "." for p in row))
    table.caption = "columns: damping B [N s/m]"
    return table


ZWidthPlot = plot_option("both maps")


@app.command()
@with_option_groups
def zwidth(
    source: Source,
    rate: Annotated[
        str, typer.Option("--rate", help='Sample rate of the outer law, e.g. "1 kHz".')
    ] = "1 kHz",
    force_gain: Annotated[
        str | None, typer.Option("--force-gain", help="Inner force-loop gain K_aK_F, e.g. "
                                 '"2e-6 A/N" (default: the source\'s).')
    ] = None,
    *,
    linearization: Linearization,
    model: Annotated[
        str, typer.Option("--model", help="The port's model: linear (eqs. 4.3-4.5), compiled "
                          "(the compiled system linearized numerically; an actuator set only) "
                          "or auto (linear where it describes the set's parts).")
    ] = "auto",
    plot: ZWidthPlot = None,
    as_json: JsonOption = False,
) -> None:
    """The Z-width of SOURCE: stiffness and damping rendered passively, continuous and sampled."""
    from phact.analysis.linear.passivity import actuator_port, least_resistance, z_width

    spool = linearization.spool
    named = {"force_gain": ("--force-gain", force_gain), "period": ("--rate", rate)}
    with user_errors(), options_named(named):
        check_outputs(("--plot", plot))
        hz = _rate_hz(rate)
        if _wants_compiled(source, model):
            asked = linearization
            given = dict(zip(_LINEAR_ONLY, (asked.case is not None, asked.pressure is not None,
                                            asked.damping_velocity is not None,
                                            asked.velocity is not None, not spool), strict=True))
            compiled = _Compiled(source, force_gain, given)
            port, gain, lp = compiled.port, compiled.gain, compiled.scales
            description, lines, used = compiled.description, compiled.lines, "compiled"
            title = f"Z-width: {source} (compiled system)"
        else:
            found = linearization.resolve(source)
            lp = found.parameters
            gain = _force_gain(force_gain, found)
            port = actuator_port(lp, gain, spool_dynamics=spool)
            description, lines, used = found.description, source_lines(found, spool), "linear"
            lines = [*lines, "Model: the linear model of eqs. 4.3-4.5"]
            title = plot_title("Z-width", source, found)
        # Grids about the actuator's own scales: its air spring A_p^2/C_air and damping B_o.
        stiffness = lp.air_stiffness * np.logspace(-2, 3, _POINTS)
        damping = np.concatenate([[0.0], max(lp.damping, 1.0) * np.logspace(-1, 3, _COLUMNS)])
        maps = [("continuous", z_width(port, stiffness, damping)),
                (f"sampled {hz:g} Hz, ZOH, 1 sample delay",
                 z_width(port, stiffness, damping, 1.0 / hz, 1))]
        if plot is not None:
            from phact.report.zwidth_plots import plot_z_width

            plot_z_width(plot, title, maps)
        # The force-controlled port (K = B = 0): where it is least resistive, and whether it
        # is active there (a negative Re Z, which no outer K, B >= 0 can cure at that band).
        resistance, omega = least_resistance(port)
    force_port = {"least_resistance": resistance, "frequency": omega / (2.0 * math.pi)}
    if as_json:
        print_json({
            "source": description, "model": used, "spool_dynamics": spool,
            "force_gain": gain, "rate": hz, "continuous": maps[0][1].as_dict(),
            "sampled": maps[1][1].as_dict(), "force_controlled_port": force_port,
            "plot": None if plot is None else str(plot),
        })
        return
    console = stdout_console()
    for line in lines:
        console.print(line)
    console.print(f"Inner force loop K_aK_F = {gain:g} A/N")
    console.print(f"Force-controlled port (K = B = 0): least Re Z_p = {resistance:.4g} N s/m "
                  f"at {force_port['frequency']:.4g} Hz" + (" (active there)" if resistance < 0.0
                                                            else ""))
    for label, zw in maps:
        console.print(_map_table(label, zw))
        if zw.passive.any():
            console.print(f"Largest passive stiffness, {label}: {zw.largest_stiffness():.4g} N/m")
        else:
            console.print(f"Largest passive stiffness, {label}: none (no (K, B) of the grid is "
                          "passive)")
    if plot is not None:
        console.print(f"Plot: {plot}")
