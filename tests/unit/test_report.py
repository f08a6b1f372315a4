"""The reproduction report: metrics JSON, relative differences, HTML, figures and registry."""

from __future__ import annotations

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest
from conftest import metric

from phact.errors import ParameterError
from phact.experiments.base import Metric, Reproduction
from phact.parameters import load_parameter_set
from phact.parameters.reference import reference_variables
from phact.report import figures, write_report
from phact.report.metrics import (
    FLAG_THRESHOLD,
    format_percent,
    metric_records,
    metric_row,
    relative_difference,
    write_metrics_json,
)
from phact.reproduce import REGISTRY, WORTH_A_WORKER, Entry, reproduce, run_entry, select
from phact.result import SimulationResult
from phact.system import OUTPUT_NAMES, OUTPUT_UNITS

REQUIRED_KEYS = {"name", "thesis", "ours", "unit", "source"}


def _reject_constant(name: str) -> float:
    raise AssertionError(f"metrics.json contains {name}")


def _fake_run(params, command_unit: str = "A", samples: int = 60) -> SimulationResult:
    """A plausible-looking run without simulating (a compiled run takes ~20 s)."""
    ref = reference_variables(params)
    t = np.linspace(0.0, 0.3, samples)
    rise = 1.0 - np.exp(-t / 0.05)
    channels = {
        "time": t,
        "position": 0.01 * rise,
        "velocity": 0.2 * np.exp(-t / 0.05),
        "pressure_left": ref.pressure * (0.8 + 0.2 * rise),
        "pressure_right": ref.pressure * (0.8 - 0.65 * rise),
        "spool_position": ref.spool_position * rise,
        "current": np.full_like(t, ref.current),
        "command": np.full_like(t, 0.01 if command_unit == "m" else ref.current),
        "piston_force": 0.85 * ref.force * rise,
        "sensor_force": 0.82 * ref.force * rise,
        "friction_force": 0.03 * ref.force * rise,
    }
    units = dict(zip(OUTPUT_NAMES, OUTPUT_UNITS, strict=True))
    units["command"] = command_unit
    return SimulationResult(channels, units, simulation=SimpleNamespace(actuator=params))


@pytest.fixture(scope="module")
def params():
    return load_parameter_set("thesis1983")


def _reproduction(key: str, runs: dict, metrics: list[Metric]) -> Reproduction:
    return Reproduction(
        key, f"Title of {key}", f"Figure {key}: caption.", "The thesis's figure is lost.",
        runs, metrics, {"setting": "value"},
    )


@pytest.fixture(scope="module")
def fabricated(params) -> list[tuple[Entry, Reproduction]]:
    """Fig. 3-12/13/14-shaped reproductions from fabricated runs, with tricky metrics."""
    metrics = [
        Metric("demo.close", 0.83, "1", "p. 56", thesis=0.82),
        Metric("demo.far_known", 0.05, "1", "p. 57", thesis=0.76,
               note="misprint (docs/thesis-errata.md item 8)"),
        Metric("demo.far_unknown", 2.0, "m/s", "p. 59", thesis=1.0),
        Metric("demo.no_thesis", 0.14, "s", "Fig. 3-12 (lost)"),
        Metric("demo.nan_ours", math.nan, "m", "Fig. 3-14 (lost)"),
    ]
    out = []
    plotters = {
        "fig3_12": (figures.plot_fig3_12, "A"),
        "fig3_13": (figures.plot_fig3_13, "A"),
        "fig3_14": (figures.plot_fig3_14, "m"),
        "figx_1": (None, "A"),
    }
    for key, (plot, unit) in plotters.items():
        runs = {"run a": _fake_run(params, unit), "run b": _fake_run(params, unit, 40)}
        rep = _reproduction(key, runs, metrics if key == "fig3_12" else metrics[:1])
        out.append((Entry(key, lambda rep=rep: rep, plot), rep))
    return out


@pytest.fixture(scope="module")
def report(fabricated, tmp_path_factory):
    folder = tmp_path_factory.mktemp("report")
    sections = [run_entry(entry, folder) for entry, _ in fabricated]
    return folder, sections, write_report(folder, sections)


# ----- relative difference and flags ----------------------------------------------------------


@pytest.mark.parametrize(
    ("ours", "thesis", "expected"),
    [
        (0.9, 1.0, -0.1),
        (1.1, 1.0, 0.1),
        (-1.1, -1.0, -0.1),  # divided by |thesis|: more negative is a negative difference
        (7.4348, 0.37, (7.4348 - 0.37) / 0.37),
        (1.0, None, None),
        (1.0, 0.0, None),
        (math.nan, 1.0, None),
        (None, 1.0, None),
    ],
)
def test_relative_difference(ours, thesis, expected):
    got = relative_difference(ours, thesis)
    if expected is None:
        assert got is None
    else:
        assert got == pytest.approx(expected, rel=1e-12)


