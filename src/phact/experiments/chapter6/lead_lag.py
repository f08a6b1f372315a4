"""Chapter 6 item 7: a lead-lag filter in the force loop, and the force gain it reaches (6.3.2.1).

Sec. 6.3.2.1 (p. 117): "instabilities arising in the impedance controlled actuator might be
alleviated by introducing a lead-lag filter into the inner force feedback loop ... Donath
[10] attempted to improve stability of a hydraulic knee prosthesis simulator containing a
similar force control loop in this way and was unsuccessful, finding that stability remained
marginal." Measured here on the loop of Sec. 4.4.2's oscillation (``rig.force_loop_limits``:
the impedance controller at the compliant end, K_x = 30 lbf/ft, K_v = 0, on the 0.32 slug
payload, chambers at 0.8 P_s): the force gain K_aK_F at which the rest state goes unstable,
without a filter and with ``ImpedanceLeadLag``'s filter centred on the unfiltered loop's
crossing frequency (59 Hz on the rig set): a lead of ratio 10 (55 degrees of lead, gain
sqrt(10) there) and a lag of ratio 1/10 (the low-pass). And the merit figure: the maximum
stable commanded stiffness at the standard K_aK_F = 0.1 mA/lbf (``merit``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from phact.analysis.testbench.small_signal import StabilityLimit, rest_poles, stability_limit
from phact.control import Controller, ImpedanceController, ImpedanceLeadLag
from phact.errors import ParameterError
from phact.experiments.base import FigureData, Reproduction
from phact.experiments.chapter6.merit import (
    FORCE_GAIN,
    PAYLOAD,
    RIG_SET,
    ImpedanceLoop,
    Recommendation,
    catch_force_spike,
    max_stable_stiffness,
    merit_metric,
    min_damping,
    rest_simulation,
)
from phact.experiments.rig import SEARCH_GAINS_MA_PER_LBF, SOFT_STIFFNESS_LBF_PER_FT
from phact.parameters import THESIS_SET, ActuatorParameters, load_parameter_set
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.units import convert

__all__ = ["FILTERS", "LEAD_LAG", "LeadLagLimits", "LeadLagLoop", "lead_lag_limits"]

ITEM = "lead_lag"

LEAD_LAG = Recommendation(
    ITEM, "A lead-lag filter in the force loop", "6.3.2.1",
    "Sec. 6.3.2.1, p. 117: 'instabilities arising in the impedance controlled actuator might "
    "be alleviated by introducing a lead-lag filter into the inner force feedback loop'; "
    "Donath tried it on a similar loop 'and was unsuccessful, finding that stability "
    "remained marginal'; 'the prospective of improving performance ... using classical "
    "control techniques appears marginal at best'.")

FILTERS = {"lead_ratio10": 10.0, "lag_ratio0p1": 0.1}
"""The filters, by name: f_p / f_z, centred on the unfiltered loop's crossing frequency."""

HEADLINE = "lag_ratio0p1"
"""The filter whose merit figures are the item's own in the summary."""

FALLBACK_CENTRE = 85.0
"""Hz: where to centre the filters on a set whose unfiltered loop never goes unstable within
the search (the rig set's crossing, Sec. 4.4.2's high-frequency oscillation)."""

CURVE_GAINS = 25


@dataclass(frozen=True)
class LeadLagLoop:
    """A ``merit.Loop``: the impedance law with the lead-lag (f_z, f_p Hz) at ``force_gain``."""

    lead_frequency: float
    lag_frequency: float
    force_gain: float = FORCE_GAIN

    def controller(self, actuator: ActuatorParameters, stiffness: float,
                   damping: float) -> Controller:
        """``ImpedanceLeadLag(Step(0), stiffness, force_gain, f_z, f_p, damping)``."""
        return ImpedanceLeadLag(Step(0.0), stiffness, self.force_gain, self.lead_frequency,
                                self.lag_frequency, damping)


@dataclass(frozen=True)
class LeadLagLimits(FigureData):
    """The fastest growth rate (1/s) along ``force_gains`` (A/N) per (set, filter), and each
    one's stability limit."""

    force_gains: np.ndarray
    growth: dict[tuple[str, str], np.ndarray]
    limits: dict[tuple[str, str], StabilityLimit]


def _builder(actuator: ActuatorParameters, filter_hz: tuple[float, float] | None):
    stiffness = convert(SOFT_STIFFNESS_LBF_PER_FT, "lbf/ft", "N/m")
    initial = InitialState.at_null(actuator)
    base = rest_simulation(actuator, ImpedanceController(Step(0.0), stiffness, FORCE_GAIN))

    def build(gain: float) -> Simulation:
        law = (ImpedanceController(Step(0.0), stiffness, gain) if filter_hz is None else
               ImpedanceLeadLag(Step(0.0), stiffness, gain, *filter_hz))
        return Simulation(actuator, base.load, law, initial)

    return build


def _fastest(poles: np.ndarray) -> float:
    return float(np.max(np.where(np.abs(poles) < 1e-6, -np.inf, poles.real)))


