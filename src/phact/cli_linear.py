"""The ``phact`` commands of chapter 4's linear analysis: linearize, bode, rlocus and fit-frf.

They share one resolver, ``_linear_source``, that turns a SOURCE argument (a linear
set with ``kind = "linear"``, an actuator parameter set or a scenario file) into the linear
model's coefficients (eqs. 4.3-4.5), the source's feedback gains (scenarios only) and a line
saying where the coefficients come from. The commands register on :data:`phact.cli.app`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, NamedTuple

import numpy as np
import typer
from rich.console import Console
from rich.table import Table

from phact.cli import _fmt, app, user_errors
from phact.errors import ParameterError
from phact.parameters import THESIS_SET

if TYPE_CHECKING:
    import control
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from phact.analysis.linear.frf_data import FrequencyResponseData
    from phact.analysis.linear.frf_fit import FrequencyResponseFit
    from phact.analysis.linear.linearize import OperatingPoint
    from phact.analysis.linear.stability import StabilityLimit
    from phact.parameters import ActuatorParameters, LinearParameters, Payload
    from phact.parameters.reference import ReferenceVariables

__all__ = [
    "Gains",
    "LinearSource",
    "bode",
    "fit_frf",
    "linearize_command",
    "rlocus",
]


PLOT_POINTS = 400
"""Frequencies (Bode) or gains (root locus) a plot is drawn through."""

# ----- the SOURCE argument and the feedback loops -------------------------------------------------

LOOPS = ("position", "velocity", "force")


@dataclass(frozen=True)
class LoopInfo:
    """How one feedback loop's gain is written: symbols, units and the options that set it."""

    symbol: str
    dimensionless: str
    si_unit: str
    thesis_unit: str
    dimension: str
    ratio_option: str
    gain_option: str
    reference: str
    """The reference variable (Table 3-II) of the loop's measurement: ``position`` x*,
    ``velocity`` v* or ``force`` A_p P*."""
    example: str
    reference_text: str
    """The reference variable's symbol and SI unit, for messages."""


LOOP_INFO = {
    "position": LoopInfo("K_aK_x", "k_x", "A/m", "mA/ft", "[current]/[length]", "--kx",
                         "--position-gain", "position", "37 mA/ft", "x* [m]"),
    "velocity": LoopInfo("K_aK_v", "k_v", "A/(m/s)", "mA/(ft/s)", "[current]*[time]/[length]",
                         "--kv", "--velocity-gain", "velocity", "0.5 mA/(ft/s)", "v* [m/s]"),
    "force": LoopInfo("K_aK_F", "k_f", "A/N", "mA/lbf", "[current]/[force]", "--kf",
                      "--force-gain", "force", "0.1 mA/lbf", "A_p P* [N]"),
}


@dataclass(frozen=True)
class Gains:
    """The feedback gains of eq. B.1, SI: K_aK_x [A/m], K_aK_v [A/(m/s)], K_aK_F [A/N]."""

    position: float = 0.0
    velocity: float = 0.0
    force: float = 0.0

    def of(self, loop: str) -> float:
        """The gain of ``loop`` ("position", "velocity" or "force")."""
        return float(getattr(self, loop))

    def as_dict(self) -> dict[str, float]:
        """``position_gain`` [A/m], ``velocity_gain`` [A/(m/s)], ``force_gain`` [A/N]."""
        return {f"{loop}_gain": self.of(loop) for loop in LOOPS}


class LinearSource(NamedTuple):
    """What a SOURCE argument resolves to.

    ``parameters`` are the SI coefficients; ``gains`` the source's feedback gains (a scenario
    with position feedback) or None; ``description`` says what the source is, in words;
    ``actuator`` is the actuator set behind the coefficients (None for a linear set).
    """

    parameters: LinearParameters
    gains: Gains | None
    description: str
    actuator: ActuatorParameters | None = None


SOURCE_HELP = (
    'A linear set (thesis1983_linear, or a .toml with kind = "linear"), an actuator parameter '
    "set (thesis1983, or a .toml) or a scenario .toml."
)


def _document(source: str) -> dict[str, Any]:
    """The TOML document SOURCE names (a shipped set or a file); ParameterError otherwise."""
    from phact.parameters.files import read_document

    try:
        return read_document(source)[0]
    except ParameterError as exc:
        raise _rekey(exc, "SOURCE", exc.value) from exc


def _source_kind(source: str) -> str:
    """"linear", "scenario" or "actuator": what the SOURCE file holds."""
    document = _document(source)
    if document.get("kind") == "linear":
        return "linear"
    if any(section in document for section in ("actuator", "load", "control")):
        return "scenario"
    return "actuator"


def _rekey(exc: ParameterError, field: str, value: object) -> ParameterError:
    return ParameterError(field, value, exc.allowed)


def _linear_set(source: str, case: str | None) -> LinearSource:
    from phact.parameters import load_linear_parameters

    try:
        lp = load_linear_parameters(source, case)
    except ParameterError as exc:
        if exc.field == "case":
            raise _rekey(exc, "--case", case) from exc
        raise
    chosen = lp.name.rsplit(":", 1)[-1]
    return LinearSource(lp, None, f"linear set {source}, case {chosen}")


