"""The ``phact`` commands of chapter 4's linear model: ``linearize``, ``bode`` and ``rlocus``.

Each resolves its SOURCE (:mod:`phact.cli.source`) to the linear model of eqs. 4.3-4.5 and
prints what the library computes of it: the state space and poles, the frequency response
(:mod:`phact.analysis.linear.frequency_response`), or a loop's root locus and exact critical gain
(:mod:`phact.analysis.linear.stability`, :mod:`phact.analysis.linear.root_locus`).
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Sequence
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import numpy as np
import typer
from rich.table import Table

from phact.cli.common import (
    app,
    check_outputs,
    fmt,
    in_unit,
    num,
    print_json,
    si_and_thesis,
    stdout_console,
    unit_text,
    user_errors,
)
from phact.cli.options import JsonOption, OptionGroup, plot_option, with_option_groups
from phact.cli.source import Linearization, Source, plot_title, poles_table, source_lines
from phact.errors import ParameterError
from phact.model.feedback_loops import LOOP_INFO, LOOPS, Gains
from phact.validation import non_negative

if TYPE_CHECKING:
    from phact.analysis.linear.root_locus import LocusTable
    from phact.analysis.linear.source import LinearSource
    from phact.analysis.linear.stability import StabilityLimit
    from phact.parameters import LinearParameters
    from phact.parameters.reference import ReferenceVariables

__all__ = ["bode", "linearize_command", "rlocus"]


def _pairs(values: Sequence[complex] | np.ndarray) -> list[list[float]]:
    """Complex numbers as [re, im] pairs for JSON, sorted by real then imaginary part."""
    return [[float(p.real), float(p.imag)] for p in np.sort_complex(np.asarray(values, complex))]


# ----- phact linearize --------------------------------------------------------------------------

_COEFFICIENT_ORDER = ("flow_gain", "damping", "leakage", "air_compliance", "total_mass",
                      "spool_time_constant", "spool_gain", "piston_area", "actuator_mass",
                      "payload_mass", "payload_damping")


def _coefficient_table(lp: LinearParameters) -> Table:
    from phact.parameters.linear import LINEAR_FIELDS

    specs = {spec.name: (spec.symbol, spec.si_unit, spec.thesis_unit) for spec in LINEAR_FIELDS}
    specs["total_mass"] = ("M_T", "kg", "slug")
    table = Table(title=f"Linear model coefficients (eqs. 4.3-4.5): {lp.name}")
    table.add_column("coefficient")
    table.add_column("symbol")
    table.add_column("SI", justify="right")
    table.add_column("thesis units", justify="right")
    for name in _COEFFICIENT_ORDER:
        symbol, si_unit, thesis_unit = specs[name]
        si, thesis = si_and_thesis(getattr(lp, name), si_unit, thesis_unit)
        table.add_row(name, symbol, si, "" if si_unit == thesis_unit else thesis)
    return table


def _matrix_table(title: str, matrix: np.ndarray, rows: Sequence[str],
                  columns: Sequence[str]) -> Table:
    table = Table(title=title)
    table.add_column("")
    for column in columns:
        table.add_column(column, justify="right")
    for name, row in zip(rows, np.atleast_2d(matrix), strict=True):
        table.add_row(name, *(num(value) for value in row))
    return table


def _gains_table(gains: Gains) -> Table:
    table = Table(title="Feedback gains of the source (eq. B.1)")
    for column in ("gain", "SI", "thesis units"):
        table.add_column(column)
    for loop in LOOPS:
        info = LOOP_INFO[loop]
        table.add_row(info.symbol, *si_and_thesis(gains.of(loop), info.si_unit, info.thesis_unit))
    return table


@app.command("linearize")
@with_option_groups
def linearize_command(
    source: Source,
    linearization: Linearization,
    as_json: JsonOption = False,
) -> None:
    """The linear model (eqs. 4.3-4.5) of SOURCE: coefficients, A, B, C, D and poles."""
    from phact.analysis.linear.stability import is_stable
    from phact.model.linear import closed_loop, open_loop

    spool = linearization.spool
    with user_errors():
        found = linearization.resolve(source)
        lp = found.parameters
        plant = open_loop(lp, spool_dynamics=spool, with_position=True)
        poles = np.asarray(plant.poles(), complex)
        closed = None
        if found.gains is not None:
            g = found.gains
            loop = closed_loop(lp, g.position, g.velocity, g.force, spool_dynamics=spool)
            closed_poles = np.asarray(loop.poles(), complex)
            closed = {"gains": g.as_dict(), "poles": _pairs(closed_poles),
                      "stable": is_stable(closed_poles)}
    states, inputs, outputs = (list(plant.state_labels), list(plant.input_labels),
                               list(plant.output_labels))
    if as_json:
        print_json({
            "source": found.description,
            "spool_dynamics": spool,
            "parameters": lp.as_dict() | {"total_mass": lp.total_mass},
            "operating_point": lp.operating_point,
            "states": states, "inputs": inputs, "outputs": outputs,
            "A": plant.A.tolist(), "B": plant.B.tolist(), "C": plant.C.tolist(),
            "D": plant.D.tolist(),
            "poles": _pairs(poles),
            "closed_loop": closed,
        })
        return
    console = stdout_console()
    for line in source_lines(found, spool):
        console.print(line)
    console.print(_coefficient_table(lp))
    units = "states x [m], v [m/s], P_pl [Pa], z [m]; inputs I [A], F_ext [N]; outputs SI"
    console.print(f"State space dx/dt = A x + B u, y = C x + D u ({units})")
    console.print(_matrix_table("A", plant.A, states, states))
    console.print(_matrix_table("B", plant.B, states, inputs))
    console.print(_matrix_table("C", plant.C, outputs, states))
    console.print(_matrix_table("D", plant.D, outputs, inputs))
    console.print(poles_table("Open-loop poles", poles))
    if closed is not None:
        console.print(_gains_table(found.gains))
        verdict = "stable" if closed["stable"] else "UNSTABLE"
        console.print(poles_table(f"Closed-loop poles: {verdict}", closed_poles))


# ----- phact bode -------------------------------------------------------------------------------


class BodeOutput(StrEnum):
    """Outputs of the open-loop model."""

    velocity = "velocity"
    position = "position"
    sensor_force = "sensor_force"


class BodeInput(StrEnum):
    """Inputs of the open-loop model."""

    current = "current"
    external_force = "external_force"


def _frequency_hz(text: str, option: str) -> float:
    """A frequency option in Hz: "0.5 Hz", "3 rad/s" (angular: divided by 2 pi) or a bare
    number (Hz). ParameterError naming ``option`` unless finite and > 0."""
    from phact.units import parse_quantity, ureg

    try:
        value = float(text)
    except ValueError:
        value = parse_quantity(text, "1/[time]", option)
        # pint counts rad/s as 1/s, like Hz: a unit built on radians is angular.
        # parse_quantity checked the unit: pint reads the text again in well under a second.
        if dict(ureg.Quantity(text).to_root_units().unit_items()).get("radian", 0) == 1:
            value /= 2.0 * math.pi
    if not math.isfinite(value) or value <= 0.0:
        raise ParameterError(option, text, 'must be a frequency > 0, e.g. "0.5 Hz"')
    return value


def _bode_table(title: str, frequency, magnitude, phase, si_unit: str, thesis_unit: str) -> Table:
    from phact.units import convert

    factor = convert(1.0, si_unit, thesis_unit)
    table = Table(title=title)
    for column in ("f [Hz]", "ω [rad/s]", f"|H| [{unit_text(si_unit)}]",
                   f"|H| [{unit_text(thesis_unit)}]", f"|H| [dB re 1 {unit_text(si_unit)}]",
                   "phase [deg]"):
        table.add_column(column, justify="right")
    for f, m, p in zip(frequency, magnitude, phase, strict=True):
        table.add_row(fmt(f), fmt(2 * math.pi * f), fmt(m), fmt(m * factor),
                      f"{20 * math.log10(m):.2f}", f"{p:.1f}")
    return table


BodePlot = plot_option("the magnitude and phase")


@app.command()
@with_option_groups
def bode(
    source: Source,
    output: Annotated[
        BodeOutput, typer.Option("--output", help="Output of the open-loop model.")
    ] = BodeOutput.velocity,
    input_: Annotated[
        BodeInput, typer.Option("--input", help="Input of the open-loop model.")
    ] = BodeInput.current,
    fmin: Annotated[
        str, typer.Option("--fmin", help='Lowest frequency, e.g. "0.5 Hz" (a bare number: Hz).')
    ] = "0.5 Hz",
    fmax: Annotated[
        str, typer.Option("--fmax", help='Highest frequency, e.g. "50 Hz".')
    ] = "50 Hz",
    points: Annotated[
        int, typer.Option("--points", min=2, help="Log-spaced frequencies in the table.")
    ] = 12,
    data: Annotated[
        Path | None,
        typer.Option("--data", help="A measured v/I frequency-response CSV to compare and "
                     "overlay: frequency [Hz], magnitude [m/s/A], phase [deg]."),
    ] = None,
    *,
    linearization: Linearization,
    plot: BodePlot = None,
    as_json: JsonOption = False,
) -> None:
    """Bode magnitude and phase of the open-loop linear model of SOURCE, one output per input."""
    from phact.analysis.linear.frequency_response import (
        compare_with_data,
        response_table,
        response_units,
        unwrapped_phase_deg,
    )
    from phact.model.linear import open_loop

    out_name, in_name, spool = output.value, input_.value, linearization.spool
    si_unit, thesis_unit = response_units(out_name, in_name)
    with user_errors():
        check_outputs(("--plot", plot))
        low, high = _frequency_hz(fmin, "--fmin"), _frequency_hz(fmax, "--fmax")
        if not low < high:
            raise ParameterError("--fmax", fmax, f"must be above --fmin ({fmin})")
        measured = None
        if data is not None:
            if (out_name, in_name) != ("velocity", "current"):
                raise ParameterError(
                    "--data", str(data),
                    "holds a velocity-per-current response (v/I); use it with --output "
                    "velocity --input current",
                )
            from phact.analysis.linear.frf_data import read_frequency_response

            measured = read_frequency_response(data)
        found = linearization.resolve(source)
        plant = open_loop(found.parameters, spool_dynamics=spool, with_position=True)
        system = plant[[out_name], [in_name]]
        frequency, magnitude, phase = response_table(system, low, high, points)
        comparison = None if measured is None else compare_with_data(system, measured)
        if plot is not None:
            from phact.report.linear_plots import plot_model_response

            plot_model_response(plot, plot_title(f"{out_name}/{in_name}", source, found),
                                system, low, high, si_unit, thesis_unit, measured)
    if as_json:
        data_doc = None
        if measured is not None:
            data_doc = {
                "path": str(data), "frequency_hz": measured.frequency.tolist(),
                "magnitude": measured.magnitude().tolist(),
                "phase_deg": measured.phase_deg().tolist(),
                "model_magnitude": np.abs(comparison.model).tolist(),
                "model_phase_deg": unwrapped_phase_deg(comparison.model).tolist(),
                "rms_relative_difference": comparison.rms_relative_difference,
            }
        print_json({
            "source": found.description, "operating_point": found.parameters.operating_point,
            "spool_dynamics": spool, "output": out_name, "input": in_name, "unit": si_unit,
            "frequency_hz": frequency.tolist(), "magnitude": magnitude.tolist(),
            "magnitude_db": (20.0 * np.log10(magnitude)).tolist(), "phase_deg": phase.tolist(),
            "data": data_doc, "plot": None if plot is None else str(plot),
        })
        return
    console = stdout_console()
    for line in source_lines(found, spool):
        console.print(line)
    console.print(_bode_table(f"Bode: {out_name} per {in_name}", frequency, magnitude, phase,
                              si_unit, thesis_unit))
    if measured is not None:
        console.print(f"Data {data}: {measured.frequency.size} points, "
                      f"{fmt(measured.frequency[0])}-{fmt(measured.frequency[-1])} Hz; "
                      "rms relative difference of the model: "
                      f"{comparison.rms_relative_difference:.3g}")
    if plot is not None:
        console.print(f"Plot: {plot}")


# ----- phact rlocus -----------------------------------------------------------------------------

class Loop(StrEnum):
    """The loop whose gain the root locus moves."""

    position = "position"
    velocity = "velocity"
    force = "force"


_GAIN_OPTIONS = {  # loop -> (dimensionless option, dimensional option)
    "position": ("--kx", "--position-gain"),
    "velocity": ("--kv", "--velocity-gain"),
    "force": ("--kf", "--force-gain"),
}


def _parameter(option: str) -> str:
    """The name of an option's parameter: ``--position-gain``, ``position_gain``."""
    return option.lstrip("-").replace("-", "_")