def _max_stiffness(actuator: ActuatorParameters, loop: LeadLagLoop) -> tuple[float, str]:
    """``merit.max_stable_stiffness`` with the filter, and what to add to its note: 0.0 where
    the loop is unstable already at the softest stiffness searched."""
    try:
        limit = max_stable_stiffness(actuator, loop, PAYLOAD)
    except ParameterError:
        return 0.0, " (unstable at every stiffness searched, from 1 lbf/ft)"
    return limit.gain, "" if limit.found else " (stable up to the search's end: a lower bound)"


def _filter(centre: float, ratio: float) -> tuple[float, float]:
    return centre / np.sqrt(ratio), centre * np.sqrt(ratio)


def lead_lag_limits() -> Reproduction:
    """The force gain reachable with and without the lead-lag, on both sets."""
    low, high = (convert(g, "mA/lbf", "A/N") for g in SEARCH_GAINS_MA_PER_LBF)
    gains = np.geomspace(low, high, CURVE_GAINS)
    growth, limits, metrics = {}, {}, []
    for set_name in (THESIS_SET, RIG_SET):
        actuator = load_parameter_set(set_name)
        plain = stability_limit(_builder(actuator, None), low, high)
        limits[(set_name, "none")] = plain
        growth[(set_name, "none")] = np.array(
            [_fastest(rest_poles(_builder(actuator, None)(g))) for g in gains])
        centre = plain.frequency if plain.found and plain.frequency > 0 else FALLBACK_CENTRE
        stiffness_plain = max_stable_stiffness(actuator, ImpedanceLoop(), PAYLOAD)
        for name, ratio in FILTERS.items():
            filter_hz = _filter(centre, ratio)
            build = _builder(actuator, filter_hz)
            limit = stability_limit(build, low, high)
            limits[(set_name, name)] = limit
            growth[(set_name, name)] = np.array([_fastest(rest_poles(build(g))) for g in gains])
            words = (f"unstable from here, a pair at {limit.frequency:.3g} Hz crossing"
                     if limit.found else "stable up to the largest gain searched (a lower "
                     "bound)")
            # The lag is the item's answer: its gain limit under the plain name, as below.
            gain_label = "max_stable_force_gain" + ("" if name == HEADLINE else f".{name}")
            metrics.append(merit_metric(
                ITEM, gain_label, limit.gain, parameter_set=set_name,
                unit="A/N", baseline=plain.gain,
                source="Sec. 6.3.2.1, p. 117, and Sec. 4.4.2's high-frequency oscillation",
                note=f"K_aK_F at which the soft impedance loop (K_x = 30 lbf/ft) goes unstable "
                f"with C(s) = (1 + s/w_z)/(1 + s/w_p), f_z = {filter_hz[0]:.3g} Hz, f_p = "
                f"{filter_hz[1]:.3g} Hz: {words}; "
                f"{convert(limit.gain, 'A/N', 'mA/lbf'):.3g} mA/lbf against "
                f"{convert(plain.gain, 'A/N', 'mA/lbf'):.3g} mA/lbf unfiltered"))
            stiffness, words = _max_stiffness(actuator, LeadLagLoop(*filter_hz))
            # The lag is the item's answer (``ch6.lead_lag.<figure>`` in the summary): the
            # filter that raises the rig's force-gain limit; the lead is a variant.
            label = "max_stable_stiffness" + ("" if name == HEADLINE else f".{name}")
            metrics.append(merit_metric(
                ITEM, label, stiffness, parameter_set=set_name,
                baseline=stiffness_plain.gain,
                source="Sec. 5.5.1: the maximum stable stiffness; Sec. 6.3.2.1's filter",
                note=f"the commanded K_x at which the rest state stops decaying, K_aK_F = 0.1 "
                f"mA/lbf, with the {name.replace('_', ' ')} filter{words}"))
        lag = LeadLagLoop(*_filter(centre, FILTERS[HEADLINE]))
        for figure, value, plain_value, words in (
            ("min_damping", min_damping(actuator, lag), min_damping(actuator),
             "the port's damping at the soft stiffness (merit.min_damping)"),
            ("catch_force_spike", catch_force_spike(actuator, lag), catch_force_spike(actuator),
             "the first impact's spike of Fig. 5-8's catch (merit.catch_force_spike)"),
        ):
            metrics.append(merit_metric(
                ITEM, figure, value, parameter_set=set_name, baseline=plain_value,
                source="Sec. 6.3.2.1's filter on merit's figures",
                note=f"{words}, K_aK_F = 0.1 mA/lbf, with the lag filter"))
    return Reproduction(
        "ch6_lead_lag", "A lead-lag filter in the force loop (item 7)",
        "Section 6.3.2.1: a lead-lag filter in the inner force feedback loop",
        "The soft impedance loop of Sec. 4.4.2 (K_x = 30 lbf/ft, K_v = 0, 0.32 slug, chambers "
        "at 0.8 P_s): the rest state's fastest growth rate along the force gain, without a "
        "filter and with a lead (f_p/f_z = 10) or a lag (f_p/f_z = 1/10) centred on the "
        "unfiltered loop's crossing frequency (59 Hz on the rig set).",
        metrics=metrics, data=LeadLagLimits(gains, growth, limits),
        settings={"sets": f"{THESIS_SET}, {RIG_SET}", "K_x": "30 lbf/ft",
                  "filters": "lead f_p/f_z = 10, lag 1/10, centred on the crossing"},
    )
