"""The datasheet's controlled figures on the compiled system, for sets the linear model refuses.

The thesis's linear model (eqs. 4.3-4.5) describes its own valve, orifice and chamber laws
only; a set with a line, a leaking valve or a regulated supply (``thesis1983_rig``) gets its
controlled numbers here instead, from the compiled system linearized numerically at rest
(``phact.analysis.testbench.port.numerical_port``: the impedance law's inner force loop
closed, every part the set has in it; friction removed, chambers at 0.8 P_s) and read with
the same outer-law algebra as the linear model's port (``phact.analysis.linear.port_figures``).
The force loop's stability limit is the rest state's, found along the force gain
(``small_signal.stability_limit``, as ``phact reproduce``'s ``rig_force_loop`` finds it).
On ``thesis1983`` both routes are the same equations, and the tests hold them to each other.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from phact.analysis.linear import port_figures
from phact.analysis.linear.passivity import PortModel, z_width
from phact.analysis.testbench.port import numerical_port, rest_simulation
from phact.analysis.testbench.small_signal import StabilityLimit, stability_limit
from phact.control import ImpedanceController
from phact.parameters import ActuatorParameters, LinearParameters
from phact.signals import Step
from phact.units import convert
from phact.validation import non_negative, positive

__all__ = ["COMPILED", "FORCE_GAIN_SEARCH", "CompiledModel", "ControlledFigures",
           "controlled_figures"]

COMPILED = "compiled system linearized numerically at rest"
"""How the sheet names this model in each quantity's method."""

FORCE_GAIN_SEARCH = (convert(1e-3, "mA/lbf", "A/N"), convert(1e3, "mA/lbf", "A/N"))
"""The force gains searched for the force loop's limit, A/N (``rig_force_loop``'s range)."""


@dataclass
class CompiledModel:
    """The compiled system of ``actuator`` carrying ``payload_mass`` [kg], at rest.

    ``scales`` is the linear model of the same set with the thesis's parts, read only for the
    sizes the grids are laid about (the air spring A_p^2/C_air, B_o, the moving mass)."""

    actuator: ActuatorParameters
    payload_mass: float
    scales: LinearParameters
    _ports: dict[float, PortModel] = field(default_factory=dict, repr=False)
    _limit: StabilityLimit | None = field(default=None, repr=False)

    def port(self, force_gain: float) -> PortModel:
        """The port with the inner force loop at ``force_gain`` [A/N] (kept per gain)."""
        if force_gain not in self._ports:
            self._ports[force_gain] = numerical_port(self.actuator, force_gain,
                                                     self.payload_mass)
        return self._ports[force_gain]

    def force_loop_limit(self) -> StabilityLimit:
        """The force gain [A/N] at which pure force feedback (K_x = K_v = 0) stops decaying
        at rest, and the crossing pair's frequency [Hz]; ``.found`` False where it is stable
        over the whole search (then the top of the search, a lower bound)."""
        def build(gain: float):
            return rest_simulation(self.actuator, ImpedanceController(Step(0.0), 0.0, gain),
                                   self.payload_mass)

        if self._limit is None:
            self._limit = stability_limit(build, *FORCE_GAIN_SEARCH, rtol=0.01)
        return self._limit

    def settings(self, force_gain: float | None, stiffness: float | None,
                 damping: float | None, margin: float):
        """(K_aK_F [A/N], K_x [N/m], K_v [N s/m], why each) of the datasheet's setting, chosen
        as on the linear model (``phact.analysis.datasheet``) with the stability read off this
        port: each given one as given, else the least of the force gain's limits (``margin``
        below the force loop's), ``1/margin`` of the largest stable K_x, zeta = 0.7."""
        lp, why = self.scales, {}
        if force_gain is None:
            limit = self.force_loop_limit()
            candidates = {
                "C_air/(G_o T) of the set with the thesis's parts: the blocked force loop's "
                "crossover at the spool's corner":
                    lp.air_compliance / (lp.flow_gain * lp.spool_time_constant),
                "I*/F_stat: the rated current for a force error of the stiction level":
                    self.actuator.rated_current / self.actuator.stiction
                    if self.actuator.stiction > 0 else math.inf,
                f"half the force loop's limit, payload free ({COMPILED})":
                    limit.gain / margin if limit.found else math.inf,
            }
            why["force_gain"], force_gain = min(candidates.items(), key=lambda item: item[1])
        else:
            positive("force_gain", force_gain,
                     'must be a positive K_aK_F in A/N, e.g. "2e-6 A/N"')
            why["force_gain"] = "given"
        port = self.port(force_gain)
        if stiffness is None:
            top = port_figures.largest_stable(port, 0.01 * lp.air_stiffness, vary="stiffness")
            stiffness = min(top / margin, 100.0 * lp.air_stiffness)
            why["stiffness"] = f"half the largest stable K_x ({COMPILED})"
        else:
            non_negative("stiffness", stiffness, "must be a stiffness K_x >= 0 in N/m")
            why["stiffness"] = "given"
        if damping is None:
            damping = max(2.0 * 0.7 * math.sqrt(stiffness * lp.total_mass)
                          - lp.payload_damping, 0.0)
            if not port_figures.loop_stable(port, stiffness, damping):
                damping = 0.0
            why["damping"] = "zeta = 0.7 of eq. 5.13's mass-spring-damper, if stable, else 0"
        else:
            non_negative("damping", damping, "must be a damping K_v >= 0 in N s/m")
            why["damping"] = "given"
        return force_gain, stiffness, damping, why

    def controlled(self, force_gain: float, stiffness: float, damping: float,
                   why: dict[str, str], rate: float, z_width_decades: int):
        """(the datasheet's controlled rows, each (name, label, value, unit, group, method)
        as ``datasheet.Quantity`` takes them; the Z-width maps; the two magnitude curves;
        their frequencies [Hz]; the largest stable K_x [N/m]) at the setting."""
        f = controlled_figures(self, force_gain, stiffness, damping, rate, z_width_decades)
        limit = self.force_loop_limit()
        how = f"({COMPILED}, every part of the set)"
        group = "controlled"
        rows = [
            ("force_gain", "force gain K_aK_F", force_gain, "A/N", group, why["force_gain"]),
            ("force_gain_limit", "force loop's stability limit K_aK_F",
             limit.gain if limit.found else None, "A/N", group,
             f"pure force feedback's rest state stops decaying, payload free, a pair at "
             f"{limit.frequency:.3g} Hz {how}" if limit.found
             else f"stable over the whole search {how}"),
            ("setting_stiffness", "setting: stiffness K_x", stiffness, "N/m", group,
             why["stiffness"]),
            ("setting_damping", "setting: damping K_v", damping, "N*s/m", group, why["damping"]),
            ("controlled_stiffness_max", "controlled stiffness, stable, greatest",
             f.stiffness_max, "N/m", group,
             f"static F/x at the largest stable K_x, K_v = 0, at K_aK_F {how}"),
            ("controlled_stiffness_min", "controlled stiffness, least", 0.0, "N/m", group,
             "K_x = 0: pure force control, F/x = 0"),
            ("controlled_damping_max", "controlled damping K_v, stable, greatest",
             f.damping_max, "N*s/m", group, f"largest stable K_v at K_x = 0 {how}"),
            ("force_bandwidth", "force bandwidth (-3 dB), ram blocked", f.force_bandwidth,
             "Hz", group, f"|F_td/F_d| with the ram held still, K_aK_F as above {how}"),
            ("position_bandwidth", "position bandwidth (-3 dB)", f.position_bandwidth, "Hz",
             group, f"|x/x_set| at the setting {how}"),
            ("z_width_force_gain", "Z-width: force gain K_aK_F", f.z_width_gain, "A/N", group,
             "the force gain above, or the first tenth of it whose port renders some K, B "
             f"passively (continuous) {how}"),
        ]
        for key, (label, zw) in zip(("continuous", "sampled"), f.maps, strict=True):
            rows.append((f"z_width_stiffness_{key}", f"Z-width: stiffness, {label}",
                         zw.largest_stiffness() if zw.passive.any() else None, "N/m", group,
                         f"largest K of the grid (1e-2..1e3 A_p^2/C_air) rendered passively "
                         f"at some B {how}"))
        rows.append(("sample_rate", "outer law's sample rate", rate, "Hz", group,
                     "zero-order hold, one sample of delay"))
        top = port_figures.largest_stable(self.port(force_gain), 0.01 * self.scales.air_stiffness,
                                          vary="stiffness")
        return rows, f.maps, f.magnitudes, f.frequency, top


