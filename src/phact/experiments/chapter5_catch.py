"""Catching a free mass (Sec. 5.5.2, Figs. 5-7 and 5-8): the open loop and the impedance law.

A free 0.53 slug mass strikes the ram through the load cell's stiffness; the open-loop air
spring and the impedance controller (eq. 5.11) at the same stiffness catch it. The non-linear
model stands in for the lost hardware traces, on the same rig as the other dynamic tests
(:func:`phact.experiments.chapter5_dynamics.stand_in_actuator`: thesis1983 with its friction,
the damper removed). The text gives neither the mass's speed nor the contact's damping: the
module's constants below are the choices, each saying why.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from phact.analysis.laws.air_spring import model_stiffness
from phact.analysis.linear.impedance import critical_force_gain
from phact.analysis.linear.linearize import linearize
from phact.analysis.testbench.energy import mechanical_energy
from phact.control import Controller, OpenLoop
from phact.control.impedance import ImpedanceController
from phact.engine import Recording
from phact.errors import ParameterError
from phact.experiments.base import FigureData, Metric, Reproduction
from phact.experiments.base import thesis_metric as _metric
from phact.experiments.chapter5_dynamics import stand_in_actuator
from phact.loads import RigidPayload
from phact.loads.free_mass import FreeMass
from phact.parameters import THESIS_SET, ActuatorParameters
from phact.result import SimulationResult
from phact.signals import Step
from phact.simulation import InitialState, Simulation, run_batch
from phact.units import convert
from phact.validation import positive

__all__ = [
    "APPROACH_SPEED",
    "CATCH_FORCE_GAINS",
    "CATCH_MASS",
    "CONTACT_DAMPING_RATIO",
    "CONTACT_STIFFNESS",
    "CatchSummary",
    "Catches",
    "catch_impedance",
    "catch_open_loop",
    "catch_simulation",
    "contact_damping_at_ratio",
    "summarize_catch",
]


CATCH_MASS = convert(0.53, "slug", "kg")
"""Sec. 5.5.2, p. 98: "the free mass (0.53 slugs)"."""

APPROACH_SPEED = convert(1.0, "ft/s", "m/s")
"""The free mass's speed toward the ram, 1 ft/s (0.305 m/s; the text gives none): the air
spring stops it in about 0.26 in, well inside the 5 in half stroke."""

CONTACT_STIFFNESS = convert(500.0 / 0.005, "lbf/in", "N/m")
"""The load cell's stiffness, 500 lbf at its 0.005 in maximum deflection (Section 2.4, the
Lebow 3132): 1.75e7 N/m."""

CONTACT_DAMPING_RATIO = 0.3
"""Damping of the mass-on-load-cell contact as a fraction of critical for the ram and the
mass on it, 2 zeta sqrt(k_c m M/(m + M)): a coefficient of restitution of about 0.37, a hard
but not elastic metal contact (the text gives none; zero would leave the contact chattering)."""

CONTACT_GAP = 1e-3
"""The mass starts 1 mm from the load cell, so the impact comes at about 3.3 ms."""

CATCH_DURATION = 0.3
CATCH_RECORD_INTERVAL = 2e-5
"""20 us samples: about 30 per contact of 0.65 ms, so the recorded spike is within 1 %."""

CATCH_FORCE_GAINS = (convert(0.1, "mA/lbf", "A/N"), convert(1.0, "mA/lbf", "A/N"))
"""Fig. 5-8's "different force gains", K_aK_F = 0.1 and 1.0 mA/lbf (k_f = 1.35 and 13.5):
a moderate one, stable with or without the mass, and a large one, beyond the linear model's
limit at this stiffness without velocity feedback (about 0.35 mA/lbf)."""


def _lbf_ft(value: float) -> float:
    return convert(value, "N/m", "lbf/ft")


def _milliamp_per_lbf(value: float) -> float:
    return convert(value, "A/N", "mA/lbf")


# ----- the catch ------------------------------------------------------------------------


def contact_damping_at_ratio(actuator: ActuatorParameters, mass: float = CATCH_MASS,
                             ratio: float = CONTACT_DAMPING_RATIO,
                             stiffness: float = CONTACT_STIFFNESS) -> float:
    """The contact's damping [N s/m] at ``ratio`` of critical, 2 zeta sqrt(k_c m M/(m + M))."""
    reduced = actuator.actuator_mass * mass / (actuator.actuator_mass + mass)
    return 2.0 * ratio * math.sqrt(stiffness * reduced)


