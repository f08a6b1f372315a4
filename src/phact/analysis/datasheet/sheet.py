"""The datasheet assembled: natural, VSA, controlled and measured figures for one actuator.

:func:`datasheet` chooses the model of the controlled figures (the linear model of eqs.
4.3-4.5 where it describes the set's parts, else the compiled system linearized
numerically, :mod:`phact.analysis.testbench.compiled_sheet`), reads each group's quantities
(:mod:`.natural`, :mod:`.vsa`, :mod:`.controlled`) and, unless told not to, runs the
non-linear tests: the step-force impedance map and the coast tests of backdrivability.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from phact.analysis.laws.air_spring import natural_stiffness
from phact.analysis.linear.linearize import linearize
from phact.analysis.testbench.coast_test import coast
from phact.analysis.testbench.impedance_map import impedance_map
from phact.errors import ParameterError
from phact.parameters import ActuatorParameters, Payload
from phact.validation import positive

from .controlled import (
    GAIN_MARGIN,
    Z_WIDTH_DECADES,
    Settings,
    controlled_quantities,
    largest_stable,
    settings,
    z_width_gain_method,
    z_width_method,
)
from .natural import natural_quantities, natural_stiffness_grid
from .quantities import Datasheet, Quantity
from .vsa import force_deflection_curves, vsa_quantities

__all__ = ["CONTROLLERS", "MODELS", "datasheet"]

MODELS = ("auto", "linear", "compiled")
"""Where the controlled numbers come from (``--model``): see :func:`datasheet`."""

CONTROLLERS = ("impedance",)
"""Controllers a datasheet can be drawn for (``--controller``): eq. 5.11's impedance law."""


def datasheet(
    actuator: ActuatorParameters,
    payload: Payload | None = None,
    *,
    controller: str = "impedance",
    force_gain: float | None = None,
    stiffness: float | None = None,
    damping: float | None = None,
    rate: float = 1000.0,
    measure: bool = True,
    model: str = "auto",
) -> Datasheet:
    """The datasheet of ``actuator`` carrying ``payload`` (None: the ram alone).

    Parameters
    ----------
    actuator : ActuatorParameters
        The actuator, SI.
    payload : Payload, optional
        The payload on the ram (M_L kg, b_L N s/m); None (default): the ram alone.
    controller : str, optional
        The controller the controlled figures are read under (``CONTROLLERS``; default
        ``"impedance"``, eq. 5.11).
    force_gain : float, optional
        K_aK_F, A/N, of the impedance law's setting the bandwidths are read at; default
        :func:`default_force_gain`.
    stiffness : float, optional
        K_x, N/m; default half the largest stable K_x.
    damping : float, optional
        K_v, N s/m; default the damping of zeta = 0.7.
    rate : float, optional
        The sample rate of the outer law of the sampled Z-width, Hz, > 0 (default 1000).
    measure : bool, optional
        Also run the non-linear tests (the impedance map and the coast tests) besides the
        linear model (default True).
    model : str, optional
        Where the controlled numbers come from (``MODELS``): ``"linear"`` (eqs. 4.3-4.5),
        ``"compiled"`` (the compiled system linearized numerically,
        :mod:`phact.analysis.testbench.compiled_sheet`) or ``"auto"`` (default), the linear
        model where it describes the set's parts, else compiled; each quantity's ``method``
        says which.

    Returns
    -------
    Datasheet
        Its quantities (SI, each with its method) and the curves its figures draw.

    Raises
    ------
    ParameterError
        For an unknown controller or model, a rate that is not > 0 Hz, or ``"linear"`` for a
        set with parts the linear model does not describe.
    """
    if controller not in CONTROLLERS:
        raise ParameterError("controller", controller, "must be one of " + ", ".join(CONTROLLERS))
    if model not in MODELS:
        raise ParameterError("model", model, "must be one of " + ", ".join(MODELS))
    positive("rate", rate, 'must be a sample rate > 0 in Hz, e.g. "1 kHz"')
    compiled = model == "compiled" or (model == "auto" and not actuator.thesis_parts)
    if model == "linear" and not actuator.thesis_parts:
        raise ParameterError("model", model, f"{actuator.name} has parts the linear model "
                             "(eqs. 4.3-4.5) does not describe: use compiled (or auto)")
    supplies, positions, grid = natural_stiffness_grid(actuator)
    quantities = natural_quantities(actuator, payload, grid)
    if compiled:
        setting, controlled, maps, magnitudes, frequency, top = _compiled(
            actuator, payload, force_gain, stiffness, damping, rate)
    else:
        lp = linearize(actuator, payload)
        setting = settings(actuator, lp, force_gain, stiffness, damping)
        controlled, maps, magnitudes, frequency, _ = controlled_quantities(lp, setting, rate)
        top = largest_stable(lp, setting.force_gain, 0.01 * lp.air_stiffness, vary="stiffness")
    quantities += vsa_quantities(actuator, payload, setting.force_gain, setting.stiffness,
                                 setting.damping)
    quantities += controlled
    rows: list[dict[str, Any]] = []
    if measure:
        extra, rows = _measured(actuator, payload, top, setting)
        quantities += extra
    return Datasheet(
        actuator.name, controller, quantities, positions, supplies, grid,
        frequency, magnitudes[0], magnitudes[1], maps, rows,
        "compiled" if compiled else "linear", force_deflection_curves(actuator),
    )


