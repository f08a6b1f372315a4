"""The report's bookkeeping: statuses, errata references, expected values, doc links, counts."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from phact.errors import ParameterError
from phact.experiments import chapter5_damping, chapter5_loci, chapter5_stiffness
from phact.experiments.base import Metric, Reproduction
from phact.experiments.delta_h import PRINTED_DELTA_H, PRINTED_SET, with_printed_delta_h
from phact.parameters import load_parameter_set, load_payload
from phact.parameters.reference import dimensionless_parameters
from phact.report.html import counts_table
from phact.report.metrics import metric_records, metric_row
from phact.report.status import (
    AGREES,
    DEPARTURE_ITEMS,
    EXPLAINED,
    MISPRINT,
    NO_THESIS_NUMBER,
    THESIS_DEFECT_ITEMS,
    UNEXPLAINED,
    chapter_of,
    errata_items,
    metric_status,
    status_counts,
)

ROOT = Path(__file__).resolve().parents[2]
EXPERIMENTS = ROOT / "src" / "phact" / "experiments"


# ----- statuses -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("ours", "status"),
    [
        (1.10, AGREES),  # exactly 10 % off: still agrees (the boundary is inclusive)
        (0.90, AGREES),
        (1.0999, AGREES),
        (1.1001, UNEXPLAINED),
        (0.8999, UNEXPLAINED),
        (float("nan"), UNEXPLAINED),  # a thesis number and nothing of ours to set against it
    ],
)
def test_the_ten_percent_boundary(ours, status):
    assert metric_status(Metric("m", ours, "1", "s", thesis=1.0)) == status


def test_each_status_from_the_metric_fields():
    far = {"ours": 2.0, "unit": "1", "source": "s", "thesis": 1.0}
    assert metric_status(Metric("a", 1.05, "1", "s", thesis=1.0)) == AGREES
    # A thesis defect cited: a misprint; a departure item cited without a doc: unexplained.
    assert metric_status(Metric("b", note="printed 0.76 (errata item 8)", **far)) == MISPRINT
    assert metric_status(Metric("c", note="hardware (errata item 31)", **far)) == UNEXPLAINED
    explained = Metric("d", note="the thesis drove harder", explained_by="docs/report.md#x",
                       **far)
    assert metric_status(explained) == EXPLAINED
    assert metric_status(Metric("e", **far)) == UNEXPLAINED
    # Agreement wins over everything; no thesis number is its own status, expected or not.
    assert metric_status(Metric("f", 1.0, "1", "s", thesis=1.0, note="errata item 8")) == AGREES
    assert metric_status(Metric("g", 5.0, "1", "s")) == NO_THESIS_NUMBER
    assert metric_status(Metric("h", 5.0, "1", "s", expected=1.0,
                                expected_formula="2 n")) == NO_THESIS_NUMBER
    assert metric_row(Metric("b", note="errata item 8", **far)).erratum == 8


def test_expected_is_compared_apart_from_the_thesis():
    m = Metric("k", 1.2, "N/m", "s", expected=1.0, expected_formula="the commanded K_x")
    assert m.relative_difference is None and m.expected_difference == pytest.approx(0.2)
    (record,) = metric_records([Reproduction("r", "t", "c", "n", metrics=[m])])
    assert record["thesis"] is None and record["status"] == NO_THESIS_NUMBER
    assert record["expected"] == 1.0 and record["expected_formula"] == "the commanded K_x"
    assert record["expected_difference"] == pytest.approx(0.2)
    assert "relative_difference" not in record
    assert record["parameter_set"] == "thesis1983" and record["chapter"] == "other"


def test_bad_bookkeeping_fields_are_clear_errors():
    with pytest.raises(ParameterError, match="expected_formula"):
        Metric("k", 1.0, "1", "s", expected=1.0)
    with pytest.raises(ParameterError, match=r"docs/<file>\.md#<anchor>"):
        Metric("k", 1.0, "1", "s", note="why", explained_by="ROADMAP 3")
    with pytest.raises(ParameterError, match="reason in the note"):
        Metric("k", 1.0, "1", "s", explained_by="docs/report.md#statuses")


# ----- errata references ----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("note", "items"),
    [
        ("a misprint (docs/thesis-errata.md item 8)", (8,)),
        ("the hardware passed more flow (errata item 31)", (31,)),
        ("see thesis-errata.md items 31 and 32", (31, 32)),
        ("delta_h and r_m are misprints (errata items 8 and 9)", (8, 9)),
        ("both are drawn in Figs. 5-2/5-3 (errata 42)", (42,)),
        ("errata items 8, 9 and 31; again errata item 8", (8, 9, 31)),
        ("Errata item 24 (eq. 6.3, p. 112)", (24,)),
        ("the table prints 0.76 (docs/thesis-errata.md, item 8)", (8,)),
        ("no reference here, 8 items", ()),
    ],
)
def test_errata_references_in_every_form(note, items):
    assert errata_items(note) == items


def _errata_doc_items() -> set[int]:
    text = (ROOT / "docs" / "thesis-errata.md").read_text(encoding="utf-8")
    return {int(n) for n in re.findall(r"^\|\s*(\d+)\s*\|", text, flags=re.MULTILINE)}


def test_every_errata_item_is_a_defect_or_a_departure():
    items = _errata_doc_items()
    assert items == set(range(1, max(items) + 1))
    assert THESIS_DEFECT_ITEMS.isdisjoint(DEPARTURE_ITEMS)
    assert items == THESIS_DEFECT_ITEMS | DEPARTURE_ITEMS


def test_every_errata_reference_in_the_experiments_reads():
    """Each note form the experiments use cites items the errata page has."""
    known = _errata_doc_items()
    sources = [*EXPERIMENTS.glob("*.py"), ROOT / "src" / "phact" / "reproduce.py"]
    cited = set()
    for path in sources:
        for line in path.read_text(encoding="utf-8").splitlines():
            if "errata" in line and re.search(r"errata\S*\s+(items?\s+)?\d", line):
                found = errata_items(line)
                assert found, f"{path.name}: {line.strip()}"
                cited.update(found)
    assert cited <= known and {8, 9, 24, 31, 32} <= cited


# ----- thesis numbers: printed only -----------------------------------------------------------


@pytest.fixture(scope="module")
def derived_metrics() -> dict[str, Metric]:
    """The cheap reproductions whose metrics once held a commanded or derived 'thesis' value."""
    reps = [chapter5_loci.impedance_loci(), chapter5_loci.force_control_loci_with_spool(),
            chapter5_stiffness.stiffness_curves(), chapter5_damping.valve_selection_chart()]
    return {m.name: m for rep in reps for m in rep.metrics}


def test_commanded_and_derived_values_are_expected_not_thesis(derived_metrics):
    payload = load_payload("thesis1983").mass
    for key in ("fig5_5", "fig6_1"):
        for lbf in (300, 1000, 2050):
            m = derived_metrics[f"{key}.limit_pole_frequency.{lbf}"]
            stiffness = lbf * 14.593903  # lbf/ft -> N/m
            assert m.thesis is None
            assert m.expected == pytest.approx((stiffness / payload) ** 0.5, rel=1e-6)
            assert "sqrt(K_x/M_L)" in m.expected_formula
    for n in (1.0, 1.4):
        slope = derived_metrics[f"fig5_1.slope_at_zero.n_{n:.1f}"]
        assert slope.thesis is None and slope.expected == pytest.approx(2 * n)
    constant = derived_metrics["fig6_3.eq6_3_constant"]
    assert constant.thesis == 5.8e10  # as printed; 2.9e10 is the correction, phact's
    assert constant.expected == pytest.approx(1 / 5.9e-6**2)
    assert metric_status(constant) == MISPRINT
    scaling = derived_metrics["fig6_3.pressure_drop_scaling"]
    assert scaling.thesis is None and scaling.expected == pytest.approx(0.12)
    assert derived_metrics["fig6_3.flow_coefficient_per_gpm"].thesis is not None


def test_no_thesis_value_is_a_commanded_stiffness_in_the_source():
    """Fig. 5-6 and the tracking test compare with the commanded K_x, K_v and M_L: those are
    ``expected`` in the source, never ``thesis``."""
    text = (EXPERIMENTS / "chapter5_dynamics.py").read_text(encoding="utf-8")
    assert "thesis=stiffness" not in text and "thesis=damping" not in text
    assert "thesis=_payload().mass" not in text
    assert text.count("expected=stiffness") == 3 and "expected=damping" in text


def test_the_halting_claim_is_compared_once():
    """The thesis's ~20 Hz is stated for M_L = 0 at 110 psig: only that case compares."""
    text = (EXPERIMENTS / "chapter4_frequency.py").read_text(encoding="utf-8")
    assert text.count("thesis=HALTING_CLAIM") == 1 and "thesis=20.0" not in text