class LoopGainOptions(OptionGroup):
    """The gain of each loop of eq. B.1 as ``rlocus`` takes it: dimensionless (``--kx``,
    ``--kv``, ``--kf``) or with its unit (``--position-gain`` ...), two options per loop
    written from its :data:`LOOP_INFO`."""

    def __init__(self, **given: float | str | None) -> None:
        self._given = given

    @classmethod
    def parameters(cls) -> list[inspect.Parameter]:
        """Per loop of :data:`LOOPS`, its dimensionless gain, then its gain with a unit."""
        laid_out = []
        for loop in LOOPS:
            info = LOOP_INFO[loop]
            ratio_option, gain_option = _GAIN_OPTIONS[loop]
            measure = info.reference_text.rsplit(" [", 1)[0]  # "A_p P* [N]": A_p P*
            for option, kind, text in (
                (ratio_option, float | None,
                 f"Dimensionless {loop} gain {info.dimensionless} = K {measure}/I*."),
                (gain_option, str | None, f'{loop.capitalize()} gain, e.g. "{info.example}".'),
            ):
                laid_out.append(inspect.Parameter(
                    _parameter(option), inspect.Parameter.KEYWORD_ONLY, default=None,
                    annotation=Annotated[kind, typer.Option(option, help=text)]))
        return laid_out

    def of(self, loop: str) -> tuple[float | None, str | None]:
        """``loop``'s (dimensionless gain, gain as written) as given; None where not given."""
        ratio_option, gain_option = _GAIN_OPTIONS[loop]
        return self._given[_parameter(ratio_option)], self._given[_parameter(gain_option)]