def catch_simulation(
    actuator: ActuatorParameters,
    controller: Controller,
    approach_speed: float = APPROACH_SPEED,
    mass: float = CATCH_MASS,
    contact_stiffness: float = CONTACT_STIFFNESS,
    contact_damping: float | None = None,
) -> Simulation:
    """A free ``mass`` [kg] moving at ``approach_speed`` [m/s] toward the ram at rest, centred,
    chambers at the null pressure; ``controller`` drives the valve (e.g. ``OpenLoop`` at zero
    current). The mass starts ``CONTACT_GAP`` from the load cell on the +x side; the contact
    is ``contact_stiffness`` [N/m] with ``contact_damping`` [N s/m] (default: the
    ``CONTACT_DAMPING_RATIO`` of critical, :func:`contact_damping_at_ratio`)."""
    positive("approach_speed", approach_speed,
             "must be a positive speed toward the ram, m/s (e.g. 0.3)")
    damping = (contact_damping_at_ratio(actuator, mass, stiffness=contact_stiffness)
               if contact_damping is None else contact_damping)
    load = FreeMass(mass=mass, position=CONTACT_GAP, velocity=-approach_speed,
                    contact_stiffness=contact_stiffness, contact_damping=damping, side=1)
    return Simulation(actuator, load, controller, InitialState.at_null(actuator))


@dataclass(frozen=True)
class CatchSummary:
    """What a catch did, SI: forces, travel, impacts and the energy the mass took away."""

    peak_force: float
    """Largest interaction force F_td (the spike at impact) [N]."""
    peak_displacement: float
    """Farthest the ram was pushed from where it started [m]."""
    impact_times: tuple[float, ...]
    """Times at which the mass and the load cell came into contact [s]."""
    impact_speeds: tuple[float, ...]
    """Closing speed of mass and ram at each contact's first sample [m/s]."""
    impact_peaks: tuple[float, ...]
    """Largest interaction force of each contact [N]: the spike each impact makes."""
    separation_time: float
    """When the last contact ended [s] (NaN if still in contact at the end)."""
    energy_returned: float
    """Kinetic energy the mass leaves with over what it came with [-] (NaN if in contact)."""
    departure_velocity: float
    """The mass's velocity at the end, + away from the ram [m/s]."""
    energy_lost: float
    """Initial minus final total mechanical energy (``phact.analysis.testbench.energy``) [J]."""

    @property
    def impacts(self) -> int:
        """Number of contact onsets."""
        return len(self.impact_times)


@dataclass(frozen=True)
class Catches(FigureData):
    """Figs. 5-7 and 5-8: what each catch did, beside its run."""

    summaries: dict[str, CatchSummary]
    """Each catch's impacts, spike and energy by the run's label; the figure marks the
    contact onsets (``impact_times``, s) under the spike."""