@dataclass(frozen=True)
class ControlledFigures:
    """The controlled numbers at one setting (SI), and the curves the page draws."""

    stiffness_max: float
    damping_max: float
    force_bandwidth: float
    position_bandwidth: float | None
    frequency: np.ndarray
    magnitudes: tuple[np.ndarray, np.ndarray]
    z_width_gain: float
    maps: list


def controlled_figures(model: CompiledModel, force_gain: float, stiffness: float,
                       damping: float, rate: float, z_width_decades: int) -> ControlledFigures:
    """The datasheet's controlled figures of ``model`` at K_aK_F = ``force_gain`` [A/N] and
    the setting K_x = ``stiffness`` [N/m], K_v = ``damping`` [N s/m]; the Z-width at that
    force gain or the first of its tenths (down to 10^-``z_width_decades``) where the port
    renders something passively, continuous and sampled at ``rate`` [Hz]."""
    port, lp = model.port(force_gain), model.scales
    top = port_figures.largest_stable(port, 0.01 * lp.air_stiffness, vary="stiffness")
    stiffest = (top if not math.isfinite(top) or top == 0.0
                else port_figures.static_stiffness(port, top))
    top_damping = port_figures.largest_stable(port, max(lp.damping, 1.0) * 0.01, vary="damping")
    grid = port_figures.FREQUENCIES_HZ
    blocked = port_figures.blocked_force_magnitude(port, grid)
    force_bandwidth = port_figures.bandwidth_hz(blocked, grid)
    position = (port_figures.position_magnitude(port, stiffness, damping, grid)
                if stiffness > 0.0 else None)
    position_bandwidth = None if position is None else port_figures.bandwidth_hz(position, grid)
    highest = max(10.0 * force_bandwidth, 10.0) if math.isfinite(force_bandwidth) else 1000.0
    frequency = np.logspace(-1, math.log10(highest), 300)
    magnitudes = (port_figures.blocked_force_magnitude(port, np.concatenate([[grid[0]],
                                                                             frequency]))[1:],
                  port_figures.position_magnitude(port, stiffness, damping, frequency)
                  if stiffness > 0.0 else np.full_like(frequency, np.nan))
    stiffnesses = lp.air_stiffness * np.logspace(-2, 3, 16)
    dampings = np.concatenate([[0.0], max(lp.damping, 1.0) * np.logspace(-1, 3, 9)])
    for gain in force_gain * 10.0 ** -np.arange(z_width_decades + 1):
        continuous = z_width(model.port(float(gain)), stiffnesses, dampings)
        if continuous.passive.any():
            break
    sampled = z_width(model.port(float(gain)), stiffnesses, dampings, 1.0 / rate, 1)
    maps = [("continuous", continuous), (f"sampled {rate:g} Hz", sampled)]
    return ControlledFigures(stiffest, top_damping, force_bandwidth, position_bandwidth,
                             frequency, magnitudes, float(gain), maps)