def _scenario_parts(source: str) -> tuple[ActuatorParameters, Payload | None, Gains | None]:
    """A scenario's actuator, payload (M_L, b_L) and position/velocity/force feedback gains."""
    from phact.loads import RigidPayload
    from phact.parameters import Payload
    from phact.scenario import load_scenario

    simulation = load_scenario(source).simulation
    load, controller = simulation.load, simulation.controller
    if not isinstance(load, RigidPayload):
        raise ParameterError(
            "SOURCE", source,
            f"the scenario's load is {type(load).__name__}: the linear model (eqs. 4.3-4.5) "
            'needs a moving ram; use a scenario with [load] kind = "mass"',
        )
    payload = Payload(mass=load.mass, damping=load.damping)
    loops = controller.loop_gains
    gains = None if loops is None else Gains(*loops)
    return simulation.actuator, payload, gains


def _operating_point(
    actuator: ActuatorParameters,
    payload: Payload | None,
    pressure: str | None,
    damping_velocity: str | None,
    velocity: str | None,
) -> tuple[OperatingPoint, float | None]:
    """The point to linearize at and the damper's linearization velocity [m/s], from options."""
    from phact.analysis.linear.linearize import OperatingPoint
    from phact.units import parse_quantity

    speed = "[length]/[time]"
    if velocity is not None:
        for option, value, why in (
            ("--pressure", pressure, "a steady velocity sets the chamber pressures itself"),
            ("--damping-velocity", damping_velocity,
             "a moving point's damper is linearized about its own velocity"),
        ):
            if value is not None:
                raise ParameterError(option, value, f"cannot be combined with --velocity: {why}")
        v = parse_quantity(velocity, speed, "--velocity")
        try:
            return OperatingPoint.steady_velocity(actuator, payload, v), None
        except ParameterError as exc:
            raise _rekey(exc, "--velocity", velocity) from exc
    chamber = None if pressure is None else parse_quantity(pressure, "[pressure]", "--pressure")
    about = (
        None if damping_velocity is None
        else parse_quantity(damping_velocity, speed, "--damping-velocity")
    )
    return OperatingPoint.at_rest(actuator, chamber), about


_OPTION_OF_FIELD = {
    "operating_point.pressure_left": "--pressure",
    "operating_point.pressure_right": "--pressure",
    "damping_velocity": "--damping-velocity",
    "velocity": "--velocity",
}


def _linear_source(
    source: str,
    case: str | None = None,
    pressure: str | None = None,
    damping_velocity: str | None = None,
    velocity: str | None = None,
) -> LinearSource:
    """Resolve SOURCE (and the options that say how to linearize it) to a linear model.

    A linear set gives its coefficients as they stand (``case`` picks one, default the
    first). An actuator set (with its ``[payload]``, if any) or a scenario (its actuator,
    its payload's mass and damping, its feedback gains) is linearized by
    :func:`phact.analysis.linear.linearize.linearize` at the centre of the stroke: at rest with both
    chambers at ``pressure`` (absolute, with units, e.g. "100 psi"; default 80 % of supply)
    and the damper taken about ``damping_velocity`` ("0.88 ft/s", eq. 5.7), or at the steady
    ``velocity`` ("0.5 ft/s"). Every problem raises ParameterError naming the option.
    """
    from phact.analysis.linear.linearize import linearize
    from phact.parameters import load_parameter_set, load_payload

    kind = _source_kind(source)
    if kind == "linear":
        for option, value in (("--pressure", pressure), ("--damping-velocity", damping_velocity),
                              ("--velocity", velocity)):
            if value is not None:
                raise ParameterError(
                    option, value,
                    f"applies to an actuator parameter set or a scenario; {source} is a linear "
                    "set, whose coefficients are given, not linearized",
                )
        return _linear_set(source, case)
    if case is not None:
        raise ParameterError(
            "--case", case,
            f'applies to a linear set (kind = "linear"); {source} is '
            + ("a scenario" if kind == "scenario" else "an actuator parameter set"),
        )
    if kind == "scenario":
        actuator, payload, gains = _scenario_parts(source)
        what = f"scenario {source} ({actuator.name})"
    else:
        actuator, payload, gains = load_parameter_set(source), load_payload(source), None
        what = f"actuator set {source}"
    if payload is not None:
        what += f" with a {payload.mass:.4g} kg payload"
    point, about = _operating_point(actuator, payload, pressure, damping_velocity, velocity)
    written = {"--pressure": pressure, "--damping-velocity": damping_velocity,
               "--velocity": velocity}
    try:
        lp = linearize(actuator, payload, point, about)
    except ParameterError as exc:
        option = _OPTION_OF_FIELD.get(exc.field)
        if option is not None and written[option] is not None:
            raise _rekey(exc, option, written[option]) from exc
        raise
    return LinearSource(lp, gains, f"{what}, linearized", actuator)


def _references(source: LinearSource) -> tuple[ReferenceVariables, str]:
    """The reference variables (Table 3-II) that make gains dimensionless, and their origin."""
    from phact.parameters import load_parameter_set
    from phact.parameters.reference import reference_variables

    if source.actuator is not None:
        return reference_variables(source.actuator), source.actuator.name
    note = f"{THESIS_SET} (a linear set has no actuator of its own)"
    return reference_variables(load_parameter_set(THESIS_SET)), note


# ----- shared options and output ---------------------------------------------------------------

