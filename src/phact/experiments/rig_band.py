"""The rig set's line, carried as an uncertainty: its results at the corners of 0.3-3 m x 3-6 mm.

The thesis gives neither the length nor the bore of the lines between its valve and cylinder
(Section 4.4.2 only blames "transport delay in the air supply lines"), and no observation
pins them: the rig set takes 1 m of 4 mm bore and this reproduction, ``rig_line_band``, runs
the results that depend on the line at the corners of a plausible range, 0.3-3 m and 3-6 mm
bore: the force loop's high-frequency limit and its frequency, the position loop's limit, and
chapter 6's figures of merit of the unchanged actuator (``baseline.figure_values``). Each is a
metric ``rig.line_band.<figure>.<corner>`` and ``...low`` / ``...high`` the band's ends; the
chapter-6 summary says of each of the rig's verdicts whether its change is larger than its
figure's band (``phact.report.chapter6``).
"""

from __future__ import annotations

import math

from phact.experiments.base import Metric, Reproduction
from phact.experiments.chapter6 import baseline, merit
from phact.experiments.observations.data_chapter4 import PAYLOAD, force_loop_limit
from phact.experiments.rig_calibration import RIG_SET
from phact.experiments.rig_position import position_limit
from phact.lines import LumpedLine
from phact.parameters import ActuatorParameters, load_parameter_set
from phact.units import convert

__all__ = ["CORNERS", "band_figures", "corner_name", "rig_line_band"]

CORNERS = ((0.3, 3e-3), (0.3, 6e-3), (3.0, 3e-3), (3.0, 6e-3))
"""(length m, bore m) of the band's corners."""
BAND = "rig.line_band"


def corner_name(length: float, diameter: float) -> str:
    """``L0.3m_D3mm``: a corner's name in a metric."""
    return f"L{length:g}m_D{diameter * 1e3:g}mm".replace(".", "p")


def _with_line(actuator: ActuatorParameters, length: float, diameter: float
               ) -> ActuatorParameters:
    line = actuator.line
    segments = getattr(line, "segments", 2)
    return actuator.with_parts(line=LumpedLine(length=length, diameter=diameter,
                                               segments=segments))


def band_figures(actuator: ActuatorParameters) -> dict[str, float]:
    """Every figure the band reports, SI, for one actuator."""
    force = force_loop_limit(actuator, PAYLOAD)
    position = position_limit(actuator.with_overrides(damper_installed=False), PAYLOAD)
    figures = {
        "force_loop_limit": force.gain if force.found else math.inf,
        "force_loop_frequency": force.frequency if force.found else math.nan,
        "position_loop_limit": position.gain if position.found else math.inf,
    }
    figures.update(baseline.figure_values(actuator))
    return figures


_UNITS = {"force_loop_limit": "A/N", "force_loop_frequency": "Hz",
          "position_loop_limit": "A/m", **{f.name: f.unit for f in merit.FIGURES}}


def rig_line_band() -> Reproduction:
    """The rig set's line-dependent results at the band's corners, and the band's ends."""
    rig = load_parameter_set(RIG_SET)
    rows = {corner_name(length, bore): band_figures(_with_line(rig, length, bore))
            for length, bore in CORNERS}
    nominal = corner_name(rig.line.length, rig.line.diameter)
    metrics = []
    for figure in rows[next(iter(rows))]:
        unit = _UNITS.get(figure, "1")
        values = [row[figure] for row in rows.values()]
        for corner, row in rows.items():
            metrics.append(Metric(f"{BAND}.{figure}.{corner}", row[figure], unit,
                                  "the rig set with another line (Sec. 4.4.2 gives none)",
                                  note=f"{figure} with the line at {corner}",
                                  parameter_set=RIG_SET))
        finite = [v for v in values if math.isfinite(v)]
        for end, value in (("low", min(finite, default=math.nan)),
                           ("high", max(finite, default=math.nan))):
            metrics.append(Metric(f"{BAND}.{figure}.{end}", value, unit,
                                  "the line's band, 0.3-3 m x 3-6 mm", parameter_set=RIG_SET,
                                  note=f"the band's {end} end of {figure} over its four "
                                  f"corners (the set's own line: {nominal})"))
    shown = {name: convert(row["force_loop_limit"], "A/N", "mA/lbf")
             for name, row in rows.items()}
    return Reproduction(
        "rig_line_band", "The rig set's line as an uncertainty",
        "Section 4.4.2: 'transport delay in the air supply lines' (no length or bore given)",
        "The results of the rig set that depend on its lines, at the corners of 0.3-3 m and "
        "3-6 mm bore (the set's own: 1 m of 4 mm): the force loop's limit and frequency, the "
        "position loop's limit, and chapter 6's figures of merit. Force-loop limits (mA/lbf): "
        + ", ".join(f"{name} {value:.3g}" for name, value in shown.items()) + ".",
        metrics=metrics, settings={"parameter set": RIG_SET,
                                   "corners": ", ".join(rows)})