def summarize_catch(result: SimulationResult) -> CatchSummary:
    """Impacts, spike, travel and energy of a catch run (a ``FreeMass`` load)."""
    load = result.simulation.load
    if not isinstance(load, FreeMass):
        raise ParameterError("result.simulation.load", type(load).__name__,
                             "must be a FreeMass: only a free mass can be caught")
    t = np.asarray(result.time)
    x = np.asarray(result["position"])
    compression = load.side * (x - np.asarray(result["mass_position"]))
    touching = compression > 0.0
    onsets = np.nonzero(touching[1:] & ~touching[:-1])[0] + 1
    if touching[0]:
        onsets = np.concatenate([[0], onsets])
    ends = np.nonzero(~touching[1:] & touching[:-1])[0] + 1
    in_contact_at_end = bool(touching[-1])
    force = np.asarray(result["sensor_force"])
    closing = load.side * (np.asarray(result["velocity"]) - np.asarray(result["mass_velocity"]))
    bounds = [*onsets[1:], t.size]
    departure = load.side * float(result["mass_velocity"][-1])
    incoming = load.kinetic_energy()
    energy = mechanical_energy(result).total
    return CatchSummary(
        peak_force=float(np.max(force)),
        peak_displacement=float(np.max(np.abs(x - x[0]))),
        impact_times=tuple(float(v) for v in t[onsets]),
        impact_speeds=tuple(float(v) for v in closing[onsets]),
        impact_peaks=tuple(float(np.max(force[a:b])) for a, b in zip(onsets, bounds,
                                                                      strict=True)),
        separation_time=math.nan if in_contact_at_end or ends.size == 0 else float(t[ends[-1]]),
        energy_returned=math.nan if in_contact_at_end
        else 0.5 * load.mass * departure**2 / incoming,
        departure_velocity=departure,
        energy_lost=float(energy[0] - energy[-1]),
    )


def _catch_metrics(key: str, label: str, summary: CatchSummary, source: str) -> list[Metric]:
    prefix = f"{key}.{label}" if label else key
    impacts = "; ".join(
        f"{1e3 * t:.1f} ms at {convert(v, 'm/s', 'ft/s'):.2f} ft/s, "
        f"{convert(f, 'N', 'lbf'):.0f} lbf"
        for t, v, f in list(zip(summary.impact_times, summary.impact_speeds,
                                summary.impact_peaks, strict=True))[:6])
    return [
        _metric(f"{prefix}.peak_force", summary.peak_force, "N", "lbf", source,
                note="the spike as the ram, piston and load cell are accelerated by the impact"),
        _metric(f"{prefix}.peak_displacement", summary.peak_displacement, "m", "in", source,
                note="farthest the mass pushed the ram"),
        Metric(f"{prefix}.impacts", float(summary.impacts), "1", source,
               note=f"contact onsets (time, closing speed, spike): {impacts}"),
        _metric(f"{prefix}.reimpact_peak_force",
                max(summary.impact_peaks[1:], default=0.0), "N", "lbf", source,
                note="largest spike of the impacts after the first: the ram bounced or "
                "'jumped' ahead of the mass and was struck again"),
        Metric(f"{prefix}.energy_returned", summary.energy_returned, "1", source,
               note="kinetic energy the mass leaves with over what it came with "
               f"(departing at {convert(summary.departure_velocity, 'm/s', 'ft/s'):.3g} ft/s)"),
    ]


def _catch_settings(actuator: ActuatorParameters) -> dict[str, str]:
    return {
        "actuator": f"{THESIS_SET}, damper removed, friction kept; ram centred, chambers at "
                    "80 % of supply",
        "mass": f"{convert(CATCH_MASS, 'kg', 'slug'):g} slug at "
                f"{convert(APPROACH_SPEED, 'm/s', 'ft/s'):g} ft/s toward the ram",
        "contact": f"load cell {convert(CONTACT_STIFFNESS, 'N/m', 'lbf/in'):.4g} lbf/in, "
                   f"{CONTACT_DAMPING_RATIO:g} of critical damping "
                   f"({contact_damping_at_ratio(actuator):.4g} N s/m)",
    }


def catch_open_loop() -> Reproduction:
    """Fig. 5-7: the sealed, open-loop air spring catches the free mass."""
    actuator = stand_in_actuator()
    result = catch_simulation(actuator, OpenLoop(Step(0.0))).run(
        CATCH_DURATION, recording=Recording(interval=CATCH_RECORD_INTERVAL))
    summary = summarize_catch(result)
    natural = model_stiffness(actuator)
    source = "Sec. 5.5.2, p. 99 (Fig. 5-7)"
    metrics = [
        *_catch_metrics("fig5_7", "", summary, source),
        _metric("fig5_7.natural_stiffness", natural, "N/m", "lbf/ft",
                "Sec. 5.2.1, eq. 5.3 with the model's k P_av",
                note="A_p^2/C_air = 2 k P_av A_p^2/V*: the air spring the mass meets (eq. 5.3 "
                "at the 100 psia chamber pressure instead of P_av = 80 psia: 648 lbf/ft)"),
    ]
    return Reproduction(
        "fig5_7", "The open-loop actuator catching a mass",
        "Figure 5-7: Open-loop actuator catching a mass.",
        "A free 0.53 slug mass at 1 ft/s strikes the load cell of the open-loop actuator "
        "(zero current: the critically lapped spool at null seals the chambers). The force "
        "spikes as the ram, piston and load cell are accelerated, the two masses then move "
        "together on the air spring and part when the ram, slowed by friction and damping "
        "near its equilibrium, can no longer keep up with the mass.",
        runs={"open loop (zero current)": result}, metrics=metrics,
        data=Catches({"open loop (zero current)": summary}),
        settings=_catch_settings(actuator),
    )


