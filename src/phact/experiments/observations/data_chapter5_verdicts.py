"""The verdicts of chapter 5's observations, from the numbers ``data_chapter5`` measures and
Table 5-I's map and chapter 6's figures of merit report."""

from __future__ import annotations

import math

from phact.experiments.observations.base import (
    Values,
    data_names,
    fmt,
    grade,
    judges,
    rising,
    within,
)
from phact.units import convert

DECAY = "5_2_1.restoring_force_decays"
NO_RETURN = "6_2_2_1.no_return_after_displacement"
POSITION = "5_2_1.stiffness_rises_to_the_ends"
PRESSURE = "5_2_1.stiffness_rises_with_pressure"
DAMPING = "5_2_2.minimum_damping_7"
LEAK = "5_2_2.maximum_damping_leakage"
LOAD = "5_3.constant_load_held_stiffly"
HOLD = "5_3.held_displacement_winds_up"
RANGE = "5_5_1.range_three_times_natural"
ENDS = "5_5_1.stiffness_independent_of_position"
EXTREMES = "5_5_1.less_stable_at_extremes"
SUPPLY = "5_5_1.low_supply_improves_compliance"
STIFF_END = "5_5_1.stiff_end_low_frequency"
KV = "5_5_1.large_kv_excites_high_frequency"
SECOND = "5_5_2.looks_second_order"
BUNGEE = "5_5_2.bungee_tracking"
CATCH = "5_5_2.catch_spike_then_coupled"
SPIKE = "5_5_2.force_feedback_reduces_spike_slightly"
JUMP = "5_5_2.high_gain_jumps_away"
HIGH = "4_4_2.high_frequency_oscillation"

PSIA = ("40psia", "80psia", "125psia")
FRACTIONS = (0.0, 0.45, 0.9)
ENDS_AT = ("-0.8", "+0", "+0.8")


def _lbf_ft(value: float) -> str:
    return fmt(convert(value, "N/m", "lbf/ft"), "lbf/ft")


@judges("observation.5_2_1.restoring_force_decays", data_names(DECAY, "fall_in_5s"))
def _decay(v: Values) -> tuple[str, str]:
    fall = v.data(DECAY, "fall_in_5s")
    return (grade(fall >= 0.20, fall >= 0.05),
            f"the restoring force falls {fmt(100 * fall, '%', 2)} within 5 s")


@judges("observation.6_2_2_1.no_return_after_displacement", data_names(NO_RETURN, "returned"))
def _no_return(v: Values) -> tuple[str, str]:
    back = v.data(NO_RETURN, "returned")
    return (grade(back < 0.5, back < 0.9),
            f"comes back {fmt(100 * back, '%', 2)} of the way 3 s after release")


@judges("observation.5_2_1.stiffness_rises_to_the_ends",
        data_names(POSITION, *(f"at_{f:g}" for f in FRACTIONS)))
def _ends(v: Values) -> tuple[str, str]:
    values = [v.data(POSITION, f"at_{f:g}") for f in FRACTIONS]
    increasing = rising(values)
    return (grade(increasing and values[-1] >= 2.0 * values[0], increasing),
            ", ".join(f"{_lbf_ft(k)} at {f:g}" for k, f in zip(values, FRACTIONS, strict=True))
            + " of the half stroke")


@judges("observation.5_2_1.stiffness_rises_with_pressure",
        data_names(PRESSURE, *(f"{p}.{q}" for p in PSIA for q in ("measured", "eq_5_3"))))
def _pressure(v: Values) -> tuple[str, str]:
    measured = [v.data(PRESSURE, f"{p}.measured") for p in PSIA]
    ideal = [v.data(PRESSURE, f"{p}.eq_5_3") for p in PSIA]
    increasing = rising(measured)
    close = all(within(m / i, 0.7, 1.3) for m, i in zip(measured, ideal, strict=True))
    return (grade(increasing and close, increasing),
            "; ".join(f"{p}: {_lbf_ft(m)} against eq. 5.3's {_lbf_ft(i)}"
                      for p, m, i in zip(PSIA, measured, ideal, strict=True)))


@judges("observation.5_2_2.minimum_damping_7", data_names(DAMPING, "full_open"))
def _least_damping(v: Values) -> tuple[str, str]:
    b = convert(v.data(DAMPING, "full_open"), "N*s/m", "lbf*s/ft")
    return grade(within(b, 5.25, 8.75), within(b, 3.5, 14.0)), f"{fmt(b, 'lbf s/ft')}"


@judges("observation.5_2_2.maximum_damping_leakage",
        data_names(DAMPING, "full_open") + data_names(LEAK, "closed"))
