"""What a user would write without phact: Fig. 3-14 as one numpy/SciPy rhs under LSODA.

This is the baseline the speed issue asks phact to beat: the five state equations of the
thesis (eqs. 3.18-3.22 with 3.23-3.27) written by hand as ONE plain ``rhs(t, y)`` closure
over plain float parameters, integrated by ``scipy.integrate.solve_ivp(method="LSODA")``
with no events, recorded every 1 ms. It uses no numba and none of phact's kernels or code
paths: phact is imported only to read the parameter VALUES (``load_parameter_set``,
``load_payload``, SI) in :func:`thesis_values`, exactly as ``bench_core.build_simulation``
builds the case (damper installed, thesis payload, supply and payload mass optionally
scaled for a batch, the supply scaled alone as ``with_overrides(supply_pressure=...)``
does, so P_av and rho_av stay at their nominal values).

State y = (x, v, P_L, P_R, z), SI, pressures absolute:

    dx/dt = v                                                             (3.18)
    (m + M_L) dv/dt = A_p (P_L - P_R) - (b + b_L) v - c |v| v
                      - F_slip tanh(v / v_eps)                           (3.19, 3.25)
    dP_L/dt = k P_av / V_L (Q_L - A_p v - R_al (P_L - P_R))               (3.20)
    dP_R/dt = k P_av / V_R (Q_R + A_p v + R_al (P_L - P_R))               (3.21)
    T dz/dt = -z + K_s I,   I = K_aK_x (x_set - x)                        (3.22, 3.32)
    V_L = V* + A_p x,  V_R = V* - A_p x                                   (3.23-3.24)
    Q = C_d w |z| sqrt(2/rho_av |P_up - P|) sgn(P_up - P)                 (3.26-3.27)

with P_up the supply for the left chamber and the exhaust for the right one when z > 0, and
the reverse when z < 0 (a critically lapped four-way spool); c = rho_oil A_h^3 /
(2 (C_do a_d A_d*)^2) is the damper's |v| v coefficient, K_s = z*/I*, K_aK_x = k_x I*/x*
with x* = V*/A_p, and x_set a step of 0.1 x* (14.2 mm) at t = 0.01 s.

What it leaves out, and why that is safe or not for this case:

* **No end stops, no spool travel limit.** The ram moves 14 mm of its +-127 mm stroke and
  the spool reaches about 0.17 z* (I = k_x I* 0.1 = 0.17 I*), so neither limit is touched.
* **No stiction.** The friction is a single smooth level, F_slip tanh(v / v_eps) with
  F_slip the sliding friction (18 N with the damper), and no breakaway level (31 N). A
  smoothed Coulomb law cannot stick: below F_slip a force does not hold the ram still, it
  lets it creep at v = v_eps atanh(F / F_slip). phact's hybrid model (and the thesis's)
  sticks, holds until the force exceeds stiction, breaks away, slides against the lower slip
  level, overshoots and sticks again: the stiction limit cycle (hunting) about the command
  that Fig. 3-14 shows. The smooth model instead creeps into the set point: the valve and
  chambers integrate the position error, so its only equilibrium is x = x_set exactly. Its
  error against phact's reference is this missing limit cycle, not a tolerance problem.
* **No events.** The command step at t = 0.01 s is a jump of the rhs that LSODA meets
  with step rejections. The ram starts at rest at an exact equilibrium (both chambers at
  0.8 P_s, spool at null), where every derivative is zero; LSODA's step is still short when
  the jump comes, so no ``max_step`` is needed (checked: ``max_step=0.01`` moves the final
  position by 5e-8 m and costs 20 % more rhs calls).

Against phact's tight reference (``ScipyReference(rtol=1e-10)`` on the hybrid model): the
reference ram stays stuck until 38 ms, when the force first exceeds stiction, where this
model starts creeping at 19 ms; the two agree to 0.25 mm through the first stroke (t < 0.2
s). From 0.3 s on the reference hunts between 12.7 and 15.8 mm around the 14.2 mm command,
stuck three quarters of the time and slipping at up to 58 mm/s in between, while this
model, after a slightly smaller overshoot (17.1 mm against 17.5 mm), comes back to 13.7 mm
and creeps up to 14.3 mm at under 2 mm/s, near which it stays. The largest position
difference is 2.0 mm (0.80 % of the 254 mm stroke), the final one 1.5 mm: the amplitude of
the limit cycle it cannot have. ``python benchmarks/handwritten_model.py`` prints the
comparison.

The choice of v_eps (:data:`SMOOTHING_VELOCITY`, 1 mm/s): the tanh law acts as a viscous
damper F_slip / v_eps = 18 kN s/m near v = 0, a rate F_slip / (v_eps (m + M_L)) of about
3300 1/s, which makes the equations stiff where the ram is slow (LSODA switches to BDF there
for about a fifth of its steps). A larger v_eps blurs the friction over a larger share of
the motion: the ram peaks at 0.23 m/s, but after 0.3 s this model creeps at under 2 mm/s,
where a 10 mm/s v_eps is barely friction at all. A smaller one stiffens the equations further, which
costs speed, for no gain in accuracy, since the model still cannot stick. 1 mm/s is under
1 % of the peak velocity, the usual rule of thumb. ``python benchmarks/handwritten_model.py
--sweep`` shows the error and the speed against v_eps. Measured (2 cores, load 0.3): the
error is 0.71, 0.78, 0.80, 0.81, 0.82 % of the stroke at v_eps = 10, 3, 1, 0.3, 0.1 mm/s, and
the speed is 340, 338, 338, 296 and 271 times real time. The error does not depend on v_eps,
which shows that it is the missing stiction, not the smoothing.

:func:`simulate_odeint` runs the same rhs at the same tolerances through
``scipy.integrate.odeint``, the older interface to the same ODEPACK LSODA: it keeps the
stepping in Fortran and calls Python only for the rhs, and runs about 2.8 times faster than
``solve_ivp``'s LSODA, which takes each step through Python (960 against 340 times real
time, the same 0.80 % error). The benchmark shows it beside the solve_ivp baseline.

``make_rhs(..., as_list=True)`` unpacks ``y.tolist()`` instead of the array, so that the rhs
computes with Python floats rather than numpy scalars: a call costs about 0.75 us instead
of 2.2 us. It is not part of the baseline (most hand-written models unpack the array), but it
shows how far a careful user gets with SciPy alone: ``solve_ivp`` goes from about 340 to
420 times real time, and ``odeint``, where the rhs is nearly all the cost, from about 950
to 2000, faster than phact's compiled single run on this case. ``python
benchmarks/handwritten_model.py`` prints all four.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.integrate import odeint, solve_ivp

GAIN = 1.7
"""Dimensionless position gain k_x = K_aK_x x*/I* of Fig. 3-14 (eq. 3.32)."""
COMMAND_FRACTION = 0.1
"""Command step, in units of x* = V*/A_p."""
COMMAND_START = 0.01
"""Instant of the command step, s."""
NULL_PRESSURE_FRACTION = 0.8
"""Both chambers start at 0.8 of supply (the spool's null leakage, p. 52 of the thesis)."""
SMOOTHING_VELOCITY = 1e-3
"""v_eps of the smoothed friction F_slip tanh(v / v_eps), m/s (see the module docstring)."""
RTOL = 1e-6
"""solve_ivp's rtol; atol = rtol x the state scale (half stroke, 1 m/s, P_s, P_s, z*)."""
SAMPLE_INTERVAL = 1e-3
"""t_eval spacing, s."""
DURATION = 2.0
"""Simulated time, s."""


@dataclass(frozen=True)
class Values:
    """The plain SI floats the hand-written model needs, nothing else."""

    piston_area: float
    centre_volume: float
    half_stroke: float
    moving_mass: float
    """m + M_L, kg."""
    damping: float
    """b + b_L, N s/m."""
    damper_coefficient: float
    """c of c |v| v, N/(m/s)^2."""
    slip: float
    """F_slip, N."""
    leakage: float
    supply_pressure: float
    exhaust_pressure: float
    heat_capacity_ratio: float
    average_pressure: float
    average_density: float
    port_width: float
    discharge_coefficient: float
    max_spool: float
    spool_gain: float
    spool_time_constant: float
    position_gain: float
    """K_aK_x, A/m."""
    command: float
    """x_set after the step, m."""
    command_start: float

    def initial_state(self) -> np.ndarray:
        """(x, v, P_L, P_R, z) at t = 0: centred, at rest, chambers at 0.8 P_s, spool at null."""
        pressure = NULL_PRESSURE_FRACTION * self.supply_pressure
        return np.array([0.0, 0.0, pressure, pressure, 0.0])

    def state_scale(self) -> np.ndarray:
        """Typical magnitude of each state, for the absolute tolerances."""
        return np.array(
            [self.half_stroke, 1.0, self.supply_pressure, self.supply_pressure, self.max_spool]
        )


@lru_cache(maxsize=1)
def _thesis_fields():
    """phact's thesis1983 parameter set and payload (field values, SI), read once."""
    from phact import THESIS_SET, load_parameter_set, load_payload

    return load_parameter_set(THESIS_SET), load_payload(THESIS_SET)


def thesis_values(supply_scale: float = 1.0, mass_scale: float = 1.0) -> Values:
    """The thesis1983 values (SI) for Fig. 3-14, read from phact's parameter files.

    Only field values are read: every derived quantity (damper coefficient, K_s, x*, the
    gain) is computed here by hand from the fields.
    """
    p, payload = _thesis_fields()
    reference_position = p.centre_chamber_volume / p.piston_area
    orifice = p.damper_discharge_coefficient * p.damper_opening * p.damper_max_orifice_area
    return Values(
        piston_area=p.piston_area,
        centre_volume=p.centre_chamber_volume,
        half_stroke=p.half_stroke,
        moving_mass=p.actuator_mass + mass_scale * payload.mass,
        damping=p.viscous_damping + payload.damping,
        damper_coefficient=p.oil_density * p.hydraulic_piston_area**3 / (2.0 * orifice**2),
        slip=p.slip_with_damper,
        leakage=p.leakage_coefficient,
        supply_pressure=supply_scale * p.supply_pressure,
        exhaust_pressure=p.atmospheric_pressure,
        heat_capacity_ratio=p.heat_capacity_ratio,
        average_pressure=p.average_pressure,
        average_density=p.average_density,
        port_width=p.port_width,
        discharge_coefficient=p.discharge_coefficient,
        max_spool=p.max_spool_position,
        spool_gain=p.max_spool_position / p.rated_current,
        spool_time_constant=p.spool_time_constant,
        position_gain=GAIN * p.rated_current / reference_position,
        command=COMMAND_FRACTION * reference_position,
        command_start=COMMAND_START,
    )


def make_rhs(
    values: Values, smoothing_velocity: float = SMOOTHING_VELOCITY, as_list: bool = False
) -> Callable[[float, np.ndarray], list[float]]:
    """The right-hand side ``rhs(t, y)``: one closure over plain floats, math module only.

    ``as_list`` wraps it to unpack ``y.tolist()`` instead of the array itself: Python floats
    instead of numpy scalars, the one micro-optimization a careful user might add (about
    three times cheaper a call). The baseline is without it.
    """
    area = values.piston_area
    centre = values.centre_volume
    mass = values.moving_mass
    damping = values.damping
    damper = values.damper_coefficient
    slip = values.slip
    leakage = values.leakage
    supply = values.supply_pressure
    exhaust = values.exhaust_pressure
    compliance = values.heat_capacity_ratio * values.average_pressure
    orifice = values.discharge_coefficient * values.port_width
    root = 2.0 / values.average_density
    spool_gain = values.spool_gain
    spool_time = values.spool_time_constant
    gain = values.position_gain
    command = values.command
    start = values.command_start
    v_eps = smoothing_velocity
    sqrt, tanh, copysign = math.sqrt, math.tanh, math.copysign

    def rhs(t, y):
        x, v, p_left, p_right, z = y
        x_set = command if t >= start else 0.0
        current = gain * (x_set - x)
        if z >= 0.0:
            up_left, up_right = supply, exhaust
        else:
            up_left, up_right = exhaust, supply
        area_z = orifice * abs(z)
        d_left = up_left - p_left
        d_right = up_right - p_right
        q_left = copysign(area_z * sqrt(root * abs(d_left)), d_left)
        q_right = copysign(area_z * sqrt(root * abs(d_right)), d_right)
        leak = leakage * (p_left - p_right)
        swept = area * v
        force = (
            area * (p_left - p_right)
            - damping * v
            - damper * abs(v) * v
            - slip * tanh(v / v_eps)
        )
        return [
            v,
            force / mass,
            compliance * (q_left - swept - leak) / (centre + area * x),
            compliance * (q_right + swept + leak) / (centre - area * x),
            (spool_gain * current - z) / spool_time,
        ]

    if as_list:
        return lambda t, y: rhs(t, y.tolist())
    return rhs


@dataclass(frozen=True)
class Run:
    """One hand-written run: the samples and what it cost."""

    time: np.ndarray
    states: np.ndarray
    """Shape (5, samples): x, v, P_L, P_R, z."""
    rhs_calls: int
    wall: float

    @property
    def position(self) -> np.ndarray:
        return self.states[0]


def simulate(
    values: Values,
    duration: float = DURATION,
    rtol: float = RTOL,
    smoothing_velocity: float = SMOOTHING_VELOCITY,
    interval: float = SAMPLE_INTERVAL,
    as_list: bool = False,
) -> Run:
    """Integrate the hand-written model with LSODA; wall time includes building the rhs."""
    start = time.perf_counter()
    rhs = make_rhs(values, smoothing_velocity, as_list)
    t_eval = np.arange(0.0, duration + 0.5 * interval, interval)
    t_eval = t_eval[t_eval <= duration]
    solution = solve_ivp(
        rhs,
        (0.0, duration),
        values.initial_state(),
        method="LSODA",
        t_eval=t_eval,
        rtol=rtol,
        atol=rtol * values.state_scale(),
    )
    wall = time.perf_counter() - start
    if not solution.success:
        raise RuntimeError(f"hand-written LSODA failed: {solution.message}")
    return Run(solution.t, solution.y, int(solution.nfev), wall)


def simulate_odeint(
    values: Values,
    duration: float = DURATION,
    rtol: float = RTOL,
    smoothing_velocity: float = SMOOTHING_VELOCITY,
    interval: float = SAMPLE_INTERVAL,
    as_list: bool = False,
) -> Run:
    """The same rhs and tolerances under ``scipy.integrate.odeint``: LSODA again, driven.

    ``odeint`` hands the whole time grid to ODEPACK's LSODA, which then runs in Fortran
    and calls back into Python only for the rhs; ``solve_ivp``'s LSODA takes every step
    through Python. Shown beside the solve_ivp baseline as the faster thing the same user
    might have written.
    """
    start = time.perf_counter()
    rhs = make_rhs(values, smoothing_velocity, as_list)
    t_eval = np.arange(0.0, duration + 0.5 * interval, interval)
    t_eval = t_eval[t_eval <= duration]
    states, info = odeint(
        rhs,
        values.initial_state(),
        t_eval,
        rtol=rtol,
        atol=rtol * values.state_scale(),
        tfirst=True,
        full_output=True,
    )
    wall = time.perf_counter() - start
    if info["message"] != "Integration successful.":
        raise RuntimeError(f"hand-written odeint failed: {info['message']}")
    return Run(t_eval, states.T, int(info["nfe"][-1]), wall)


def run_member(values: Values, interval: float = SAMPLE_INTERVAL) -> np.ndarray:
    """The positions of one batch member, every ``interval`` s (for worker processes)."""
    return simulate(values, interval=interval).position


# --------------------------------------------------------------------------- self-check


def _reference(supply_scale: float = 1.0, mass_scale: float = 1.0):
    """phact's tight reference of the same case: (time, position, stroke), for the check."""
    from fig3_14 import REFERENCE_RTOL, build_simulation

    from phact import Recording, ScipyReference

    sim = build_simulation(supply_scale, mass_scale)
    trace = sim.run(
        DURATION, ScipyReference(rtol=REFERENCE_RTOL), Recording(interval=sim.default_step() / 2)
    )
    return trace.time, trace["position"], 2.0 * sim.actuator.half_stroke


def compare(run: Run, ref_t, ref_x, stroke: float) -> dict[str, float]:
    """Max and final |x - x_ref|: m and % of the stroke."""
    x_ref = np.interp(run.time, ref_t, ref_x)
    difference = np.abs(run.position - x_ref)
    return {
        "max_error_m": float(difference.max()),
        "max_error_percent_stroke": float(difference.max() / stroke * 100.0),
        "final_error_m": float(abs(run.position[-1] - ref_x[-1])),
        "final_error_percent_stroke": float(abs(run.position[-1] - ref_x[-1]) / stroke * 100.0),
    }


def smoothing_sweep(velocities=(1e-2, 3e-3, 1e-3, 3e-4, 1e-4)) -> list[dict[str, float]]:
    """Error against phact's reference and speed for several v_eps (m/s)."""
    ref_t, ref_x, stroke = _reference()
    values = thesis_values()
    rows = []
    for v_eps in velocities:
        simulate(values, smoothing_velocity=v_eps)
        runs = [simulate(values, smoothing_velocity=v_eps) for _ in range(3)]
        best = min(runs, key=lambda r: r.wall)
        rows.append(
            {
                "v_eps": v_eps,
                "real_time_factor": DURATION / best.wall,
                "rhs_calls": best.rhs_calls,
                **compare(best, ref_t, ref_x, stroke),
            }
        )
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sweep", action="store_true", help="error and speed against v_eps")
    args = parser.parse_args(argv)
    if args.sweep:
        print(f"{'v_eps m/s':>10} {'x real time':>12} {'rhs calls':>10} {'max err %':>10} "
              f"{'max err mm':>11} {'final err mm':>13}")
        for row in smoothing_sweep():
            print(f"{row['v_eps']:>10.0e} {row['real_time_factor']:>12.0f} "
                  f"{row['rhs_calls']:>10d} {row['max_error_percent_stroke']:>10.3f} "
                  f"{row['max_error_m'] * 1e3:>11.2f} {row['final_error_m'] * 1e3:>13.2f}")
        return 0
    ref_t, ref_x, stroke = _reference()
    values = thesis_values()
    for name, integrate, as_list in (
        ("solve_ivp LSODA", simulate, False),
        ("odeint LSODA", simulate_odeint, False),
        ("solve_ivp LSODA, y.tolist()", simulate, True),
        ("odeint LSODA, y.tolist()", simulate_odeint, True),
    ):
        integrate(values, as_list=as_list)
        run = min((integrate(values, as_list=as_list) for _ in range(10)), key=lambda r: r.wall)
        errors = compare(run, ref_t, ref_x, stroke)
        print(
            f"hand-written, {name}: {DURATION / run.wall:.0f} x real time, {run.rhs_calls} rhs "
            f"calls; max |x - x_ref| {errors['max_error_m'] * 1e3:.2f} mm = "
            f"{errors['max_error_percent_stroke']:.2f} % of the stroke, final "
            f"{errors['final_error_m'] * 1e3:.2f} mm"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