Source = Annotated[str, typer.Argument(help=SOURCE_HELP, show_default=False)]
CaseOption = Annotated[
    str | None,
    typer.Option("--case", help="Case of a linear set, e.g. no_damper, damper_1.0, damper_0.63 "
                 "(default: the first)."),
]
PressureOption = Annotated[
    str | None,
    typer.Option("--pressure", help='Chamber pressure (absolute) to linearize at, e.g. "100 psi" '
                 "(default: 80 % of supply)."),
]
DampingVelocityOption = Annotated[
    str | None,
    typer.Option("--damping-velocity", help='Linearize the damper about this velocity '
                 '(eq. 5.7), e.g. "0.88 ft/s" (default: none; at rest the damper adds nothing).'),
]
VelocityOption = Annotated[
    str | None,
    typer.Option("--velocity", help='Linearize at this steady velocity (a static operating '
                 'point), e.g. "0.5 ft/s".'),
]
SpoolOption = Annotated[
    bool, typer.Option("--spool/--no-spool", help="Include the spool lag T (eq. 4.5).")
]
JsonOption = Annotated[
    bool, typer.Option("--json", help="Print only one JSON document (SI units) to stdout.")
]


BodePlotOption = Annotated[
    Path | None, typer.Option("--plot", help="Also draw the magnitude and phase to this PNG.")
]
LocusPlotOption = Annotated[
    Path | None, typer.Option("--plot", help="Also draw the locus in the complex plane to this "
                              "PNG.")
]
FitPlotOption = Annotated[
    Path | None, typer.Option("--plot", help="Also draw the data and the fitted model on a "
                              "Bode plot to this PNG.")
]


def _out() -> Console:
    # Built per call (test runners swap sys.stdout); no markup: units like [m/s] are text.
    return Console(highlight=False, markup=False)


def _num(value: float, digits: int = 4) -> str:
    """``value`` to ``digits`` significant figures, -0 written as 0."""
    return _fmt(float(value) + 0.0, digits)