def _option_gain(
    loop: str, ratio: float | None, text: str | None, default: float,
    references: ReferenceVariables,
) -> float:
    """A loop's gain [SI] from its dimensionless or dimensional option, else ``default``."""
    from phact.model.feedback_loops import unit_gain
    from phact.units import parse_quantity

    info = LOOP_INFO[loop]
    ratio_option, gain_option = _GAIN_OPTIONS[loop]
    if ratio is not None and text is not None:
        raise ParameterError(ratio_option, ratio, f"is given together with {gain_option}; give one")
    if ratio is not None:
        non_negative(
            ratio_option, ratio,
            f"must be a finite gain >= 0 (dimensionless {info.dimensionless}); a negative "
            "gain is positive feedback",
        )
        return ratio * unit_gain(references, loop)
    if text is not None:
        try:
            value = parse_quantity(text, info.dimension, gain_option)
        except ParameterError as exc:
            problem = exc.allowed.split("; must be")[0]
            raise ParameterError(
                gain_option, text, f'{problem}; must be a {loop} gain such as '
                f'"{info.example}" ({info.si_unit} in SI)',
            ) from exc
        if value < 0.0:
            raise ParameterError(
                gain_option, text,
                f'must be a gain >= 0, e.g. "{info.example}"; a negative gain is positive '
                "feedback",
            )
        return value
    return default