def test_flag_threshold_is_exclusive():
    assert FLAG_THRESHOLD == 0.10
    assert not metric_row(Metric("m", 1.09, "1", "s", thesis=1.0)).flagged
    assert metric_row(Metric("m", 1.11, "1", "s", thesis=1.0)).flagged
    assert metric_row(Metric("m", 0.0, "1", "s", thesis=1.0)).flagged
    assert not metric_row(Metric("m", 5.0, "1", "s")).flagged


def test_format_percent_never_shows_negative_zero():
    assert format_percent(-2e-16) == "0.0"
    assert format_percent(0.0357) == "+3.6"
    assert format_percent(None) == "—"


def test_thesis_units_beside_dimensional_si_metrics():
    row = metric_row(Metric("v", 1.0, "m/s", "s", thesis=0.3048))
    assert row.thesis_unit == "ft/s"
    assert row.thesis_unit_thesis == pytest.approx(1.0)
    assert row.thesis_unit_ours == pytest.approx(1.0 / 0.3048)
    assert metric_row(Metric("f", 0.8, "1", "s", thesis=0.82)).thesis_unit == ""


# ----- metrics.json ---------------------------------------------------------------------------


@pytest.mark.slow
def test_metrics_json_has_required_keys_null_and_no_nan(report):
    _, _, files = report
    text = files.metrics.read_text()
    assert "NaN" not in text and "Infinity" not in text
    records = json.loads(text, parse_constant=_reject_constant)
    assert isinstance(records, list) and records
    for record in records:
        assert set(record) >= REQUIRED_KEYS
    by_name = {r["name"]: r for r in records if r["reproduction"] == "fig3_12"}
    assert by_name["demo.no_thesis"]["thesis"] is None
    assert by_name["demo.nan_ours"]["ours"] is None
    assert by_name["demo.close"]["thesis"] == 0.82
    assert by_name["demo.close"]["relative_difference"] == pytest.approx(0.01 / 0.82)
    assert by_name["demo.far_unknown"]["thesis_unit"] == "ft/s"


def test_metrics_json_scrubs_nan_in_every_field(tmp_path):
    metric = Metric("x", 1.0, "m", "s", thesis=math.nan)
    path = write_metrics_json(tmp_path / "m.json", [_reproduction("k", {}, [metric])])
    (record,) = json.loads(path.read_text(), parse_constant=_reject_constant)
    assert record["thesis"] is None
    assert metric_records([_reproduction("k", {}, [metric])])[0]["thesis"] is None


# ----- index.html and figures -----------------------------------------------------------------


@pytest.mark.slow
def test_every_figure_is_a_png_linked_from_the_html(report, fabricated):
    folder, _, files = report
    html = files.index.read_text()
    for entry, _ in fabricated:
        png = folder / f"{entry.key}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f'<img src="{entry.key}.png"' in html
    assert sorted(p.name for p in files.figures) == sorted(f"{e.key}.png" for e, _ in fabricated)


@pytest.mark.slow
def test_html_has_the_comparison_columns_and_flags(report):
    _, _, files = report
    html = files.index.read_text()
    head = html.split('<div class="mhead">', 1)[1].split("</div>", 1)[0]
    for heading in ("thesis", "ours", "unit (SI)", "diff. (%)", "status"):
        assert f">{heading}</span>" in head
    assert "+1.2" in html  # demo.close: (0.83 - 0.82)/0.82
    assert 'class="mrow misprint"' in html and "errata item 8" in html
    assert 'class="mrow unexplained"' in html and "unexplained" in html
    # m/s in the thesis's unit, folded under the row: 1.0 m/s = 3.281 ft/s.
    assert "thesis 3.281 ft/s; ours 6.562 ft/s" in html
    assert "Figure fig3_12: caption." in html and "The thesis&#x27;s figure is lost." in html
    assert "<style>" in html and "<link" not in html  # self-contained


# ----- the registry ---------------------------------------------------------------------------


def test_registry_order_and_selection():
    assert [e.key for e in REGISTRY][:5] == [
        "table3_2", "table3_4", "fig3_12", "fig3_13", "fig3_14",
    ]
    assert len({e.key for e in REGISTRY}) == len(REGISTRY)
    assert [e.key for e in select(["fig3_12", "table3_2"])] == ["table3_2", "fig3_12"]
    with pytest.raises(KeyError, match="nosuch"):
        select(["nosuch"])


