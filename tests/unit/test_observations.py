"""The scoreboard of the hardware's observations: catalogue, verdicts, scoring and origins."""

from __future__ import annotations

import math

import pytest

from phact.experiments.base import ORIGINS, VERDICTS, Metric, Reproduction
from phact.experiments.observations import catalogue, score
from phact.experiments.observations.base import JUDGES, RIG, Values, data_metric
from phact.report.origins import ORIGIN_RULES, origin_of


def test_every_observation_has_one_verdict_and_every_verdict_an_observation() -> None:
    names = [entry.name for entry in catalogue()]
    assert len(names) == len(set(names)) >= 40
    assert sorted(names) == sorted(JUDGES)
    for entry in catalogue():
        assert entry.quote and entry.criterion and entry.source.startswith(("Sec.", "Table"))


def test_at_most_two_observations_are_left_unattempted() -> None:
    unattempted = [name for name, judge in JUDGES.items() if judge.reason]
    assert len(unattempted) <= 2
    for name in unattempted:
        assert len(JUDGES[name].reason) > 40  # the reason, said in words


def _null_values(ends: dict[str, float]) -> Values:
    metrics = {f"rig.observation_data.3_3_5_2.null_equilibrium.{k}": v for k, v in ends.items()}
    return Values(RIG, metrics)


@pytest.mark.parametrize(("ends", "verdict"), [
    ({"atmosphere_left": 0.80, "atmosphere_right": 0.80, "supply_left": 0.81,
      "supply_right": 0.81}, "reproduced"),
    ({"atmosphere_left": 0.80, "atmosphere_right": 0.80, "supply_left": 0.95,
      "supply_right": 0.95}, "partly"),
    ({"atmosphere_left": 0.12, "atmosphere_right": 0.12, "supply_left": 1.0,
      "supply_right": 1.0}, "not reproduced"),
])
def test_the_null_balance_verdict_follows_its_criterion(ends, verdict) -> None:
    found, measured = JUDGES["observation.3_3_5_2.null_equilibrium"].verdict(_null_values(ends))
    assert found == verdict and "supply" in measured


def test_a_criterion_is_applied_to_the_numbers_not_loosened() -> None:
    """Table 4-I's fall of G_o with damping: 26 % +- 10 points counts, 5 % does not."""
    judge = JUDGES["observation.4_3.flow_gain_falls_with_damping"]

    def gains(*values: float) -> Values:
        cases = ("no_damper", "damper_1.0", "damper_0.63")
        return Values(RIG, {f"rig.observation_data.4_3.table4_1.{c}.flow_gain": v
                            for c, v in zip(cases, values, strict=True)})

    assert judge.verdict(gains(6.6, 5.3, 4.9))[0] == "reproduced"
    assert judge.verdict(gains(6.6, 6.4, 6.2))[0] == "partly"
    assert judge.verdict(gains(6.6, 6.7, 6.2))[0] == "not reproduced"


def test_the_scoreboard_scores_what_was_measured_and_marks_fit_targets() -> None:
    metrics = [data_metric(RIG, "3_3_5_2.steady_force", "f_out", 0.81, "1", "test")]
    board = score([Reproduction("data", "t", "c", "n", metrics=metrics)])
    by_name = {o.name: o for o in board.observations}
    # Measured: scored, and flagged as what the rig set was fitted to.
    assert by_name["observation.3_3_5_2.steady_force"].verdict == "reproduced"
    assert by_name["observation.3_3_5_2.steady_force"].fit_target
    # Not measured in this run: left out, not guessed.
    assert "observation.3_3_5_2.null_equilibrium" not in by_name
    # One that measures nothing says why.
    stiction = by_name["observation.3_3_3.stiction_grows_with_rest"]
    assert stiction.verdict == "not attempted" and stiction.reason
    assert {o.parameter_set for o in board.observations} == {RIG}
    assert all(o.verdict in VERDICTS for o in board.observations)
    assert score([Reproduction("empty", "t", "c", "n")]) is None


def test_every_origin_rule_names_an_origin_and_the_families_fall_where_they_should() -> None:
    assert {origin for _, origin, _ in ORIGIN_RULES} <= set(ORIGINS)

    def origin(name: str) -> str:
        return origin_of(Metric(name, 1.0, "1", "s", thesis=1.0))

    assert origin("table3_2.pressure") == "input"
    assert origin("table3_2.stiffness") == "closed form"
    assert origin("table3_4.c_d") == "input"
    assert origin("table3_4.delta_h") == "closed form"
    assert origin("fig4_5.a_d_1.0.fitted_damping") == "simulation"
    assert origin("rig.table4_1.no_damper.fitted_flow_gain") == "fit target"
    assert origin("rig.impedance.max_stable_stiffness") == "prediction"
    # A metric's own origin wins; without a thesis number there is none.
    assert origin_of(Metric("rig.x", 1.0, "1", "s", thesis=1.0, origin="fit target")) == (
        "fit target")
    assert origin_of(Metric("x", math.nan, "1", "s")) == ""