def _finite(value: Any) -> Any:
    """``value`` with NaN and infinities replaced by None, numpy scalars by floats (JSON)."""
    if isinstance(value, dict):
        return {key: _finite(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(item) for item in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _print_json(document: dict[str, Any]) -> None:
    """Print ``document`` as the only thing on stdout (plain, never wrapped by rich)."""
    typer.echo(json.dumps(_finite(document), indent=2, allow_nan=False))


def _pairs(values: Sequence[complex] | np.ndarray) -> list[list[float]]:
    """Complex numbers as [re, im] pairs, sorted by real then imaginary part."""
    return [[float(p.real), float(p.imag)] for p in np.sort_complex(np.asarray(values, complex))]


def _unit(unit: str) -> str:
    from phact.report.metrics import pretty_unit

    return pretty_unit(unit)


def _both(value: float, si_unit: str, thesis_unit: str, digits: int = 4) -> tuple[str, str]:
    """``value`` [si_unit] written in SI and in thesis units."""
    from phact.units import convert

    thesis = convert(value, si_unit, thesis_unit) if math.isfinite(value) else value
    return (f"{_fmt(value, digits)} {_unit(si_unit)}",
            f"{_fmt(thesis, digits)} {_unit(thesis_unit)}")


def _pole_text(poles: Sequence[complex] | np.ndarray) -> str:
    """Poles written compactly, a conjugate pair as ``a ± bj``."""
    poles = np.sort_complex(np.asarray(poles, complex))
    scale = max(1.0, float(np.max(np.abs(poles)))) if poles.size else 1.0
    parts = []
    for p in poles:
        # Rounding noise of the eigenvalue solver is written as an exact 0.
        real = 0.0 if abs(p.real) <= 1e-12 * scale else p.real
        if abs(p.imag) <= 1e-9 * scale:
            parts.append(_num(real))
        elif p.imag > 0:
            parts.append(f"{_num(real)} ± {_num(p.imag)}j")
    return ", ".join(parts)


def _stability(poles: Sequence[complex] | np.ndarray, ignore_origin: int = 0) -> str:
    """"stable", "marginal" or "unstable"; ``ignore_origin`` poles nearest 0 are left out."""
    from phact.analysis.linear.stability import STABILITY_TOLERANCE

    poles = np.asarray(poles, complex)
    if ignore_origin:
        poles = poles[np.argsort(np.abs(poles))][ignore_origin:]
    if poles.size == 0:
        return "stable"
    edge = STABILITY_TOLERANCE * max(1.0, float(np.max(np.abs(poles))))
    worst = float(np.max(poles.real))
    return "stable" if worst < -edge else "unstable" if worst > edge else "marginal"


def _poles_table(title: str, poles: Sequence[complex] | np.ndarray) -> Table:
    table = Table(title=title)
    for column in ("real [rad/s]", "imag [rad/s]", "|p| [rad/s]", "|p| [Hz]", "ζ"):
        table.add_column(column, justify="right")
    for p in np.sort_complex(np.asarray(poles, complex)):
        size = abs(p)
        zeta = _num(-p.real / size, 3) if size > 0 else "—"
        table.add_row(_num(p.real), _num(p.imag), _num(size), _num(size / (2 * math.pi)), zeta)
    return table


def _source_lines(source: LinearSource, spool: bool) -> list[str]:
    spool_text = "with spool dynamics (eq. 4.5)" if spool else "without spool dynamics (z = K_s I)"
    return [f"Source: {source.description}; {spool_text}",
            f"Operating point: {source.parameters.operating_point}"]


def _plot_title(what: str, source: str, found: LinearSource) -> str:
    """A figure title short enough for the figure: what, the model's name and the file."""
    from phact.parameters import is_parameter_file

    where = f" ({Path(source).name})" if is_parameter_file(source) else ""
    return f"{what}: {found.parameters.name}{where}"


def _figure(rows: int, title: str) -> tuple[Figure, list[Axes]]:
    """A matplotlib figure (Agg, no display) of ``rows`` panels over a shared x axis."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 3.4 * rows + 0.6), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, 1, sharex=True, squeeze=False)[:, 0]
    fig.suptitle(title, fontsize=11)
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
    return fig, list(axes)


def _draw_bode(
    path: Path,
    title: str,
    curves: Sequence[tuple[str, np.ndarray, np.ndarray]],
    points: Sequence[tuple[str, np.ndarray, np.ndarray]],
    si_unit: str,
    thesis_unit: str,
) -> None:
    """Magnitude (log, SI with the thesis unit on the right) and phase against frequency [Hz].

    ``curves`` are drawn as lines and ``points`` as markers: (label, frequency [Hz], complex
    response [si_unit]).
    """
    from phact.units import convert

    fig, (mag, phase) = _figure(2, title)
    for label, f, h in curves:
        mag.loglog(f, np.abs(h), label=label)
        phase.semilogx(f, np.degrees(np.unwrap(np.angle(h))), label=label)
    for label, f, h in points:
        mag.loglog(f, np.abs(h), "o", ms=4, label=label)
        phase.semilogx(f, np.degrees(np.unwrap(np.angle(h))), "o", ms=4, label=label)
    factor = convert(1.0, si_unit, thesis_unit)
    mag.set_ylabel(f"|H| [{_unit(si_unit)}]")
    right = mag.secondary_yaxis("right", functions=(lambda v: v * factor, lambda v: v / factor))
    right.set_ylabel(f"|H| [{_unit(thesis_unit)}]")
    phase.set_ylabel("phase [deg]")
    phase.set_xlabel("frequency [Hz]")
    mag.legend(fontsize=8)
    fig.savefig(path, dpi=110)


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
        si, thesis = _both(getattr(lp, name), si_unit, thesis_unit)
        table.add_row(name, symbol, si, "" if si_unit == thesis_unit else thesis)
    return table


def _matrix_table(title: str, matrix: np.ndarray, rows: Sequence[str],
                  columns: Sequence[str]) -> Table:
    table = Table(title=title)
    table.add_column("")
    for column in columns:
        table.add_column(column, justify="right")
    for name, row in zip(rows, np.atleast_2d(matrix), strict=True):
        table.add_row(name, *(_num(value) for value in row))
    return table


def _gain_rows(gains: Gains) -> list[tuple[str, str, str]]:
    rows = []
    for loop in LOOPS:
        info = LOOP_INFO[loop]
        si, thesis = _both(gains.of(loop), info.si_unit, info.thesis_unit)
        rows.append((info.symbol, si, thesis))
    return rows


@app.command("linearize")
def linearize_command(
    source: Source,
    case: CaseOption = None,
    pressure: PressureOption = None,
    damping_velocity: DampingVelocityOption = None,
    velocity: VelocityOption = None,
    spool: SpoolOption = True,
    as_json: JsonOption = False,
) -> None:
    """The linear model (eqs. 4.3-4.5) of SOURCE: coefficients, A, B, C, D and poles."""
    from phact.analysis.linear.stability import is_stable
    from phact.model.linear import closed_loop, open_loop

    with user_errors():
        found = _linear_source(source, case, pressure, damping_velocity, velocity)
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
        _print_json({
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
    console = _out()
    for line in _source_lines(found, spool):
        console.print(line)
    console.print(_coefficient_table(lp))
    units = "states x [m], v [m/s], P_pl [Pa], z [m]; inputs I [A], F_ext [N]; outputs SI"
    console.print(f"State space dx/dt = A x + B u, y = C x + D u ({units})")
    console.print(_matrix_table("A", plant.A, states, states))
    console.print(_matrix_table("B", plant.B, states, inputs))
    console.print(_matrix_table("C", plant.C, outputs, states))
    console.print(_matrix_table("D", plant.D, outputs, inputs))
    console.print(_poles_table("Open-loop poles", poles))
    if closed is not None:
        gains = Table(title="Feedback gains of the source (eq. B.1)")
        for column in ("gain", "SI", "thesis units"):
            gains.add_column(column)
        for row in _gain_rows(found.gains):
            gains.add_row(*row)
        console.print(gains)
        verdict = "stable" if closed["stable"] else "UNSTABLE"
        console.print(_poles_table(f"Closed-loop poles: {verdict}", closed_poles))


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


# name -> (SI unit, thesis unit)
_SIGNAL_UNITS = {
    "position": ("m", "ft"), "velocity": ("m/s", "ft/s"), "sensor_force": ("N", "lbf"),
    "current": ("A", "mA"), "external_force": ("N", "lbf"),
}


def _response_units(output: str, input_: str) -> tuple[str, str]:
    """(SI unit, thesis unit) of ``output`` per ``input_``, e.g. ("(m/s)/A", "(ft/s)/mA")."""
    def per(numerator: str, denominator: str) -> str:
        return f"({numerator})/{denominator}" if "/" in numerator else f"{numerator}/{denominator}"

    (out_si, out_thesis), (in_si, in_thesis) = _SIGNAL_UNITS[output], _SIGNAL_UNITS[input_]
    return per(out_si, in_si), per(out_thesis, in_thesis)


_PHASE_SUBSTEPS = 40
"""Frequencies evaluated between two table rows, so that the phase unwraps continuously."""


def _table_response(
    system: control.StateSpace, low: float, high: float, points: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``points`` log-spaced frequencies [Hz], |H| and the phase [deg] unwrapped on a fine grid
    (a sparse table's own points could jump by more than 180 deg between rows)."""
    fine = np.geomspace(low, high, (points - 1) * _PHASE_SUBSTEPS + 1)
    response = _frequency_response(system, fine)
    phase = np.degrees(np.unwrap(np.angle(response)))
    rows = slice(None, None, _PHASE_SUBSTEPS)
    return fine[rows], np.abs(response[rows]), phase[rows]


def _frequency_hz(text: str, option: str) -> float:
    """A frequency option in Hz: "0.5 Hz", "3 rad/s" (angular: divided by 2 pi) or a bare
    number (Hz). ParameterError naming ``option`` unless finite and > 0."""
    from phact.units import parse_quantity, ureg

    try:
        value = float(text)
    except ValueError:
        value = parse_quantity(text, "1/[time]", option)
        # pint counts rad/s as 1/s, like Hz: a unit built on radians is angular.
        if dict(ureg.Quantity(text).to_root_units().unit_items()).get("radian", 0) == 1:
            value /= 2.0 * math.pi
    if not math.isfinite(value) or value <= 0.0:
        raise ParameterError(option, text, 'must be a frequency > 0, e.g. "0.5 Hz"')
    return value


def _frequency_response(system: control.StateSpace, frequency_hz: np.ndarray) -> np.ndarray:
    """The complex response of a SISO ``system`` at ``frequency_hz`` [Hz], via python-control."""
    import control

    omega = 2.0 * np.pi * np.asarray(frequency_hz, float)
    response = control.frequency_response(system, omega)
    return np.ravel(response.magnitude) * np.exp(1j * np.ravel(response.phase))


def _data_comparison(
    data: FrequencyResponseData, system: control.StateSpace
) -> tuple[np.ndarray, float]:
    model = _frequency_response(system, data.frequency)
    difference = np.abs(model - data.response) / np.abs(data.response)
    return model, float(np.sqrt(np.mean(difference**2)))


@app.command()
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
                     "overlay: frequency \\[Hz], magnitude \\[m/s/A], phase \\[deg]."),
    ] = None,
    case: CaseOption = None,
    pressure: PressureOption = None,
    damping_velocity: DampingVelocityOption = None,
    velocity: VelocityOption = None,
    spool: SpoolOption = True,
    plot: BodePlotOption = None,
    as_json: JsonOption = False,
) -> None:
    """Bode magnitude and phase of the open-loop linear model of SOURCE, one output per input."""
    from phact.model.linear import open_loop

    out_name, in_name = output.value, input_.value
    si_unit, thesis_unit = _response_units(out_name, in_name)
    with user_errors():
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
        found = _linear_source(source, case, pressure, damping_velocity, velocity)
        plant = open_loop(found.parameters, spool_dynamics=spool, with_position=True)
        system = plant[[out_name], [in_name]]
        frequency, magnitude, phase = _table_response(system, low, high, points)
        comparison = None if measured is None else _data_comparison(measured, system)
        if plot is not None:
            dense = np.geomspace(low, high, PLOT_POINTS)
            marks = [] if measured is None else [(f"data {measured.label}", measured.frequency,
                                                   measured.response)]
            _draw_bode(plot, _plot_title(f"{out_name}/{in_name}", source, found),
                       [("linear model", dense, _frequency_response(system, dense))], marks,
                       si_unit, thesis_unit)
    from phact.units import convert

    if as_json:
        data_doc = None
        if measured is not None:
            model, rms = comparison
            data_doc = {
                "path": str(data), "frequency_hz": measured.frequency.tolist(),
                "magnitude": measured.magnitude().tolist(),
                "phase_deg": measured.phase_deg().tolist(),
                "model_magnitude": np.abs(model).tolist(),
                "model_phase_deg": np.degrees(np.unwrap(np.angle(model))).tolist(),
                "rms_relative_difference": rms,
            }
        _print_json({
            "source": found.description, "operating_point": found.parameters.operating_point,
            "spool_dynamics": spool, "output": out_name, "input": in_name, "unit": si_unit,
            "frequency_hz": frequency.tolist(), "magnitude": magnitude.tolist(),
            "magnitude_db": (20.0 * np.log10(magnitude)).tolist(), "phase_deg": phase.tolist(),
            "data": data_doc, "plot": None if plot is None else str(plot),
        })
        return
    console = _out()
    for line in _source_lines(found, spool):
        console.print(line)
    factor = convert(1.0, si_unit, thesis_unit)
    table = Table(title=f"Bode: {out_name} per {in_name}")
    for column in ("f [Hz]", "ω [rad/s]", f"|H| [{_unit(si_unit)}]",
                   f"|H| [{_unit(thesis_unit)}]", f"|H| [dB re 1 {_unit(si_unit)}]",
                   "phase [deg]"):
        table.add_column(column, justify="right")
    for f, m, p in zip(frequency, magnitude, phase, strict=True):
        table.add_row(_fmt(f), _fmt(2 * math.pi * f), _fmt(m), _fmt(m * factor),
                      f"{20 * math.log10(m):.2f}", f"{p:.1f}")
    console.print(table)
    if measured is not None:
        console.print(f"Data {data}: {measured.frequency.size} points, "
                      f"{_fmt(measured.frequency[0])}-{_fmt(measured.frequency[-1])} Hz; "
                      f"rms relative difference of the model: {comparison[1]:.3g}")
    if plot is not None:
        console.print(f"Plot: {plot}")