def test_real_table_entries(tmp_path):
    sections, files = reproduce(tmp_path, select(["table3_2", "table3_4"]))
    assert all(s.figure is None for s in sections)
    omega = metric(files.metrics, "table3_2.natural_frequency")
    assert omega.thesis == 76.0 and omega.ours == pytest.approx(76.27, abs=0.01)
    assert omega.source == "Table 3-II, p. 54"
    stiffness = metric(files.metrics, "table3_2.stiffness")
    assert stiffness.unit == "N/m" and stiffness.thesis_unit == "lbf/ft"
    assert stiffness.thesis_in_thesis_unit == 290.0
    assert stiffness.ours_in_thesis_unit == pytest.approx(289.3, abs=0.05)
    delta_h = metric(files.metrics, "table3_4.delta_h")
    assert delta_h.thesis == 0.76
    assert delta_h.ours == pytest.approx(0.0455, abs=1e-4)
    assert metric(files.metrics, "table3_4.r_m").ours == pytest.approx(7.43, abs=0.01)
    assert metric(files.metrics, "table3_4.delta_b").source == "Table 3-IV, p. 57"
    flagged = {
        m.name for s in sections for m in s.reproduction.metrics if metric_row(m).flagged
    }
    assert flagged == {"table3_4.delta_h", "table3_4.r_m"}
    html = files.index.read_text()
    assert 'href="thesis-errata.html#item-8"' in html
    assert 'href="thesis-errata.html#item-9"' in html
    assert 'id="item-8"' in (tmp_path / "thesis-errata.html").read_text()


@pytest.mark.slow
def test_entries_give_the_same_numbers_in_worker_processes_as_in_this_one(tmp_path) -> None:
    """``reproduce(jobs=2)`` runs entries in spawned workers (and one here); every metric is
    the one the same entry gives run in this process, to the last bit."""
    entries = select(["fig4_3", "fig5_2", "damping_5_2_2"])
    assert sum(e.cost for e in entries) >= WORTH_A_WORKER  # so that they do run in workers
    parallel, _ = reproduce(tmp_path / "parallel", entries, jobs=2)
    serial, _ = reproduce(tmp_path / "serial", entries, jobs=1)
    assert [s.reproduction.key for s in parallel] == [e.key for e in entries]
    for ours, theirs in zip(parallel, serial, strict=True):
        assert [m.as_json() for m in ours.reproduction.metrics] == [
            m.as_json() for m in theirs.reproduction.metrics
        ]
    for entry in entries:
        assert (tmp_path / "parallel" / f"{entry.key}.png").is_file()


# ----- origins and observations ---------------------------------------------------------------


def test_a_metric_origin_must_be_one_of_the_origins():
    from phact.experiments.base import ORIGINS

    assert Metric("x", 1.0, "m", "s", thesis=1.0, origin="fit target").origin in ORIGINS
    with pytest.raises(ParameterError, match=r"x\.origin"):
        Metric("x", 1.0, "m", "s", thesis=1.0, origin="guess")


def test_observations_are_records_of_their_own_kind(tmp_path):
    from phact.experiments.base import Observation

    seen = Observation(
        "observation.3_3_5_2.null_equilibrium", "thesis1983_rig", "Sec. 3.3.5.2, p. 52",
        "These pressures equalize at ... approximately 80% of the supply pressure",
        "blocked, unpowered: both chambers settle within 0.72-0.88 of supply",
        "0.80 of supply from atmosphere, 0.80 from supply", "reproduced")
    metric = Metric("x", 1.0, "m", "s", thesis=1.0, origin="simulation")
    rep = Reproduction("k", "t", "c", "n", metrics=[metric], observations=[seen])
    records = json.loads(write_metrics_json(tmp_path / "m.json", [rep]).read_text())
    assert [r["kind"] for r in records] == ["metric", "observation"]
    assert records[0]["origin"] == "simulation"
    assert records[1]["verdict"] == "reproduced" and records[1]["chapter"] == "3"
    assert records[1]["reproduction"] == "k"


def test_an_observation_is_refused_without_its_parts():
    from phact.experiments.base import Observation

    args = ("observation.5_5_1.ends", "thesis1983", "Sec. 5.5.1", "quote", "criterion", "x")
    with pytest.raises(ParameterError, match="verdict"):
        Observation(*args, "passes")
    with pytest.raises(ParameterError, match="reason"):
        Observation(*args, "not attempted")
    with pytest.raises(ParameterError, match=r"observation\.name"):
        Observation("obs.ends", *args[1:], "reproduced")