def _most_damping(v: Values) -> tuple[str, str]:
    closed, full = v.data(LEAK, "closed"), v.data(DAMPING, "full_open")
    finite = math.isfinite(closed) and closed < 100.0 * full
    measured = (f"{fmt(convert(closed, 'N*s/m', 'lbf*s/ft'), 'lbf s/ft')} at a_d = 0.01, "
                f"{fmt(closed / full)} x full open")
    # The damper's law (eq. 3.25) has no leakage path: a finite value is the test's limit.
    return ("partly" if finite else "not reproduced"), measured + (
        "; phact's damper has no oil leakage (eq. 3.25), so a finite value comes from the "
        "test, not from leakage")


@judges("observation.5_3.constant_load_held_stiffly", data_names(LOAD, "stiffness", "natural"))
def _load(v: Values) -> tuple[str, str]:
    k, natural = v.data(LOAD, "stiffness"), v.data(LOAD, "natural")
    return (grade(k >= 3.0 * natural, k > natural),
            f"static stiffness {_lbf_ft(k)} = {fmt(k / natural)} x the natural {_lbf_ft(natural)}")


@judges("observation.5_3.held_displacement_winds_up",
        data_names(HOLD, "final_force", "force_at_0.3s", "force_at_2s"))
def _hold(v: Values) -> tuple[str, str]:
    early, middle, final = (v.data(HOLD, q) for q in ("force_at_0.3s", "force_at_2s",
                                                       "final_force"))
    grows = middle > early
    settles = abs(final - middle) <= 0.05 * abs(final)
    lbf = convert(final, "N", "lbf")
    return (grade(grows and settles and within(lbf, 102.0, 138.0), grows and settles),
            f"{fmt(convert(early, 'N', 'lbf'), 'lbf')} at 0.3 s, "
            f"{fmt(convert(middle, 'N', 'lbf'), 'lbf')} at 2 s, {fmt(lbf, 'lbf')} at 3 s")


@judges("observation.5_5_1.range_three_times_natural",
        ("impedance.max_stable_stiffness", "impedance.min_stiffness",
         *data_names(RANGE, "natural")))
def _range(v: Values) -> tuple[str, str]:
    top, bottom = v["impedance.max_stable_stiffness"], v["impedance.min_stiffness"]
    natural = v.data(RANGE, "natural")
    stiff, soft = top > 3.0 * natural, bottom < 0.1 * natural
    return (grade(stiff and soft, stiff or soft),
            f"{_lbf_ft(bottom)} to {_lbf_ft(top)}: {fmt(bottom / natural)} to "
            f"{fmt(top / natural)} x the natural {_lbf_ft(natural)}")


@judges("observation.5_5_1.stiffness_independent_of_position",
        data_names(ENDS, *(f"{k}_{a}" for k in ("at", "natural") for a in ENDS_AT)))
def _position(v: Values) -> tuple[str, str]:
    controlled = [v.data(ENDS, f"at_{a}") for a in ENDS_AT]
    natural = [v.data(ENDS, f"natural_{a}") for a in ENDS_AT]
    settled = all(math.isfinite(k) and k > 0.0 for k in controlled)
    spread = max(controlled) / min(controlled) - 1.0 if settled else math.inf
    varies = max(natural) / min(natural) > 2.0
    return (grade(spread <= 0.10 and varies, spread <= 0.25),
            f"controlled {', '.join(_lbf_ft(k) for k in controlled)} at -0.8, 0, +0.8 of the "
            f"half stroke ({fmt(100 * spread, '%', 2)} apart); natural "
            f"{', '.join(_lbf_ft(k) for k in natural)}")


@judges("observation.5_5_1.less_stable_at_extremes",
        data_names(EXTREMES, *(f"at_{a}" for a in ENDS_AT)))
def _extremes(v: Values) -> tuple[str, str]:
    low, centre, high = (v.data(EXTREMES, f"at_{a}") for a in ENDS_AT)
    worst = min(low, high)
    return (grade(worst < 0.9 * centre, worst < centre),
            f"force-gain limit {fmt(convert(centre, 'A/N', 'mA/lbf'), 'mA/lbf')} centred, "
            f"{fmt(convert(low, 'A/N', 'mA/lbf'), 'mA/lbf')} and "
            f"{fmt(convert(high, 'A/N', 'mA/lbf'), 'mA/lbf')} at -0.8 and +0.8")


@judges("observation.5_5_1.compliant_end_limit",
        ("impedance.compliant_end.max_stable_force_gain", "impedance.compliant_end.min_damping",
         *data_names(HIGH, "nominal.limit")))
