"""The ``phact fit-frf`` command: G_o, B_o (and C_1) of eq. 4.7 or 4.6 fitted to measured v/I.

The data are read by :mod:`phact.analysis.linear.frf_data`, the known A_p, M_T, C_air (and T) come
from a SOURCE (:mod:`phact.cli.source`), the fit is :mod:`phact.analysis.linear.frf_fit`'s.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.table import Table

from phact.cli.common import (
    app,
    check_outputs,
    fmt,
    num,
    print_json,
    si_and_thesis,
    stdout_console,
    unit_text,
    user_errors,
)
from phact.cli.options import JsonOption, plot_option
from phact.cli.source import (
    SOURCE_HELP,
    CaseOption,
    DampingVelocityOption,
    PressureOption,
    VelocityOption,
    poles_table,
    resolve,
)

if TYPE_CHECKING:
    from phact.analysis.linear.frf_fit import FrequencyResponseFit
    from phact.parameters import LinearParameters

__all__ = ["fit_frf"]

_FITTED = {  # name -> (symbol, SI unit, thesis unit)
    "flow_gain": ("G_o", "m**5/(s*A)", "ft**5/(s*mA)"),
    "damping": ("B_o", "N*s/m", "lbf*s/ft"),
    "leakage": ("C_1", "m**5/(N*s)", "ft**5/(lbf*s)"),
}
_KNOWN = {  # name -> (symbol, SI unit, thesis unit)
    "piston_area": ("A_p", "m**2", "ft**2"),
    "total_mass": ("M_T", "kg", "slug"),
    "air_compliance": ("C_air", "m**5/N", "ft**5/lbf"),
    "spool_time_constant": ("T", "s", "s"),
}


def _fit_table(fit: FrequencyResponseFit, lp: LinearParameters) -> Table:
    """The fitted G_o, B_o, C_1 (± one standard error) and the known values, SI and thesis."""
    from phact.units import convert

    table = Table(title=f"Fitted eq. {'4.6' if fit.order == 3 else '4.7'} ({fit.points} points)")
    for column in ("coefficient", "SI (± std)", "thesis units (± std)", "source's value"):
        table.add_column(column, justify="left" if column == "coefficient" else "right")
    for name, (symbol, si_unit, thesis_unit) in _FITTED.items():
        value, std = getattr(fit, name), getattr(fit, f"{name}_std")
        to = convert(1.0, si_unit, thesis_unit)
        status = "fitted" if name in fit.free_parameters else "held at 0"
        table.add_row(
            f"{symbol} ({status})", f"{num(value)} ± {num(std, 2)} {unit_text(si_unit)}",
            f"{num(value * to)} ± {num(std * to, 2)} {unit_text(thesis_unit)}",
            f"{num(getattr(lp, name) * to)} {unit_text(thesis_unit)}",
        )
    table.add_section()
    for name, (symbol, si_unit, thesis_unit) in _KNOWN.items():
        value = getattr(fit, name)
        if value is not None:
            si, thesis = si_and_thesis(value, si_unit, thesis_unit)
            table.add_row(f"{symbol} (known)", si, "" if si_unit == thesis_unit else thesis, "")
    return table


FitPlot = plot_option("the data and the fitted model on a Bode plot")


@app.command("fit-frf")
def fit_frf(
    data: Annotated[
        Path, typer.Argument(help="Frequency-response CSV: frequency [Hz], magnitude [m/s/A], "
                             "phase [deg] (or real/imag columns; units in brackets).",
                             show_default=False),
    ],
    source: Annotated[
        str, typer.Option("--source", help="Where A_p, M_T, C_air (and T) come from: "
                          + SOURCE_HELP),
    ] = "thesis1983_linear",
    case: CaseOption = None,
    spool: Annotated[
        bool, typer.Option("--spool/--no-spool", help="Fit eq. 4.6 (spool lag T from the "
                           "source) instead of eq. 4.7, as the thesis fitted.")
    ] = False,
    fit_leakage: Annotated[
        bool, typer.Option("--fit-leakage", help="Also fit C_1 (default: C_1 = 0, as Table 4-I).")
    ] = False,
    pressure: PressureOption = None,
    damping_velocity: DampingVelocityOption = None,
    velocity: VelocityOption = None,
    plot: FitPlot = None,
    as_json: JsonOption = False,
) -> None:
    """Fit G_o, B_o (and C_1) of eq. 4.7 (or 4.6) to a measured v/I frequency response."""
    from phact.analysis.linear.frf_data import read_frequency_response
    from phact.analysis.linear.frf_fit import fit_velocity_response

    with user_errors():
        check_outputs(("--plot", plot))
        measured = read_frequency_response(data)
        found = resolve(source, case, pressure, damping_velocity, velocity)
        lp = found.parameters
        fit = fit_velocity_response(
            measured, piston_area=lp.piston_area, total_mass=lp.total_mass,
            air_compliance=lp.air_compliance,
            spool_time_constant=lp.spool_time_constant if spool else None,
            fit_leakage=fit_leakage,
        )
        if plot is not None:
            from phact.report.linear_plots import plot_fit

            plot_fit(plot, f"fit of eq. {'4.6' if spool else '4.7'} to {data.name}", fit,
                     measured)
    if as_json:
        print_json(fit.as_dict())
        return
    console = stdout_console()
    console.print(f"Data: {data} ({measured.frequency.size} points, "
                  f"{fmt(measured.frequency[0])}-{fmt(measured.frequency[-1])} Hz)")
    console.print(f"Known values from {found.description}")
    console.print(_fit_table(fit, lp))
    console.print(poles_table("Fitted open-loop poles", fit.poles))
    omega = fit.natural_frequency
    console.print(f"Natural frequency ω_n = {fmt(omega)} rad/s = "
                  f"{fmt(omega / (2 * math.pi))} Hz; damping ratio ζ = {fmt(fit.damping_ratio)}")
    console.print(f"rms relative error of the fit: {fit.rms_relative_error:.3g}")
    if plot is not None:
        console.print(f"Plot: {plot}")