def _critical_rows(
    limit: StabilityLimit, loop: str, unit_gain: float
) -> list[tuple[str, str, str, str]]:
    info = LOOP_INFO[loop]
    rows = []
    for name, value in (("critical gain", limit.gain), ("stable from", limit.stable_from)):
        if math.isfinite(value):
            si, thesis = si_and_thesis(value, info.si_unit, info.thesis_unit)
            rows.append((name, si, thesis, num(value / unit_gain)))
        else:
            rows.append((name, "none (∞)", "none (∞)", "∞"))
    w = limit.frequency
    if math.isfinite(w):
        rows.append(("crossing frequency", f"{fmt(w)} rad/s", f"{fmt(w / (2 * math.pi))} Hz",
                     ""))
    else:
        rows.append(("crossing frequency", "—", "—", ""))
    return rows


def _pole_text(poles: Sequence[complex] | np.ndarray) -> str:
    """Poles written compactly, a conjugate pair as ``a ± bj``."""
    poles = np.sort_complex(np.asarray(poles, complex))
    scale = max(1.0, float(np.max(np.abs(poles)))) if poles.size else 1.0
    parts = []
    for p in poles:
        # Rounding noise of the eigenvalue solver is written as an exact 0.
        real = 0.0 if abs(p.real) <= 1e-12 * scale else p.real
        if abs(p.imag) <= 1e-9 * scale:
            parts.append(num(real))
        elif p.imag > 0:
            parts.append(f"{num(real)} ± {num(p.imag)}j")
    return ", ".join(parts)