# ----- phact rlocus -----------------------------------------------------------------------------

class Loop(StrEnum):
    """The loop whose gain the root locus moves."""

    position = "position"
    velocity = "velocity"
    force = "force"


def _scale(references: ReferenceVariables, loop: str) -> float:
    """I*/m*: the SI gain of a dimensionless gain of 1 (eq. 3.32, B.3)."""
    return references.current / getattr(references, LOOP_INFO[loop].reference)


def _option_gain(
    loop: str, ratio: float | None, text: str | None, default: float,
    references: ReferenceVariables,
) -> float:
    """A loop's gain [SI] from its dimensionless or dimensional option, else ``default``."""
    from phact.units import parse_quantity

    info = LOOP_INFO[loop]
    if ratio is not None and text is not None:
        raise ParameterError(
            info.ratio_option, ratio, f"is given together with {info.gain_option}; give one"
        )
    if ratio is not None:
        if not math.isfinite(ratio) or ratio < 0.0:
            raise ParameterError(
                info.ratio_option, ratio,
                f"must be a finite gain >= 0 (dimensionless {info.dimensionless}); a negative "
                "gain is positive feedback",
            )
        return ratio * _scale(references, loop)
    if text is not None:
        try:
            value = parse_quantity(text, info.dimension, info.gain_option)
        except ParameterError as exc:
            problem = exc.allowed.split("; must be")[0]
            raise ParameterError(
                info.gain_option, text, f'{problem}; must be a {loop} gain such as '
                f'"{info.example}" ({info.si_unit} in SI)',
            ) from exc
        if value < 0.0:
            raise ParameterError(
                info.gain_option, text,
                f'must be a gain >= 0, e.g. "{info.example}"; a negative gain is positive '
                "feedback",
            )
        return value
    return default


