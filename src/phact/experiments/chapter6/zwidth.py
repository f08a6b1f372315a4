"""Item 0 of chapter 6: impedance you can trust, the passive Z-width of each set, continuous
and sampled, and the energy check at the port of the non-linear model.

The Z-width (Colgate and Brown, 1994) is the region of target stiffness K and damping B the
impedance law renders passively: the loop stable and Re Z(jw) >= 0 at every frequency
(``phact.analysis.linear.passivity``). Here it is mapped for the thesis's model and for the
rig set, whose port comes from the compiled system's Jacobian (``merit.numerical_port``: its
lines and leaking valve included), with the outer law continuous and sampled at 1 kHz (zero-
order hold, one sample of computation delay). Colgate and Schenkel's condition b > K T/2 + |B|
for an ideal force source with physical damping b is checked as a metric; and on the
non-linear model the environment never takes out more energy than it put in plus what was
stored (``analysis.testbench.port_energy``) over a catch and a hold.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from phact.analysis.linear.passivity import ZWidth, force_source_port, sampled_margin
from phact.analysis.linear.passivity import z_width as passive_region
from phact.analysis.testbench.port_energy import port_energy
from phact.control import ImpedanceController
from phact.engine import Recording
from phact.experiments.base import FigureData, Metric, Reproduction
from phact.experiments.chapter5_catch import CATCH_FORCE_GAINS, catch_simulation
from phact.experiments.chapter6 import merit
from phact.experiments.chapter6.baseline import SAMPLE_PERIOD, SETS
from phact.loads import RigidPayload
from phact.parameters import ActuatorParameters, load_parameter_set
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.units import convert

__all__ = ["ZWidthMaps", "colgate_schenkel_limit", "z_width_maps"]

STIFFNESS_LBF_PER_FT = (10.0, 1e5)
DAMPING_LBF_S_PER_FT = (0.0, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0)
MAP_POINTS = 13
"""The maps' grid: 13 stiffnesses log-spaced over 10 to 1e5 lbf/ft, seven dampings."""

FORCE_SOURCE_MASS, FORCE_SOURCE_DAMPING = 1.0, 10.0
"""Colgate and Schenkel's device for the check: 1 kg with 10 N s/m of physical damping."""

HOLD_STIFFNESS = convert(300.0, "lbf/ft", "N/m")
HOLD_DAMPING = convert(5.0, "lbf*s/ft", "N*s/m")
HOLD_FORCE_GAIN = convert(1.0, "mA/lbf", "A/N")
HOLD_OFFSET = convert(1.0, "in", "m")
"""The hold of Fig. 5-6 (examples/impedance_hold_mass.toml): the 0.32 slug payload held 1 in
from the set-point of a 300 lbf/ft, 5 lbf s/ft law at 1 mA/lbf, then let go."""

ENERGY_TOLERANCE = 1e-3
"""J: the trapezoid rule's error on the recorded power (tests/integration/test_port_energy.py)."""


@dataclass(frozen=True)
class ZWidthMaps(FigureData):
    """The passive maps by label ("thesis1983, continuous", ...), grids in SI."""

    maps: dict[str, ZWidth]


def z_width_maps(actuator: ActuatorParameters, label: str) -> dict[str, ZWidth]:
    """The continuous and 1 kHz maps of ``actuator`` on the grid above (SI)."""
    stiffness = np.geomspace(*(convert(k, "lbf/ft", "N/m") for k in STIFFNESS_LBF_PER_FT),
                             MAP_POINTS)
    damping = np.array([convert(b, "lbf*s/ft", "N*s/m") for b in DAMPING_LBF_S_PER_FT])
    port = merit.numerical_port(actuator)
    return {
        f"{label}, continuous": passive_region(port, stiffness, damping),
        f"{label}, 1 kHz": passive_region(port, stiffness, damping, period=SAMPLE_PERIOD,
                                          delay=1, aliases=merit.FIGURE_ALIASES),
    }


def colgate_schenkel_limit(period: float = SAMPLE_PERIOD) -> float:
    """The largest K [N/m] the sampled law (no delay, B = 0) renders passively on the ideal
    force source, by bisection to 0.1 % of ``passivity.sampled_margin`` (its alias sums at
    ``merit.FIGURE_ALIASES``); Colgate and Schenkel's condition gives 2 b/T."""
    port = force_source_port(FORCE_SOURCE_MASS, FORCE_SOURCE_DAMPING)
    low, high = 0.1 * FORCE_SOURCE_DAMPING / period, 10.0 * FORCE_SOURCE_DAMPING / period
    while high / low > 1.0 + 1e-3:
        middle = float(np.sqrt(low * high))
        margin = sampled_margin(port, middle, 0.0, period, delay=0,
                                aliases=merit.FIGURE_ALIASES)
        low, high = (middle, high) if margin >= 0.0 else (low, middle)
    return low


def _hold(actuator: ActuatorParameters) -> Simulation:
    load_pressure = -HOLD_STIFFNESS * HOLD_OFFSET / actuator.piston_area
    rest = InitialState.at_null(actuator).pressure_left
    initial = InitialState(pressure_left=rest + 0.5 * load_pressure,
                           pressure_right=rest - 0.5 * load_pressure, position=HOLD_OFFSET)
    law = ImpedanceController(Step(0.0), HOLD_STIFFNESS, HOLD_FORCE_GAIN, HOLD_DAMPING)
    return Simulation(actuator, RigidPayload(mass=merit.PAYLOAD), law, initial)


