"""The report's page: the first screen (counts by status and origin, the hardware's scoreboard,
the agreement figure), the fixed-column tables and their folds, the figures' files, the
one-file copy, and the thesis's numbers drawn on the Bode plots. In Chromium:
tests/system/test_report_browser.py."""

from __future__ import annotations

import base64
import json
import re
from html.parser import HTMLParser

import numpy as np
import pytest
from fabricated_report import NARROW_IN, RIG, WIDE_IN, fabricated_report
from matplotlib.text import Text
from matplotlib.ticker import LogLocator
from PIL import Image

from phact.analysis.linear.frf_fit import FrequencyResponseFit
from phact.experiments.base import Metric, Reproduction
from phact.report import Section
from phact.report.canvas import DENSITY, MIN_FONT_PT, REPORT_DPI, canvas, readable
from phact.report.figures_linear import _printed_halting, _thesis_fit
from phact.report.first_screen import set_summaries
from phact.report.html import render_index
from phact.report.metrics_table import RowIds
from phact.report.scoreboard import NONE_SCORED
from phact.report.status import AGREES, EXPLAINED, MISPRINT, UNEXPLAINED


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    folder = tmp_path_factory.mktemp("page")
    sections, files = fabricated_report(folder)
    return folder, sections, files, files.index.read_text()


class _Ids(HTMLParser):
    """Every id of a page and every in-page link (href="#...")."""

    def __init__(self) -> None:
        super().__init__()
        self.ids: list[str] = []
        self.links: list[str] = []

    def handle_starttag(self, tag, attrs):
        found = dict(attrs)
        if "id" in found:
            self.ids.append(found["id"])
        if (found.get("href") or "").startswith("#"):
            self.links.append(found["href"][1:])


def _parsed(html: str) -> _Ids:
    parser = _Ids()
    parser.feed(html)
    return parser


def _rows(sections):
    ids = RowIds()
    return [(m, ids.of(s.reproduction.key, i, m))
            for s in sections for i, m in enumerate(s.reproduction.metrics)]


# ----- the first screen ----------------------------------------------------------------------


def test_each_set_is_counted_by_status_and_origin_with_inputs_apart(built):
    _, sections, _, _ = built
    observations = [o for s in sections for o in s.reproduction.observations]
    thesis, rig = set_summaries(_rows(sections), observations)
    assert (thesis.parameter_set, rig.parameter_set) == ("thesis1983", RIG)
    # Five rows agree, two of them inputs echoed back (Table 3-II's P*, fab3.count): they are
    # shown apart and never counted as agreement.
    assert thesis.statuses[AGREES] == 3 and thesis.agreeing_inputs == 2
    assert (thesis.statuses[MISPRINT], thesis.statuses[EXPLAINED],
            thesis.statuses[UNEXPLAINED]) == (1, 1, 2)
    assert thesis.compared == 9 and thesis.without_thesis == 2
    assert dict(thesis.origins) == {"input": 2, "closed form": 2, "simulation": 2,
                                    "prediction": 1, "not given": 2}
    assert rig.statuses[AGREES] == 1 and rig.statuses[EXPLAINED] == 1 and rig.compared == 2
    assert dict(rig.origins) == {"prediction": 1, "fit target": 1}
    assert dict(rig.verdicts) == {"reproduced": 1, "partly": 1, "not reproduced": 1}
    assert dict(thesis.verdicts) == {"not attempted": 1}


def test_the_first_screen_shows_the_cards_and_the_scoreboard(built):
    _, _, _, html = built
    first = html.split('id="first-screen"', 1)[1].split("</section>", 1)[0]
    assert "<b>9</b> rows with a thesis number" in first
    assert "<b>3</b> agree" in first and "<b>2</b> inputs echoed back, not counted" in first
    # The report gives every row an origin (phact.report.origins: the two left without one
    # are runs of the thesis's model, "simulation").
    assert "2 input · 2 closed form · 4 simulation · 1 prediction" in first
    assert "not given" not in first
    # Table 5-I's range on the rig set, in lbf/ft as the thesis gives it, linked to its rows:
    # 34,750 N/m = 2,381 lbf/ft; 430 N/m = 29.5 lbf/ft; 4.19 N s/m = 0.287 lbf s/ft.
    assert "29.5 lbf/ft</a> to <a" in first and "2,381 lbf/ft</a>" in first
    assert "thesis: more than 2,050, passes" in first and "0.287 lbf s/ft</a>" in first
    # The rig set's scoreboard: every verdict counted, zeros too, linked to its list.
    assert re.search(r'3 observations</a>: <span class="badge v-reproduced"><b>1</b> '
                     r"reproduced</span> · .*<b>1</b> partly.*<b>1</b> not reproduced.*"
                     r"<b>0</b> not attempted", first)
    # What the rig set fails, named on its card and linked to the observation's entry.
    assert ('Not reproduced: <a href="#o-thesis1983_rig-observation.4_4_2.coasts_at_ten_psig">'
            "4.4.2 coasts at ten psig</a>.") in first
    board = html.split('id="scoreboard"', 1)[1].split("</section>", 1)[0]
    for text in ("the hardware thirty times gain", "criterion of thirty_times_gain",
                 "measured thirty_times_gain", "20 times, not 30", "no chatter model"):
        assert text in board
    assert 'id="scoreboard-thesis1983_rig"' in board