# ----- doc links ------------------------------------------------------------------------------


def _anchors(path: Path) -> set[str]:
    """GitHub's heading anchors of a markdown file."""
    anchors = set()
    for line in path.read_text(encoding="utf-8").splitlines():
        match = re.match(r"^#{1,6}\s+(.*)$", line)
        if match:
            slug = re.sub(r"[^\w\- ]", "", match.group(1).strip().lower()).replace(" ", "-")
            anchors.add(slug)
    return anchors


def test_every_explained_by_link_resolves():
    links = set(re.findall(r'"(docs/[\w./-]+\.md#[\w-]+)"', "\n".join(
        p.read_text(encoding="utf-8") for p in EXPERIMENTS.glob("*.py"))))
    assert len(links) >= 4
    for link in links:
        doc, anchor = link.split("#")
        assert (ROOT / doc).is_file(), link
        assert anchor in _anchors(ROOT / doc), link


def test_docs_refer_to_nothing_outside_the_repository():
    for path in (ROOT / "docs").glob("*.md"):
        text = path.read_text(encoding="utf-8")
        assert "ROADMAP" not in text and "/work/" not in text, path.name


# ----- chapters and counts --------------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "chapter"),
    [
        ("table3_2.pressure", "3"), ("fig3_12.steady_force.s_x_+0.00", "3"),
        ("fig4_3.halting_vs_amplitude.4mA", "4"), ("table4_1.total_mass", "4"),
        ("parameter_loci.critical_gain", "4"), ("damping_5_2_2.x", "5"),
        ("damping.passive_minimum", "5"), ("position_stiffness_5_3.hold.x", "5"),
        ("tracking_5_5_2.stiff.peak_position_error", "5"), ("impedance.min_damping", "5"),
        ("stiffness.natural_centred", "5"), ("fig6_3.eq6_3_constant", "6"),
        ("rig.fig3_12.steady_force", "3"), ("printed_delta_h.damping.passive_minimum", "5"),
        ("rig.table5_1.x", "5"), ("something_else", "other"),
    ],
)
def test_chapter_of(name, chapter):
    assert chapter_of(name) == chapter