def _print_locus(found: LinearSource, spool: bool, name: str, gains: Gains,
                 references: ReferenceVariables, reference_note: str, table: LocusTable,
                 unit_gain: float, design: float) -> None:
    from phact.units import convert

    info, limit = LOOP_INFO[name], table.limit
    console = stdout_console()
    for line in source_lines(found, spool):
        console.print(line)
    fixed = ", ".join(
        f"{LOOP_INFO[o].symbol} = {fmt(gains.of(o))} {unit_text(LOOP_INFO[o].si_unit)}"
        for o in LOOPS if o != name
    )
    console.print(f"Moving {info.symbol} of the {name} loop; the others closed at {fixed}")
    measure = getattr(references, info.reference)
    console.print(f"{info.dimensionless} = {info.symbol} {info.reference_text.split()[0]}/I* "
                  f"with {info.reference_text} = {fmt(measure)}, I* [A] = "
                  f"{fmt(references.current)}: the reference variables of {reference_note}")
    critical = Table(title=f"Stability limit of the {name} loop (exact, on the imaginary axis)")
    for column in ("", "SI", "thesis units", info.dimensionless):
        critical.add_column(column, justify="right")
    for row in _critical_rows(limit, name, unit_gain):
        critical.add_row(*row)
    console.print(critical)
    if not limit.finite:
        console.print("No finite gain destabilizes this loop." if limit.stable_from == 0.0
                      else "No gain stabilizes this loop.")
    if table.marginal:
        console.print(f"{table.marginal} pole(s) at the origin that no {name} gain moves "
                      "(left out of the stability verdict).")
    along = Table(title="Closed-loop poles along the locus")
    for column in (f"{info.symbol} [{unit_text(info.si_unit)}]",
                   f"[{unit_text(info.thesis_unit)}]", info.dimensionless, "poles [rad/s]",
                   "stability"):
        along.add_column(column, justify="right")
    for g, poles, verdict in zip(table.gains, table.poles, table.verdicts, strict=True):
        label = " (critical)" if limit.finite and g == limit.gain else (
            " (design)" if g == design and design > 0 else "")
        along.add_row(fmt(g), fmt(convert(g, info.si_unit, info.thesis_unit)),
                      fmt(g / unit_gain) + label, _pole_text(poles), verdict)
    console.print(along)