def test_without_observations_the_first_screen_says_so_plainly(tmp_path):
    _, files = fabricated_report(tmp_path, with_observations=False)
    html = files.index.read_text()
    first = html.split('id="first-screen"', 1)[1].split("</section>", 1)[0]
    assert first.count(NONE_SCORED) == 2  # each set
    assert "No reproduction in this report scores an observation" in html
    assert "0 observations of the hardware" in html


def test_a_report_without_reproductions_says_so_and_escapes_what_it_shows():
    empty = render_index([])
    assert "This report has no metrics." in empty
    assert "No row of this report has a thesis number to draw." in empty
    hostile = Metric("<script>x</script>", 1.0, "1", "<b>s</b>", thesis=1.0)
    page = render_index([Section(Reproduction("k", "<i>t</i>", "c", "n", metrics=[hostile]))])
    assert "<script>x" not in page and "&lt;script&gt;x&lt;/script&gt;" in page
    assert "<b>s</b>" not in page


def test_the_agreement_figure_links_every_drawable_thesis_row_to_its_row(built):
    _, sections, _, html = built
    figure = html.split('id="agreement"', 1)[1].split("</figure>", 1)[0]
    thesis_rows = [a for m, a in _rows(sections) if m.thesis is not None]
    assert len(thesis_rows) == 11
    # ours NaN (fab.run.nan_ours) has no point on log axes; each other row has one on each
    # panel, linking to its row, with a tooltip naming it.
    linked = re.findall(r'<a href="#([^"]+)"><title>([^<]+)</title>', figure)
    assert len(linked) == 2 * 10
    page_ids = set(_parsed(html).ids)
    assert {anchor for anchor, _ in linked} <= page_ids
    assert "10 of 11 drawn" in figure
    tips = dict(linked)
    assert tips["m-fab_1-fab.table.pressure"].endswith("agrees (an input: not counted)")
    assert 'target="_blank"' not in figure and "<?xml" not in figure


# ----- the sections --------------------------------------------------------------------------


def test_metrics_tables_have_six_columns_and_fold_the_rest(built):
    _, _, _, html = built
    head = re.findall(r'<span class="c-(\w+)[^"]*">([^<]+)</span>',
                      html.split('<div class="mhead">', 1)[1].split("</div>", 1)[0])
    assert [c for c, _ in head] == ["name", "thesis", "ours", "unit", "diff", "status"]
    section = html.split('<section class="repro" id="fab_1">', 1)[1].split("</section>")[0]
    # The rows without a thesis number folded under their count; one against expected.
    assert ("<summary>2 rows without a thesis number, 1 of them against phact's expected "
            "value</summary>") in section
    delta_h = section.split('id="m-fab_1-fab.run.delta_h"', 1)[1].split("</details>")[0]
    assert "⚠ misprint (8)" in delta_h  # the status in its column, the errata item folded
    assert 'href="thesis-errata.html#item-8"' in delta_h
    stiffness = section.split('id="m-fab_1-fab.table.stiffness"', 1)[1].split("</details>")[0]
    assert "-0.2" in stiffness and "eq. 5.3 at 80 % of supply" in stiffness
    # 4232 N/m = 290 lbf/ft, folded with the origin and source.
    assert "thesis 290 lbf/ft" in stiffness and "<dd>closed form</dd>" in stiffness
    assert 'class="mrow unexplained"' in section and "⚠ unexplained" in section
    assert "<style>" in html and "<link" not in html and "<script src" not in html


def test_every_contents_link_has_its_target(built):
    _, sections, _, html = built
    parsed = _parsed(html)
    nav = _parsed(html.split('<nav id="contents"', 1)[1].split("</nav>", 1)[0])
    assert {s.reproduction.key for s in sections} <= set(nav.links)
    assert set(parsed.links) <= set(parsed.ids)
    assert len(parsed.ids) == len(set(parsed.ids))  # no anchor twice


def test_figures_are_lazy_2x_pngs_shown_at_their_native_size(built):
    folder, _, files, html = built
    for name, inches in (("fab_1.png", NARROW_IN), ("fab_2.png", WIDE_IN)):
        with Image.open(folder / name) as image:
            assert image.size == (round(inches[0] * REPORT_DPI), round(inches[1] * REPORT_DPI))
            assert image.info["dpi"][0] == pytest.approx(REPORT_DPI, abs=0.01)
        # 96 CSS px per figure inch: the figure's 9 pt text reads as 9 pt.
        width, height = round(inches[0] * 96), round(inches[1] * 96)
        assert (f'<img src="{name}" width="{width}" height="{height}" loading="lazy" '
                f'decoding="async" data-density="{DENSITY}"') in html
    assert sorted(p.name for p in files.figures) == ["fab_1.png", "fab_2.png"]