def _locus_gains(limit: StabilityLimit, design: float, unit_gain: float) -> np.ndarray:
    """The gains the table lists: fractions of the critical gain (else of a dimensionless 1),
    where the stable range begins, and the design gain."""
    base = limit.gain if limit.finite else unit_gain
    fractions = (0.0, 0.25, 0.5, 1.0, 2.0) if limit.finite else (0.0, 0.5, 1.0, 2.0, 5.0)
    gains = [f * base for f in fractions]
    if 0.0 < limit.stable_from < math.inf:
        gains.append(limit.stable_from)
    if design > 0.0:
        gains.append(design)
    return np.unique(np.asarray(gains, float))


def _plot_gains(limit: StabilityLimit, gains: np.ndarray, unit_gain: float) -> np.ndarray:
    top = 3.0 * (limit.gain if limit.finite else max(float(gains.max()), unit_gain))
    extra = [limit.gain] if limit.finite else []
    return np.unique(np.concatenate([[0.0], np.geomspace(top * 1e-4, top, PLOT_POINTS),
                                     gains, extra]))


def _draw_locus(
    path: Path, title: str, loop_tf: control.TransferFunction, limit: StabilityLimit,
    gains: np.ndarray, unit_gain: float, design: float,
) -> None:
    """The root locus in the complex plane: branches, open-loop poles (x), zeros (o), the
    imaginary-axis crossing at the critical gain (star) and the design gain's poles (square)."""
    from phact.analysis.linear.stability import gain_locus

    dense = _plot_gains(limit, gains, unit_gain)
    loci = gain_locus(loop_tf, dense)
    fig, (ax,) = _figure(1, title)
    for branch in loci.T:
        ax.plot(branch.real, branch.imag, lw=1.2)
    poles = np.asarray(loop_tf.poles(), complex)
    zeros = np.asarray(loop_tf.zeros(), complex)
    ax.plot(poles.real, poles.imag, "kx", ms=8, label="open-loop poles (K = 0)")
    if zeros.size:
        ax.plot(zeros.real, zeros.imag, "ko", mfc="none", ms=7, label="zeros")
    if limit.finite:
        w = limit.frequency
        ax.plot([0.0, 0.0], [w, -w], "r*", ms=13,
                label=f"critical {LOOP_INFO[limit.loop].symbol} = {_fmt(limit.gain)} "
                f"{_unit(LOOP_INFO[limit.loop].si_unit)} at {_fmt(w)} rad/s")
    if design > 0.0:
        at = gain_locus(loop_tf, [design])[0]
        ax.plot(at.real, at.imag, "bs", mfc="none", ms=8,
                label=f"design {LOOP_INFO[limit.loop].symbol} = {_fmt(design)}")
    ax.axvline(0.0, color="0.4", lw=0.8)
    ax.axhline(0.0, color="0.4", lw=0.8)
    ax.set_xlabel("real part [rad/s]")
    ax.set_ylabel("imaginary part [rad/s]")
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=110)