def _compliant(v: Values) -> tuple[str, str]:
    mapped = v["impedance.compliant_end.max_stable_force_gain"]
    limit = v.data(HIGH, "nominal.limit")
    damping = v["impedance.compliant_end.min_damping"]
    ratio = mapped / limit if math.isfinite(limit) else 0.0
    return (grade(within(ratio, 0.7, 1.3) and damping > 0.0, within(ratio, 0.5, 2.0)),
            f"the map's highest stable gain {fmt(convert(mapped, 'A/N', 'mA/lbf'), 'mA/lbf')} "
            f"= {fmt(ratio)} x the small-signal limit; least damping "
            f"{fmt(convert(damping, 'N*s/m', 'lbf*s/ft'), 'lbf s/ft')}")


@judges("observation.5_5_1.low_supply_improves_compliance",
        (*data_names(SUPPLY, "nominal.natural", "low.natural"),
         *data_names(HIGH, "nominal.limit"),
         "observation_data.4_4_2.low_supply_higher_gain.low_supply.limit"))
def _supply(v: Values) -> tuple[str, str]:
    softer = v.data(SUPPLY, "low.natural") < v.data(SUPPLY, "nominal.natural")
    nominal = v.data(HIGH, "nominal.limit")
    low = v["observation_data.4_4_2.low_supply_higher_gain.low_supply.limit"]
    higher = math.isfinite(nominal) and low > nominal
    both = all(f"observation_data.{SUPPLY}.{n}.backdrive" in v for n in ("nominal", "low"))
    easier = both and v.data(SUPPLY, "low.backdrive") < v.data(SUPPLY, "nominal.backdrive")
    shown = (f"natural {_lbf_ft(v.data(SUPPLY, 'low.natural'))} at 24.7 psia against "
             f"{_lbf_ft(v.data(SUPPLY, 'nominal.natural'))}; force limit "
             f"{'higher' if higher else 'not higher'}; backdrive force "
             + (f"{fmt(convert(v.data(SUPPLY, 'low.backdrive'), 'N', 'lbf'), 'lbf')} against "
                f"{fmt(convert(v.data(SUPPLY, 'nominal.backdrive'), 'N', 'lbf'), 'lbf')}"
                if both else "not measured (no force-loop limit at one supply)"))
    held = softer + higher + easier
    return grade(held == 3, held == 2), shown


@judges("observation.5_5_1.stiff_end_low_frequency", data_names(STIFF_END, "max_stiffness"))
def _stiff_end(v: Values) -> tuple[str, str]:
    if f"observation_data.{STIFF_END}.swing" not in v:
        return "not reproduced", "no largest stable stiffness to go past"
    f, swing = v.data(STIFF_END, "frequency"), v.data(STIFF_END, "swing")
    low, large = math.isfinite(f) and f < 10.0, swing > 0.01
    return (grade(low and large, low or large),
            f"at 1.3 x {_lbf_ft(v.data(STIFF_END, 'max_stiffness'))} the pair grows at "
            f"{fmt(f, 'Hz')}; a step force swings {fmt(swing * 1e3, 'mm')} peak to peak")


@judges("observation.5_5_1.velocity_feedback_marginal_when_stiff",
        ("impedance.max_stable_stiffness", "impedance.max_stable_stiffness_with_velocity_feedback",
         "impedance.stiffness_at_top_force_gain"))
def _kv_marginal(v: Values) -> tuple[str, str]:
    without = v["impedance.max_stable_stiffness"]
    with_kv = v["impedance.max_stable_stiffness_with_velocity_feedback"]
    at_top = v["impedance.stiffness_at_top_force_gain"]
    marginal = within(with_kv / without, 0.9, 1.25)
    lowering = without >= 1.25 * at_top
    return (grade(marginal and lowering, marginal),
            f"with K_v {_lbf_ft(with_kv)}, without {_lbf_ft(without)}; at the grid's highest "
            f"force gain {_lbf_ft(at_top)}")


@judges("observation.5_5_1.large_kv_excites_high_frequency",
        (*data_names(KV, "with_kv.limit", "with_kv.frequency"), *data_names(HIGH, "nominal.limit")))
def _kv(v: Values) -> tuple[str, str]:
    with_kv, without = v.data(KV, "with_kv.limit"), v.data(HIGH, "nominal.limit")
    f = v.data(KV, "with_kv.frequency")
    lower = math.isfinite(with_kv) and with_kv < without
    return (grade(lower and with_kv < 0.8 * without and f > 20.0, lower),
            f"limit {fmt(convert(with_kv, 'A/N', 'mA/lbf'), 'mA/lbf')} with K_v = 20 lbf s/ft "
            f"({fmt(f, 'Hz')}) against {fmt(convert(without, 'A/N', 'mA/lbf'), 'mA/lbf')} "
            "without")