def _energy_metrics(actuator: ActuatorParameters, set_name: str) -> list[Metric]:
    catch_law = ImpedanceController(Step(0.0), HOLD_STIFFNESS, CATCH_FORCE_GAINS[0])
    runs = {
        "catch": catch_simulation(actuator, catch_law).run(
            0.3, recording=Recording(interval=2e-5)),
        "hold": _hold(actuator).run(1.5, recording=Recording(interval=1e-4)),
    }
    words = {"catch": "the 0.53 slug mass caught at 1 ft/s by a 300 lbf/ft law at 0.1 mA/lbf",
             "hold": "the 0.32 slug payload released 1 in from a 300 lbf/ft, 5 lbf s/ft law at "
                     "1 mA/lbf (Fig. 5-6's hold)"}
    metrics = []
    for name, run in runs.items():
        balance = port_energy(run)
        metrics.append(merit.merit_metric(
            "zwidth", f"port_energy_excess.{name}", balance.largest_excess, unit="J",
            parameter_set=set_name, source="Item 0: the energy check at the port (Colgate and "
            "Brown 1994); not in the thesis",
            note=f"{words[name]}: max over t of the energy the environment took out less what "
            f"was stored at the start ({balance.stored_at_start:.3g} J); <= "
            f"{ENERGY_TOLERANCE:g} J: passive over the run"))
    return metrics


def _map_metrics(maps: dict[str, ZWidth], label: str, set_name: str) -> list[Metric]:
    metrics = []
    for key, suffix in ((f"{label}, continuous", "z_width_stiffness"),
                        (f"{label}, 1 kHz", "z_width_stiffness_1khz")):
        zw = maps[key]
        metrics.append(merit.merit_metric(
            "zwidth", f"{suffix}.map", zw.largest_stiffness(), parameter_set=set_name,
            source="Item 0: the Z-width (Colgate and Brown 1994); not in the thesis",
            note=f"{key}: largest K of the map passive at some K_v; "
            f"{int(zw.passive.sum())} of {zw.passive.size} grid points passive"))
    return metrics


def _port_resistance(actuator: ActuatorParameters) -> tuple[float, float]:
    """min Re Z_p [N s/m] of the force-controlled port (outer law off) and its frequency [Hz]."""
    port = merit.numerical_port(actuator)
    poles = np.linalg.eigvals(port.A)
    omega = np.union1d(np.logspace(-1, 5, 600),
                       np.outer(np.abs(poles.imag[poles.imag > 0]),
                                np.linspace(0.95, 1.05, 41)).ravel())
    resistance = port.responses(omega)[0].real
    lowest = int(np.argmin(resistance))
    return float(resistance[lowest]), float(omega[lowest] / (2.0 * np.pi))


def passivity() -> Reproduction:
    """Item 0: the Z-width maps of both sets, continuous and 1 kHz, with the metrics."""
    maps: dict[str, ZWidth] = {}
    metrics: list[Metric] = []
    for set_name in SETS:
        actuator = load_parameter_set(set_name)
        these = z_width_maps(actuator, set_name)
        maps.update(these)
        metrics += _map_metrics(these, set_name, set_name)
        resistance, frequency = _port_resistance(actuator)
        metrics.append(merit.merit_metric(
            "zwidth", "port_resistance_min", resistance, unit="N*s/m", parameter_set=set_name,
            source="Item 0: Re Z_p of the force-controlled port; Sec. 4.4.2's high-frequency "
            "oscillation", note=f"the least Re Z(jw) of the port under pure force feedback at "
            f"0.1 mA/lbf, at {frequency:.4g} Hz; < 0: the port is active there and no outer "
            "law renders it passive with K_v = 0"))
        metrics += _energy_metrics(actuator, set_name)
    limit = colgate_schenkel_limit()
    metrics.append(Metric(
        "ch6.zwidth.colgate_schenkel_stiffness", limit, "N/m",
        "Colgate and Schenkel (1997): b > K T/2 + |B|; not in the thesis",
        expected=2.0 * FORCE_SOURCE_DAMPING / SAMPLE_PERIOD,
        expected_formula="2 b / T with b = 10 N s/m, T = 1 ms (B = 0, no delay)",
        note="the largest K the sampled law renders passively on an ideal force source (1 kg, "
        "10 N s/m), by bisection of the lifted energy form (its alias sums truncated at 100 "
        "each side: about 1 % low)"))
    return Reproduction(
        "ch6_zwidth", "Passivity and Z-width of both sets, continuous and at 1 kHz",
        "Item 0 (chapter 6): impedance you can trust, passivity and the Z-width",
        "The (K, B) the impedance law at 0.1 mA/lbf renders passively (green), for the "
        "thesis's model and the rig set, the port taken from the compiled system at rest; "
        "the outer law continuous and sampled at 1 kHz with one sample of delay. On the rig, "
        "the line's resonance makes the force-controlled port active (Re Z < 0) in a narrow "
        "band near 200 Hz, so its Z-width at this gain is empty (docs/chapter6.md).",
        metrics=metrics, data=ZWidthMaps(maps),
        settings={"force gain": "0.1 mA/lbf", "payload": "0.32 slug",
                  "grid": f"K {STIFFNESS_LBF_PER_FT[0]:g} to {STIFFNESS_LBF_PER_FT[1]:g} lbf/ft "
                  f"({MAP_POINTS} points), K_v {', '.join(f'{b:g}' for b in DAMPING_LBF_S_PER_FT)}"
                  " lbf s/ft", "sampled law": "1 kHz, ZOH, one sample of delay"},
    )
