"""`phact optimize`: the supply pressure for a target natural stiffness is eq. 5.3's, bounds and
ranges hold, the written set loads back, a Pareto front is non-dominated, batches on chunks
give the same designs, and bad input is exit 2 naming the option."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from phact.cli import app
from phact.engine import LocalExecutor
from phact.optimization import (
    Search,
    evaluate_chunk,
    optimize,
    problem_of,
    read_source,
)
from phact.optimization.design import Design
from phact.parameters import load_parameter_set
from phact.units import convert

LBF_PER_FT = convert(1.0, "lbf/ft", "N/m")
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
FREE = "supply_pressure=30 psi..150 psi"


def eq_5_3_supply(actuator, stiffness: float) -> float:
    """The supply [Pa] whose centred natural stiffness is ``stiffness`` [N/m]: eq. 5.3, K =
    n P_i A_p^2 (1/V* + 1/V*) with P_i = 0.8 P_s and n = k, solved for P_s."""
    area, volume, k = (actuator.piston_area, actuator.centre_chamber_volume,
                       actuator.heat_capacity_ratio)
    return stiffness / (k * 0.8 * area**2 * 2.0 / volume)


def test_the_supply_for_a_target_natural_stiffness_is_eq_5_3s(tmp_path):
    found = optimize("thesis1983", [FREE], target=["natural_stiffness_centred=500 lbf/ft"],
                     seed=3)
    thesis = load_parameter_set("thesis1983")
    expected = eq_5_3_supply(thesis, 500.0 * LBF_PER_FT)
    # By hand: 648 lbf/ft at 125 psia scales with the supply, 500/648 x 125 = 96.45 psia.
    assert convert(expected, "Pa", "psi") == pytest.approx(500.0 / 648.0 * 125.0, rel=1e-3)
    # Eq. 5.3 is linear in P_s, so the polish (least squares on the relative miss) solves it
    # to round-off; 1e-9 leaves room for the forward-difference Jacobian (step 1e-6 of the
    # range) and still tells a miss of one part in a billion.
    assert found.values["supply_pressure"] == pytest.approx(expected, rel=1e-9)
    assert found.figures["natural_stiffness_centred"] == pytest.approx(500.0 * LBF_PER_FT,
                                                                        rel=1e-9)
    assert found.feasible
    # The mean chamber pressure moved with the supply (with_supply_pressure), as phact's
    # supply variants all do.
    assert found.design.actuator.average_pressure / found.design.actuator.supply_pressure == (
        pytest.approx(thesis.average_pressure / thesis.supply_pressure, rel=1e-12))
    # The written set loads back (nine figures written) and names the optimization.
    out = tmp_path / "stiff500.toml"
    result = CliRunner().invoke(app, ["optimize", "thesis1983", "--free", FREE, "--target",
                                      "natural_stiffness_centred=500 lbf/ft", "--seed", "3",
                                      "--out", str(out)])
    assert result.exit_code == 0, result.output
    loaded = load_parameter_set(str(out))
    assert loaded.name == "stiff500"
    assert loaded.supply_pressure == pytest.approx(expected, rel=1e-8)
    assert loaded.sources["supply_pressure"].startswith("optimized by phact optimize")
    assert "from thesis1983" in loaded.sources["supply_pressure"]


def test_bounds_and_ranges_hold():
    # 500 lbf/ft needs 96.45 psia; a bound of 80 psia on the supply leaves 80 psia, where eq.
    # 5.3 gives 648 x 80/125 = 414.7 lbf/ft.
    held = optimize("thesis1983", [FREE], target=["natural_stiffness_centred=500 lbf/ft"],
                    constraint=["supply_pressure<=80 psi"])
    assert held.feasible
    assert held.values["supply_pressure"] <= convert(80.0, "psi", "Pa") * (1 + 1e-12)
    assert held.values["supply_pressure"] == pytest.approx(convert(80.0, "psi", "Pa"),
                                                           rel=1e-6)
    assert held.figures["natural_stiffness_centred"] == pytest.approx(
        648.0 * 80.0 / 125.0 * LBF_PER_FT, rel=1e-3)
    # A bound on a figure: the stiffness kept at or below 400 lbf/ft (77.2 psia).
    capped = optimize("thesis1983", [FREE], target=["natural_stiffness_centred=500 lbf/ft"],
                      constraint=["natural_stiffness_centred<=400 lbf/ft"])
    assert capped.figures["natural_stiffness_centred"] <= 400.0 * LBF_PER_FT * (1 + 1e-9)
    assert capped.figures["natural_stiffness_centred"] == pytest.approx(400.0 * LBF_PER_FT,
                                                                         rel=1e-6)
    # A target beyond the freed range: the range's end, 150 psia (778 lbf/ft).
    ranged = optimize("thesis1983", [FREE], target=["natural_stiffness_centred=1000 lbf/ft"])
    assert ranged.values["supply_pressure"] == pytest.approx(convert(150.0, "psi", "Pa"),
                                                             rel=1e-9)


def test_minimize_and_maximize_one_figure():
    # The least air stiffness of the range is at its low end, the greatest at its high end.
    low = optimize("thesis1983", [FREE], minimize=["natural_stiffness_centred"])
    high = optimize("thesis1983", [FREE], maximize=["natural_stiffness_centred"])
    assert low.values["supply_pressure"] == pytest.approx(convert(30.0, "psi", "Pa"), rel=1e-6)
    assert high.values["supply_pressure"] == pytest.approx(convert(150.0, "psi", "Pa"),
                                                           rel=1e-6)


@pytest.mark.slow
def test_a_pareto_front_of_two_figures(tmp_path, cli_json):
    # Stall force A_p (P_s - P_atm) against eq. 5.3's stiffness ~ P_s A_p^2/V*: the piston
    # area buys stiffness faster than force, so the front trades them and no point on it is
    # beaten on both by any design read.
    plot = tmp_path / "front.png"
    document = cli_json(["optimize", "thesis1983", "--free", FREE, "--free",
                         "piston_area=0.5 in**2..1.15 in**2", "--minimize", "force_peak",
                         "--maximize", "natural_stiffness_centred", "--population", "6",
                         "--generations", "8", "--plot", str(plot), "--json"])
    front = document["front"]
    assert len(front) >= 5
    force = np.array([p["figures"]["force_peak"] for p in front])
    stiffness = np.array([p["figures"]["natural_stiffness_centred"] for p in front])
    assert np.all(np.diff(force) > 0.0) and np.all(np.diff(stiffness) > 0.0)
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and document["plot"] == str(plot)
    # Every front point is the force of its own values: A_p (P_s - P_atm).
    thesis = load_parameter_set("thesis1983")
    for point in front:
        values = point["values"]
        supply = thesis.with_supply_pressure(values["supply_pressure"])
        assert point["figures"]["force_peak"] == pytest.approx(
            values["piston_area"] * (supply.supply_pressure - supply.atmospheric_pressure),
            rel=1e-12)


class _Chunked(LocalExecutor):
    """This process, but reporting three threads: the batch is cut into three chunks."""

    def threads(self) -> int:
        return 3


def _cycle_problem():
    # The cycle's air: its runs go to the engine as one batch per chunk (every gain freed,
    # so that no default setting is searched for).
    return problem_of(read_source("thesis1983"), [
        FREE, "control.force_gain=0.05 mA/lbf..1 mA/lbf",
        "control.stiffness=100 lbf/ft..300 lbf/ft", "control.damping=5 lbf*s/ft..20 lbf*s/ft"],
        minimize=["air_consumption_per_cycle"])


def test_batches_in_chunks_read_the_same_designs():
    problem = _cycle_problem()
    shares = np.random.default_rng(1).uniform(size=(7, 4))
    whole = Search(problem).read(shares)
    chunked = Search(problem, _Chunked()).read(shares)
    for a, b in zip(whole, chunked, strict=True):
        assert a.values == b.values and a.figures == b.figures
    assert all(math.isfinite(a.figures["air_consumption_per_cycle"]) for a in whole)


@pytest.mark.slow
def test_a_dask_cluster_reads_the_same_designs():
    pytest.importorskip("distributed")
    from phact.simulation import cluster_executor

    problem = _cycle_problem()
    shares = np.random.default_rng(2).uniform(size=(4, 4))
    here = Search(problem).read(shares)
    with cluster_executor("local:2") as executor:
        there = Search(problem, executor).read(shares)
    for a, b in zip(here, there, strict=True):
        assert a.figures == b.figures


@pytest.mark.slow
def test_the_figures_are_the_datasheets():
    from phact.analysis.datasheet import datasheet
    from phact.parameters import load_payload

    thesis, payload = load_parameter_set("thesis1983"), load_payload("thesis1983")
    sheet = datasheet(thesis, payload, measure=False)
    names = ("natural_stiffness_centred", "force_peak", "force_continuous",
             "air_consumption_at_rest", "air_consumption_per_cycle", "controlled_stiffness_max",
             "force_bandwidth", "position_bandwidth", "z_width_stiffness_continuous",
             "passive_deflection_range", "stored_energy")
    (read,) = evaluate_chunk(([Design(thesis, payload)], names, None))
    for name in names:
        assert read[name] == pytest.approx(sheet.value(name), rel=1e-9), name
    # The thesis's model has no force-loop limit: the figure is none (NaN), as on the sheet.
    (limit,) = evaluate_chunk(([Design(thesis, payload)], ("force_gain_limit",), None))
    assert math.isnan(limit["force_gain_limit"])


@pytest.mark.slow
def test_a_scenario_is_optimized_and_written_back(tmp_path):
    import dataclasses

    from phact.scenario import load_scenario

    scenario = EXAMPLES / "impedance_hold_mass.toml"
    source = read_source(str(scenario))
    assert source.kind == "scenario" and source.design.force_gain == pytest.approx(
        convert(1.0, "mA/lbf", "A/N"))
    # The position bandwidth the scenario's own law gives at K_x = 250 lbf/ft, as a target:
    # the search must come back to 250 lbf/ft (the bandwidth grows with K_x there).
    wanted = 250.0 * LBF_PER_FT
    (reading,) = evaluate_chunk(([dataclasses.replace(source.design, stiffness=wanted)],
                                 ("position_bandwidth",), None))
    bandwidth = reading["position_bandwidth"]
    out = tmp_path / "tuned.toml"
    result = CliRunner().invoke(app, [
        "optimize", str(scenario), "--free", "control.stiffness=100 lbf/ft..600 lbf/ft",
        "--target", f"position_bandwidth={bandwidth!r} Hz", "--population", "5",
        "--generations", "6", "--out", str(out)])
    assert result.exit_code == 0, result.output
    tuned = load_scenario(out)
    assert tuned.simulation.controller.stiffness == pytest.approx(wanted, rel=1e-6)
    # Everything else is the scenario's: its payload, its force gain, its initial state.
    original = load_scenario(scenario)
    assert tuned.simulation.load == original.simulation.load
    assert tuned.simulation.controller.force_gain == original.simulation.controller.force_gain
    assert tuned.simulation.initial == original.simulation.initial
    assert out.read_text().startswith("# optimized by phact optimize")


def test_bad_input_is_named(assert_user_error, tmp_path):
    runner = CliRunner()
    base = ["optimize", "thesis1983", "--free", FREE]
    assert_user_error(runner.invoke(app, [*base, "--target", "natural_stifness=500 lbf/ft"]),
                      "--target", "natural_stifness", "natural_stiffness_centred")
    assert_user_error(runner.invoke(app, ["optimize", "thesis1983", "--free",
                                          "supply_pressure=150 psi..30 psi", "--target",
                                          "natural_stiffness_centred=500 lbf/ft"]),
                      "--free", "LOW must be below HIGH")
    assert_user_error(runner.invoke(app, ["optimize", "thesis1983", "--free",
                                          "supply_pressure=30 m..150 m", "--target",
                                          "natural_stiffness_centred=500 lbf/ft"]),
                      "--free supply_pressure")
    assert_user_error(runner.invoke(app, [*base, "--target",
                                          "natural_stiffness_centred=500 psi"]),
                      "--target natural_stiffness_centred")
    assert_user_error(runner.invoke(app, ["optimize", "thesis1983", "--free",
                                          "suply_pressure=30 psi..150 psi", "--target",
                                          "natural_stiffness_centred=500 lbf/ft"]),
                      "--free", "suply_pressure", "supply_pressure")
    assert_user_error(runner.invoke(app, [*base, "--minimize", "force_peak", "--target",
                                          "natural_stiffness_centred=500 lbf/ft"]),
                      "--target", "not both")
    assert_user_error(runner.invoke(app, [*base, "--constraint", "force_peak<500 N",
                                          "--minimize", "force_peak"]), "--constraint")
    assert_user_error(runner.invoke(app, base), "--target")
    assert_user_error(runner.invoke(app, [*base, "--minimize", "force_peak", "--out",
                                          str(tmp_path / "x.csv")]), "--out", ".toml")
    assert_user_error(runner.invoke(app, ["optimize", "thesis1983", "--free",
                                          "supply_pressure=-5 psi..150 psi", "--minimize",
                                          "force_peak"]), "--free", "refused")