@judges("observation.5_5_1.lower_force_gain_adds_damping",
        ("impedance.force_gain_damping_correlation",))
def _lower_kf(v: Values) -> tuple[str, str]:
    rho = v["impedance.force_gain_damping_correlation"]
    return (grade(rho < -0.7, rho < 0.0),
            f"rank correlation of damping with the force gain {fmt(rho)}")


@judges("observation.5_5_2.max_stiffness_2050",
        ("impedance.max_stable_stiffness", "ch6.baseline.max_stable_stiffness"))
def _max(v: Values) -> tuple[str, str]:
    target = convert(2050.0, "lbf/ft", "N/m")
    merit, mapped = v["ch6.baseline.max_stable_stiffness"], v["impedance.max_stable_stiffness"]
    inside = [within(k / target, 0.65, 1.35) for k in (merit, mapped)]
    return (grade(all(inside), any(inside)),
            f"figure of merit {_lbf_ft(merit)}, map {_lbf_ft(mapped)} against 2050 lbf/ft")


@judges("observation.5_5_2.looks_second_order",
        data_names(SECOND, *(f"kx_{k}.{q}" for k in (300, 1000) for q in ("rms_error",
                                                                  "stiffness_ratio"))))
def _second(v: Values) -> tuple[str, str]:
    errors = [v.data(SECOND, f"kx_{k}.rms_error") for k in (300, 1000)]
    ratios = [v.data(SECOND, f"kx_{k}.stiffness_ratio") for k in (300, 1000)]
    fits = all(e < 0.10 for e in errors)
    tuned = all(within(r, 0.75, 1.25) for r in ratios)
    return (grade(fits and tuned, fits),
            f"fit error {', '.join(fmt(100 * e, '%', 2) for e in errors)}; fitted over "
            f"commanded stiffness {', '.join(fmt(r) for r in ratios)} at 300 and 1000 lbf/ft")


@judges("observation.5_5_2.bungee_tracking", data_names(BUNGEE, "stiffness_ratio"))
def _bungee(v: Values) -> tuple[str, str]:
    ratio = v.data(BUNGEE, "stiffness_ratio")
    return (grade(within(ratio, 0.9, 1.1), within(ratio, 0.75, 1.25)),
            f"the bungee feels {fmt(ratio)} x the commanded stiffness")


@judges("observation.5_5_2.catch_spike_then_coupled",
        (*data_names(SPIKE, "open.spike"), *data_names(JUMP, "open.impacts"),
         *data_names(CATCH, "later_peak", "reversed_before_opening", "opening_offset")))
def _catch(v: Values) -> tuple[str, str]:
    spike, later = v.data(SPIKE, "open.spike"), v.data(CATCH, "later_peak")
    single = v.data(JUMP, "open.impacts") == 1.0
    reversed_first = v.data(CATCH, "reversed_before_opening") == 1.0
    offset = v.data(CATCH, "opening_offset")
    spiky = spike >= 1.5 * later
    return (grade(spiky and single and reversed_first and offset <= 0.2, spiky and single),
            f"spike {fmt(convert(spike, 'N', 'lbf'), 'lbf')} = {fmt(spike / max(later, 1e-9))} "
            f"x the later peak; {v.data(JUMP, 'open.impacts'):.0f} contact(s); opens "
            f"{fmt(100 * offset, '%', 2)} of the peak displacement from the start")


@judges("observation.5_5_2.force_feedback_reduces_spike_slightly",
        data_names(SPIKE, "open.spike", "closed.spike"))
def _spike(v: Values) -> tuple[str, str]:
    drop = 1.0 - v.data(SPIKE, "closed.spike") / v.data(SPIKE, "open.spike")
    return (grade(within(drop, 0.01, 0.30), within(drop, 0.0, 0.01)),
            f"the spike is {fmt(100 * drop, '%', 2)} lower under force feedback")


@judges("observation.5_5_2.high_gain_jumps_away",
        (*data_names(SPIKE, "closed.spike", "high.spike"), *data_names(JUMP, "high.impacts")))
def _jump(v: Values) -> tuple[str, str]:
    again = v.data(JUMP, "high.impacts") >= 2.0
    lower = 1.0 - v.data(SPIKE, "high.spike") / v.data(SPIKE, "closed.spike")
    return (grade(again and lower <= 0.10, again),
            f"{v.data(JUMP, 'high.impacts'):.0f} impact(s) at the higher gain; its spike "
            f"{fmt(100 * lower, '%', 2)} lower")
