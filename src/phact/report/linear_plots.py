"""Figures of one linear model: its Bode plot (with measured points beside) and a loop's locus.

These are the figures the ``bode``, ``fit-frf`` and ``rlocus`` commands draw for a model a user
names, one PNG each; the report's own chapter 4 figures are :mod:`phact.report.figures_linear`.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from phact.analysis.linear.frequency_response import frequency_response, unwrapped_phase_deg
from phact.report.canvas import write_figure
from phact.report.metrics import pretty_unit

if TYPE_CHECKING:
    import control
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from phact.analysis.linear.frf_data import FrequencyResponseData
    from phact.analysis.linear.frf_fit import FrequencyResponseFit
    from phact.analysis.linear.stability import StabilityLimit

__all__ = [
    "FIT_MARGIN",
    "PLOT_POINTS",
    "BodeTrace",
    "plot_bode",
    "plot_fit",
    "plot_model_response",
    "plot_root_locus",
]

PLOT_POINTS = 400
"""Frequencies (Bode) or gains (root locus) a curve is drawn through."""

FIT_MARGIN = 1.5
"""A fitted model is drawn this factor beyond the data's lowest and highest frequency."""

BodeTrace = tuple[str, np.ndarray, np.ndarray]
"""(label, frequency [Hz], complex response) of one curve or set of points."""


def _panels(rows: int, title: str) -> tuple[Figure, list[Axes]]:
    """A matplotlib figure (Agg, no display) of ``rows`` panels over a shared x axis."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 3.4 * rows + 0.6), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, 1, sharex=True, squeeze=False)[:, 0]
    fig.suptitle(title, fontsize=11, parse_math=False)  # plain: a set's name
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
    return fig, list(axes)


def plot_bode(
    path: Path,
    title: str,
    curves: Sequence[BodeTrace],
    points: Sequence[BodeTrace],
    si_unit: str,
    thesis_unit: str,
) -> Path:
    """Magnitude (log, SI with the thesis unit on the right) and phase against frequency [Hz].

    ``curves`` are drawn as lines and ``points`` as markers, their responses in ``si_unit``.
    """
    from phact.units import convert

    fig, (mag, phase) = _panels(2, title)
    for label, f, h in curves:
        mag.loglog(f, np.abs(h), label=label)
        phase.semilogx(f, unwrapped_phase_deg(h), label=label)
    for label, f, h in points:
        mag.loglog(f, np.abs(h), "o", ms=4, label=label)
        phase.semilogx(f, unwrapped_phase_deg(h), "o", ms=4, label=label)
    factor = convert(1.0, si_unit, thesis_unit)
    mag.set_ylabel(f"|H| [{pretty_unit(si_unit)}]")
    right = mag.secondary_yaxis("right", functions=(lambda v: v * factor, lambda v: v / factor))
    right.set_ylabel(f"|H| [{pretty_unit(thesis_unit)}]")
    phase.set_ylabel("phase [deg]")
    phase.set_xlabel("frequency [Hz]")
    mag.legend(fontsize=8)
    write_figure(fig, path)
    return path


def _data_points(data: FrequencyResponseData | None) -> list[BodeTrace]:
    return [] if data is None else [(f"data {data.label}", data.frequency, data.response)]


def plot_model_response(
    path: Path, title: str, system: control.StateSpace, low: float, high: float,
    si_unit: str, thesis_unit: str, data: FrequencyResponseData | None = None,
) -> Path:
    """The Bode plot of a SISO ``system`` from ``low`` to ``high`` [Hz], with measured points
    of ``data`` (in ``si_unit``) beside it."""
    dense = np.geomspace(low, high, PLOT_POINTS)
    return plot_bode(path, title, [("linear model", dense, frequency_response(system, dense))],
                     _data_points(data), si_unit, thesis_unit)


def plot_fit(
    path: Path, title: str, fit: FrequencyResponseFit, data: FrequencyResponseData
) -> Path:
    """The fitted velocity-per-current model over the data's span (widened by
    :data:`FIT_MARGIN`) and the data it was fitted to."""
    f = data.frequency
    dense = np.geomspace(f[0] / FIT_MARGIN, f[-1] * FIT_MARGIN, PLOT_POINTS)
    return plot_bode(path, title, [("fitted model", dense, fit.response(dense))],
                     _data_points(data), "(m/s)/A", "(ft/s)/mA")


def plot_root_locus(
    path: Path, title: str, loop_tf: control.TransferFunction, limit: StabilityLimit,
    listed: np.ndarray, unit_gain: float, design: float,
) -> Path:
    """The root locus in the complex plane: branches, open-loop poles (x), zeros (o), the
    imaginary-axis crossing at the critical gain (star) and the design gain's poles (square).

    ``listed`` are the gains a table lists (:func:`phact.analysis.linear.root_locus.listed_gains`),
    ``unit_gain`` the SI gain of a dimensionless 1, ``design`` the design gain (0: none).
    """
    from phact.analysis.linear.root_locus import drawn_gains
    from phact.analysis.linear.stability import gain_locus
    from phact.model.feedback_loops import LOOP_INFO

    info = LOOP_INFO[limit.loop]
    loci = gain_locus(loop_tf, drawn_gains(limit, listed, unit_gain, PLOT_POINTS))
    fig, (ax,) = _panels(1, title)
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
                label=f"critical {info.symbol} = {limit.gain:.4g} "
                f"{pretty_unit(info.si_unit)} at {w:.4g} rad/s")
    if design > 0.0:
        at = gain_locus(loop_tf, [design])[0]
        ax.plot(at.real, at.imag, "bs", mfc="none", ms=8,
                label=f"design {info.symbol} = {design:.4g}")
    ax.axvline(0.0, color="0.4", lw=0.8)
    ax.axhline(0.0, color="0.4", lw=0.8)
    ax.set_xlabel("real part [rad/s]")
    ax.set_ylabel("imaginary part [rad/s]")
    ax.legend(fontsize=8)
    write_figure(fig, path)
    return path