def test_counts_per_chapter_and_parameter_set():
    metrics = [
        Metric("fig3_12.a", 1.0, "1", "s", thesis=1.0),
        Metric("fig3_12.b", 2.0, "1", "s", thesis=1.0, note="errata item 8"),
        Metric("fig3_13.c", 2.0, "1", "s", thesis=1.0),
        Metric("fig4_3.d", 2.0, "1", "s", thesis=1.0, note="why", explained_by="docs/x.md#y"),
        Metric("fig4_3.e", 2.0, "1", "s"),
        Metric("rig.fig3_12.a", 1.05, "1", "s", thesis=1.0, parameter_set="thesis1983_rig"),
        Metric("rig.fig4_3.d", 3.0, "1", "s", thesis=1.0, parameter_set="thesis1983_rig"),
    ]
    counts = status_counts(metrics)
    assert counts.parameter_sets == ("thesis1983", "thesis1983_rig")
    assert counts.chapters == ("3", "4")
    assert [counts.count("thesis1983", "3", s) for s in (AGREES, MISPRINT, UNEXPLAINED)] == [
        1, 1, 1]
    assert counts.count("thesis1983", "4", EXPLAINED) == 1
    assert counts.count("thesis1983", "4", NO_THESIS_NUMBER) == 1
    assert counts.count("thesis1983_rig", "3", AGREES) == 1
    assert counts.count("thesis1983_rig", "4", UNEXPLAINED) == 1
    assert counts.count("thesis1983", None, UNEXPLAINED) == 1
    html = counts_table(counts)
    assert html.count('colspan="6"') == 2 and "thesis1983_rig" in html


# ----- the printed delta_h --------------------------------------------------------------------


def test_printed_delta_h_is_had_by_the_oil_density_alone():
    params = load_parameter_set("thesis1983")
    printed = with_printed_delta_h(params)
    mass = load_payload("thesis1983").mass
    assert dimensionless_parameters(printed, mass).delta_h == pytest.approx(PRINTED_DELTA_H)
    # 0.76/0.0455 = 16.7: the oil density, nothing else.
    assert printed.oil_density / params.oil_density == pytest.approx(0.76 / 0.04554, rel=1e-3)
    assert printed.hydraulic_piston_area == params.hydraulic_piston_area
    assert "0.76" in PRINTED_SET


# ----- the counts the docs quote --------------------------------------------------------------


def test_report_doc_names_every_status_and_the_sets():
    text = (ROOT / "docs" / "report.md").read_text(encoding="utf-8")
    for word in (AGREES, MISPRINT, EXPLAINED, UNEXPLAINED, NO_THESIS_NUMBER, PRINTED_SET):
        assert word in text