def _critical_rows(
    limit: StabilityLimit, loop: str, unit_gain: float
) -> list[tuple[str, str, str, str]]:
    info = LOOP_INFO[loop]
    rows = []
    for name, value in (("critical gain", limit.gain), ("stable from", limit.stable_from)):
        if math.isfinite(value):
            si, thesis = _both(value, info.si_unit, info.thesis_unit)
            rows.append((name, si, thesis, _num(value / unit_gain)))
        else:
            rows.append((name, "none (∞)", "none (∞)", "∞"))
    w = limit.frequency
    if math.isfinite(w):
        rows.append(("crossing frequency", f"{_fmt(w)} rad/s", f"{_fmt(w / (2 * math.pi))} Hz",
                     ""))
    else:
        rows.append(("crossing frequency", "—", "—", ""))
    return rows


@app.command()
def rlocus(
    source: Source,
    loop: Annotated[
        Loop, typer.Option("--loop", help="The loop whose gain the locus moves.")
    ] = Loop.position,
    kx: Annotated[
        float | None, typer.Option("--kx", help="Dimensionless position gain k_x = K x*/I*.")
    ] = None,
    position_gain: Annotated[
        str | None, typer.Option("--position-gain", help='Position gain, e.g. "37 mA/ft".')
    ] = None,
    kv: Annotated[
        float | None, typer.Option("--kv", help="Dimensionless velocity gain k_v = K v*/I*.")
    ] = None,
    velocity_gain: Annotated[
        str | None, typer.Option("--velocity-gain", help='Velocity gain, e.g. "0.5 mA/(ft/s)".')
    ] = None,
    kf: Annotated[
        float | None, typer.Option("--kf", help="Dimensionless force gain k_f = K A_p P*/I*.")
    ] = None,
    force_gain: Annotated[
        str | None, typer.Option("--force-gain", help='Force gain, e.g. "0.1 mA/lbf".')
    ] = None,
    case: CaseOption = None,
    pressure: PressureOption = None,
    damping_velocity: DampingVelocityOption = None,
    velocity: VelocityOption = None,
    spool: SpoolOption = True,
    plot: LocusPlotOption = None,
    as_json: JsonOption = False,
) -> None:
    """Root locus of one loop of SOURCE (eq. B.1), the others closed, and its critical gain.

    The critical gain is exact (solved on the imaginary axis, not read off the locus).
    Gains default to the scenario's (a scenario source), else 0; the gain given for the moved
    loop itself is the design gain, whose poles are listed and marked.
    """
    from phact.analysis.linear.stability import critical_gain, gain_locus, marginal_poles
    from phact.model.linear import loop_transfer_function

    name = loop.value
    info = LOOP_INFO[name]
    with user_errors():
        found = _linear_source(source, case, pressure, damping_velocity, velocity)
        references, reference_note = _references(found)
        defaults = found.gains or Gains()
        options = {"position": (kx, position_gain), "velocity": (kv, velocity_gain),
                   "force": (kf, force_gain)}
        gains = Gains(**{
            each: _option_gain(each, *options[each], defaults.of(each), references)
            for each in LOOPS
        })
        others = {f"{each}_gain": gains.of(each) for each in LOOPS}
        loop_tf = loop_transfer_function(found.parameters, name, spool_dynamics=spool, **others)
        limit = critical_gain(loop_tf)
        marginal = marginal_poles(loop_tf)
        unit_gain = _scale(references, name)
        design = gains.of(name)
        listed = _locus_gains(limit, design, unit_gain)
        loci = gain_locus(loop_tf, listed)
        if plot is not None:
            _draw_locus(plot, _plot_title(f"{name} loop root locus", source, found), loop_tf, limit,
                        listed, unit_gain, design)
    from phact.units import convert

    rows = [{
        "gain": float(g), "gain_dimensionless": float(g / unit_gain),
        "poles": _pairs(poles), "stability": _stability(poles, marginal),
    } for g, poles in zip(listed, loci, strict=True)]
    if as_json:
        def thesis(value: float) -> float:
            return convert(value, info.si_unit, info.thesis_unit) if math.isfinite(value) \
                else value

        _print_json({
            "source": found.description, "operating_point": found.parameters.operating_point,
            "spool_dynamics": spool, **limit.as_dict(),
            "crossing_frequency_hz": limit.frequency / (2 * math.pi),
            "gain_unit": info.si_unit,
            "critical_gain_thesis": {"value": thesis(limit.gain), "unit": info.thesis_unit},
            "stable_from_thesis": {"value": thesis(limit.stable_from),
                                   "unit": info.thesis_unit},
            f"critical_gain_{info.dimensionless}": limit.gain / unit_gain,
            f"stable_from_{info.dimensionless}": limit.stable_from / unit_gain,
            "gains": gains.as_dict(),
            "design_gain": design,
            "marginal_poles": marginal,
            "references": {"from": reference_note, "position": references.position,
                           "velocity": references.velocity, "force": references.force,
                           "current": references.current},
            "loop_transfer_function": {
                "numerator": np.asarray(loop_tf.num[0][0], float).tolist(),
                "denominator": np.asarray(loop_tf.den[0][0], float).tolist(),
            },
            "loci": rows, "plot": None if plot is None else str(plot),
        })
        return
    console = _out()
    for line in _source_lines(found, spool):
        console.print(line)
    fixed = ", ".join(f"{LOOP_INFO[o].symbol} = {_fmt(gains.of(o))} {_unit(LOOP_INFO[o].si_unit)}"
                      for o in LOOPS if o != name)
    console.print(f"Moving {info.symbol} of the {name} loop; the others closed at {fixed}")
    measure = getattr(references, info.reference)
    console.print(f"{info.dimensionless} = {info.symbol} {info.reference_text.split()[0]}/I* "
                  f"with {info.reference_text} = {_fmt(measure)}, I* [A] = "
                  f"{_fmt(references.current)}: the reference variables of {reference_note}")
    table = Table(title=f"Stability limit of the {name} loop (exact, on the imaginary axis)")
    for column in ("", "SI", "thesis units", info.dimensionless):
        table.add_column(column, justify="right")
    for row in _critical_rows(limit, name, unit_gain):
        table.add_row(*row)
    console.print(table)
    if not limit.finite:
        console.print("No finite gain destabilizes this loop." if limit.stable_from == 0.0
                      else "No gain stabilizes this loop.")
    if marginal:
        console.print(f"{marginal} pole(s) at the origin that no {name} gain moves "
                      "(left out of the stability verdict).")
    poles_table = Table(title="Closed-loop poles along the locus")
    for column in (f"{info.symbol} [{_unit(info.si_unit)}]",
                   f"[{_unit(info.thesis_unit)}]", info.dimensionless, "poles [rad/s]",
                   "stability"):
        poles_table.add_column(column, justify="right")
    for g, poles, row in zip(listed, loci, rows, strict=True):
        label = " (critical)" if limit.finite and g == limit.gain else (
            " (design)" if g == design and design > 0 else "")
        poles_table.add_row(_fmt(g), _fmt(convert(g, info.si_unit, info.thesis_unit)),
                            _fmt(g / unit_gain) + label, _pole_text(poles), row["stability"])
    console.print(poles_table)
    if plot is not None:
        console.print(f"Plot: {plot}")