def catch_impedance(force_gains: tuple[float, ...] = CATCH_FORCE_GAINS) -> Reproduction:
    """Fig. 5-8: the impedance controller, tuned to the natural stiffness with K_v = 0,
    catches the same mass at each force gain [A/N]."""
    actuator = stand_in_actuator()
    stiffness = model_stiffness(actuator)
    free_ram = linearize(actuator)
    with_mass = linearize(actuator, RigidPayload(mass=CATCH_MASS))
    sims, labels = [], []
    for gain in force_gains:
        controller = ImpedanceController(Step(0.0), stiffness=stiffness, force_gain=gain)
        sims.append(catch_simulation(actuator, controller))
        labels.append(f"K_aK_F = {_milliamp_per_lbf(gain):.3g} mA/lbf")
    results = run_batch(sims, CATCH_DURATION, recording=Recording(interval=CATCH_RECORD_INTERVAL))
    runs, summaries, metrics = {}, {}, []
    source = "Sec. 5.5.2, pp. 99-100 (Fig. 5-8)"
    for label, gain, result in zip(labels, force_gains, results, strict=True):
        summary = summarize_catch(result)
        runs[label], summaries[label] = result, summary
        key = f"kf{_milliamp_per_lbf(gain):.3g}".replace(".", "p")  # dots split metric names
        metrics += _catch_metrics("fig5_8", key, summary, source)
    for name, lp in (("free_ram", free_ram), ("with_mass", with_mass)):
        limit = critical_force_gain(lp, stiffness, 0.0, spool_dynamics=True)
        words = ("the ram alone (after the mass has left)" if name == "free_ram"
                 else "the ram carrying the 0.53 slug mass rigidly")
        metrics.append(_metric(
            f"fig5_8.critical_force_gain_{name}", limit.gain, "A/N", "mA/lbf",
            "Sec. 5.5.2, p. 100: the large gain 'actually degrades performance'",
            note=f"linear model, spool lag included, K_x = {_lbf_ft(stiffness):.4g} lbf/ft, "
            f"K_v = 0, {words}",
        ))
    return Reproduction(
        "fig5_8", "The impedance-controlled actuator catching a mass",
        "Figure 5-8: Impedance controlled actuator catching a mass.",
        "The same catch with the impedance controller at the open loop's natural stiffness "
        f"({_lbf_ft(stiffness):.0f} lbf/ft), no velocity feedback, at a moderate and a large "
        "force gain. The spike is set by the load cell and the ram's mass within 0.7 ms, "
        "faster than the 8 ms spool can answer, so the force loop cannot lower it (the text "
        "reports it 'slightly' lower). In both runs, as in the open loop, the ram is thrown "
        "ahead of the mass and struck again; at the large gain the ram stays away longer "
        "(second impact at 12.5 ms instead of 8.6 ms) but is struck more softly, so the "
        "model shows the text's 'jump' only weakly. The large gain lies beyond the linear "
        "model's stability limit: it returns most of the energy and leaves the ram "
        "oscillating once the mass has gone.",
        runs=runs, metrics=metrics,
        data=Catches(summaries),
        settings={**_catch_settings(actuator),
                  "controller": f"K_x = {_lbf_ft(stiffness):.4g} lbf/ft (natural), K_v = 0"},
    )