def _compiled(
    actuator: ActuatorParameters, payload: Payload | None, force_gain: float | None,
    stiffness: float | None, damping: float | None, rate: float,
) -> tuple[Settings, list[Quantity], Any, Any, Any, float]:
    """The controlled group on the compiled system, its Z-width rows explained as the linear
    model's are (which gain, and why the sampled map reaches further where it does)."""
    from phact.analysis.testbench.compiled_sheet import COMPILED, CompiledModel

    lp = linearize(actuator.with_thesis_parts(), payload)
    system = CompiledModel(actuator, 0.0 if payload is None else payload.mass, lp)
    setting = Settings(*system.settings(force_gain, stiffness, damping, GAIN_MARGIN))
    rows, maps, magnitudes, frequency, top = system.controlled(
        setting.force_gain, setting.stiffness, setting.damping, setting.why, rate,
        Z_WIDTH_DECADES)
    controlled = [Quantity(*row) for row in rows]
    zw_gain = next(q.value for q in controlled if q.name == "z_width_force_gain")
    # The Z-width gain row always has a value (the gain the port is read at).
    port = system.port(zw_gain)  # type: ignore[arg-type]
    how = f"{COMPILED}, every part of the set"
    for index, q in enumerate(controlled):
        if q.name == "z_width_force_gain":
            method = z_width_gain_method(setting.force_gain, zw_gain,  # type: ignore[arg-type]
                                         system.port(setting.force_gain), how)
        elif q.name.startswith("z_width_stiffness_"):
            method = z_width_method(port, maps, q.name.rsplit("_", 1)[1], rate) + f" ({how})"
        else:
            continue
        controlled[index] = dataclasses.replace(q, method=method)
    return setting, controlled, maps, magnitudes, frequency, top


def _measured(actuator: ActuatorParameters, payload: Payload | None, top: float,
              setting: Settings) -> tuple[list[Quantity], list[dict[str, Any]]]:
    """The non-linear model's step-force map at the force gain, and the coast tests."""
    mass = 0.0 if payload is None else payload.mass
    natural = natural_stiffness(actuator)
    # K_x from a tenth of the air spring to ``top``, the largest the small-signal model finds
    # stable at the force gain (at most 100 times the air spring): the non-linear model says
    # how much holds.
    high = min(top, 100.0 * natural) if top > 0 else natural
    stiffnesses = np.geomspace(0.1 * natural, max(high, 0.2 * natural), 4)
    dampings = (0.0, setting.damping) if setting.damping > 0 else (0.0,)
    measured = impedance_map(
        actuator, stiffnesses=stiffnesses, dampings=dampings, force_gains=(setting.force_gain,),
        supply_pressures=(actuator.supply_pressure,), payload_mass=mass,
    )
    rows = measured.rows
    settled = measured.settled_rows()
    damped = [r["measured_damping"] for r in measured.stable_rows()
              if math.isfinite(r["measured_damping"])]
    how = "non-linear model, step-force map (impedance_map) at K_aK_F"
    q = [
        Quantity("measured_stiffness_min", "measured stiffness, least", min(
            (r["measured_stiffness"] for r in settled), default=None), "N/m", "measured", how),
        Quantity("measured_stiffness_max", "measured stiffness, greatest", max(
            (r["measured_stiffness"] for r in settled), default=None), "N/m", "measured", how),
        Quantity("measured_damping_min", "measured damping, least", min(damped, default=None),
                 "N*s/m", "measured", how),
        Quantity("measured_damping_max", "measured damping, greatest", max(damped, default=None),
                 "N*s/m", "measured", how),
    ]
    opened, forced = coast(actuator, force_gains=(0.0, setting.force_gain), payload_mass=mass)
    for key, test, label in (("open_loop", opened, "open loop"),
                             ("force_feedback", forced, "pure force feedback")):
        force = test.equivalent_damping * test.push_velocity
        q.append(Quantity(f"backdrive_force_{key}", f"backdrive force, {label}", force, "N",
                          "measured", f"coast test: M v0^2/distance at v0 = "
                          f"{test.push_velocity} m/s (equivalent damping x v0)"))
    return q, rows