# ----- phact fit-frf ----------------------------------------------------------------------------

_FIT_UNITS = {  # name -> (symbol, SI unit, thesis unit)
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
    for name, (symbol, si_unit, thesis_unit) in _FIT_UNITS.items():
        value, std = getattr(fit, name), getattr(fit, f"{name}_std")
        to = convert(1.0, si_unit, thesis_unit)
        status = "fitted" if name in fit.free_parameters else "held at 0"
        table.add_row(
            f"{symbol} ({status})", f"{_num(value)} ± {_num(std, 2)} {_unit(si_unit)}",
            f"{_num(value * to)} ± {_num(std * to, 2)} {_unit(thesis_unit)}",
            f"{_num(getattr(lp, name) * to)} {_unit(thesis_unit)}",
        )
    table.add_section()
    for name, (symbol, si_unit, thesis_unit) in _KNOWN.items():
        value = getattr(fit, name)
        if value is not None:
            si, thesis = _both(value, si_unit, thesis_unit)
            table.add_row(f"{symbol} (known)", si, "" if si_unit == thesis_unit else thesis, "")
    return table


@app.command("fit-frf")
def fit_frf(
    data: Annotated[
        Path, typer.Argument(help="Frequency-response CSV: frequency \\[Hz], magnitude \\[m/s/A], "
                             "phase \\[deg] (or real/imag columns; units in brackets).",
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
    plot: FitPlotOption = None,
    as_json: JsonOption = False,
) -> None:
    """Fit G_o, B_o (and C_1) of eq. 4.7 (or 4.6) to a measured v/I frequency response."""
    from phact.analysis.linear.frf_data import read_frequency_response
    from phact.analysis.linear.frf_fit import fit_velocity_response

    with user_errors():
        measured = read_frequency_response(data)
        found = _linear_source(source, case, pressure, damping_velocity, velocity)
        lp = found.parameters
        fit = fit_velocity_response(
            measured, piston_area=lp.piston_area, total_mass=lp.total_mass,
            air_compliance=lp.air_compliance,
            spool_time_constant=lp.spool_time_constant if spool else None,
            fit_leakage=fit_leakage,
        )
        if plot is not None:
            f = measured.frequency
            dense = np.geomspace(f[0] / 1.5, f[-1] * 1.5, PLOT_POINTS)
            _draw_bode(plot, f"fit of eq. {'4.6' if spool else '4.7'} to {data.name}",
                       [("fitted model", dense, fit.response(dense))],
                       [(f"data {measured.label}", f, measured.response)],
                       "(m/s)/A", "(ft/s)/mA")
    if as_json:
        _print_json(fit.as_dict())
        return
    console = _out()
    console.print(f"Data: {data} ({measured.frequency.size} points, "
                  f"{_fmt(measured.frequency[0])}-{_fmt(measured.frequency[-1])} Hz)")
    console.print(f"Known values from {found.description}")
    console.print(_fit_table(fit, lp))
    console.print(_poles_table("Fitted open-loop poles", fit.poles))
    omega = fit.natural_frequency
    console.print(f"Natural frequency ω_n = {_fmt(omega)} rad/s = "
                  f"{_fmt(omega / (2 * math.pi))} Hz; damping ratio ζ = {_fmt(fit.damping_ratio)}")
    console.print(f"rms relative error of the fit: {fit.rms_relative_error:.3g}")
    if plot is not None:
        console.print(f"Plot: {plot}")