def test_no_figure_text_is_smaller_than_9_pt():
    fig = canvas("tiny", (4.0, 3.0))
    ax = fig.subplots()
    ax.plot([1, 2], [1, 2], label="legend")
    ax.legend(fontsize=6)
    ax.tick_params(labelsize=7)
    inset = ax.inset_axes([0.6, 0.6, 0.3, 0.3])
    inset.set_xlabel("inset", fontsize=5)
    readable(fig)
    fig.canvas.draw()  # the ticks a new layout makes keep the size
    sizes = [t.get_fontsize() for t in fig.findobj(Text) if t.get_text()]
    assert min(sizes) == MIN_FONT_PT
    assert fig.texts[0].get_fontsize() == 12  # a larger one is left alone


def test_small_labels_of_ticks_already_made_are_raised_and_no_tick_is_made():
    fig = canvas("ticks", (4.0, 3.0))
    ax, log = fig.subplots(1, 2)
    ax.set_xticks([0.0, 0.5, 1.0], ["a", "b", "c"], fontsize=6)  # labels of ticks made now
    log.set_xscale("log")
    log.set_xlim(1e-2, 1e2)
    log.xaxis.set_minor_locator(LogLocator(subs=range(2, 10), numticks=99))  # 8 a decade
    readable(fig)
    assert [t.get_fontsize() for t in ax.get_xticklabels()] == [MIN_FONT_PT] * 3
    # A log axis's minor ticks are made when drawn, not by readable (one per locator
    # position: hundreds on Table 5-I's map); drawn, they take the axis's settings.
    made = len(vars(log.xaxis).get("minorTicks", ()))
    assert made <= 1
    fig.canvas.draw()
    assert len(log.xaxis.minorTicks) >= 8 * 4  # at least the four decades in view
    assert min(t.get_fontsize() for t in fig.findobj(Text) if t.get_text()) == MIN_FONT_PT


def test_the_one_file_carries_its_figures_errata_and_metrics(built):
    folder, _, files, _ = built
    page = files.one_file.read_text()
    assert files.one_file.name == "phact-report.html"
    assert 'src="fab_' not in page and page.count('src="data:image/png;base64,') == 2
    png = re.search(r'src="data:image/png;base64,([^"]+)"', page).group(1)
    assert base64.b64decode(png) == (folder / "fab_1.png").read_bytes()
    # The misprint links the errata in the page itself, whose item 8 is anchored there.
    assert 'href="#item-8"' in page and 'id="item-8"' in page
    data = re.search(r'href="data:application/json;base64,([^"]+)" download="metrics.json"',
                     page).group(1)
    assert json.loads(base64.b64decode(data)) == json.loads(files.metrics.read_text())
    assert set(_parsed(page).links) <= set(_parsed(page).ids)


# ----- the thesis's numbers on the plots -----------------------------------------------------


def _fit(flow_gain: float, damping: float) -> FrequencyResponseFit:
    return FrequencyResponseFit(
        flow_gain=flow_gain, damping=damping, leakage=0.0, flow_gain_std=0.0,
        damping_std=0.0, leakage_std=0.0, covariance=np.zeros((2, 2)),
        free_parameters=("flow_gain", "damping"), piston_area=6.97e-4, total_mass=5.4,
        air_compliance=6.4e-11, spool_time_constant=None, order=2, rms_relative_error=0.1,
        points=10)


def test_a_bode_family_draws_eq_4_7_with_the_thesis_g_o_and_b_o():
    ours = _fit(6.0e-5, 250.0)
    metrics = [
        Metric("fig4_5.a_d_1.0.fitted_flow_gain", 6.0e-5, "m**5/(s*A)", "Table 4-I",
               thesis=1.394e-4),
        Metric("fig4_5.a_d_1.0.fitted_damping", 250.0, "N*s/m", "Table 4-I", thesis=172.2),
        Metric("fig4_5.a_d_1.0.lowest_halted_frequency", 12.9, "Hz", "Sec. 4.3"),
        Metric("fig4_3.M_L_0.00slug.lowest_halted_frequency", 12.9, "Hz", "Sec. 4.3",
               thesis=20.0),
    ]
    printed = _thesis_fit(metrics, "a_d = 1.0", ours)
    assert printed is not None
    # Eq. 4.7 at s = 0 without leakage: v/I = G_o/A_p^2; its s-term is B_o/M_T.
    dc = abs(printed.response(1e-4)[0])
    assert dc == pytest.approx(1.394e-4 / 6.97e-4**2, rel=1e-6)
    assert printed.denominator[1] == pytest.approx(172.2 / 5.4, rel=1e-12)
    assert _thesis_fit(metrics, "damper removed", ours) is None  # no thesis numbers
    assert [m.thesis for m in _printed_halting(metrics)] == [20.0]