LocusPlot = plot_option("the locus in the complex plane")


@app.command()
@with_option_groups
def rlocus(
    source: Source,
    loop: Annotated[
        Loop, typer.Option("--loop", help="The loop whose gain the locus moves.")
    ] = Loop.position,
    *,
    gain_options: LoopGainOptions,
    linearization: Linearization,
    plot: LocusPlot = None,
    as_json: JsonOption = False,
) -> None:
    """Root locus of one loop of SOURCE (eq. B.1), the others closed, and its critical gain.

    The critical gain is exact (solved on the imaginary axis, not read off the locus).
    Gains default to the scenario's (a scenario source), else 0; the gain given for the moved
    loop itself is the design gain, whose poles are listed and marked.
    """
    from phact.analysis.linear.root_locus import locus_table
    from phact.analysis.linear.source import source_references
    from phact.model.feedback_loops import unit_gain as unit_gain_of
    from phact.model.linear import loop_transfer_function

    name, spool = loop.value, linearization.spool
    info = LOOP_INFO[name]
    with user_errors():
        check_outputs(("--plot", plot))
        found = linearization.resolve(source)
        references, reference_note = source_references(found)
        defaults = found.gains or Gains()
        gains = Gains(**{
            each: _option_gain(each, *gain_options.of(each), defaults.of(each), references)
            for each in LOOPS
        })
        loop_tf = loop_transfer_function(found.parameters, name, spool_dynamics=spool,
                                         **gains.as_dict())
        unit_gain = unit_gain_of(references, name)
        design = gains.of(name)
        table = locus_table(loop_tf, design, unit_gain)
        if plot is not None:
            from phact.report.linear_plots import plot_root_locus

            plot_root_locus(plot, plot_title(f"{name} loop root locus", source, found), loop_tf,
                            table.limit, table.gains, unit_gain, design)
    if not as_json:
        _print_locus(found, spool, name, gains, references, reference_note, table, unit_gain,
                     design)
        if plot is not None:
            stdout_console().print(f"Plot: {plot}")
        return
    limit = table.limit
    print_json({
        "source": found.description, "operating_point": found.parameters.operating_point,
        "spool_dynamics": spool, **limit.as_dict(),
        "crossing_frequency_hz": limit.frequency / (2 * math.pi),
        "gain_unit": info.si_unit,
        "critical_gain_thesis": {"value": in_unit(limit.gain, info.si_unit, info.thesis_unit),
                                 "unit": info.thesis_unit},
        "stable_from_thesis": {"value": in_unit(limit.stable_from, info.si_unit,
                                                info.thesis_unit),
                               "unit": info.thesis_unit},
        f"critical_gain_{info.dimensionless}": limit.gain / unit_gain,
        f"stable_from_{info.dimensionless}": limit.stable_from / unit_gain,
        "gains": gains.as_dict(),
        "design_gain": design,
        "marginal_poles": table.marginal,
        "references": {"from": reference_note, "position": references.position,
                       "velocity": references.velocity, "force": references.force,
                       "current": references.current},
        "loop_transfer_function": {
            "numerator": np.asarray(loop_tf.num[0][0], float).tolist(),
            "denominator": np.asarray(loop_tf.den[0][0], float).tolist(),
        },
        "loci": [{"gain": float(g), "gain_dimensionless": float(g / unit_gain),
                  "poles": _pairs(poles), "stability": verdict}
                 for g, poles, verdict in zip(table.gains, table.poles, table.verdicts,
                                              strict=True)],
        "plot": None if plot is None else str(plot),
    })
