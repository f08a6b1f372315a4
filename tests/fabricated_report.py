"""A report built from fabricated reproductions in a second: every status, every origin, the
hardware's observations of two sets, a narrow figure and one wider than any window.

The page tests (tests/unit/test_report_page.py) and the browser test
(tests/system/test_report_browser.py) read it; nothing is simulated.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from phact.experiments.base import Metric, Observation, Reproduction
from phact.report import ReportFiles, Section, write_report
from phact.report.canvas import canvas, save

RIG = "thesis1983_rig"

NARROW_IN, WIDE_IN = (6.0, 3.0), (14.0, 3.5)
"""The two figures' sizes, inches: the wide one is wider than the page at 1280 px."""


def _metrics() -> list[Metric]:
    return [
        Metric("fab.table.pressure", 8.618e5, "Pa", "Table 3-II", thesis=8.618e5,
               origin="input"),
        Metric("fab.table.stiffness", 4222.0, "N/m", "Table 3-II", thesis=4232.0,
               origin="closed form", note="eq. 5.3 at 80 % of supply"),
        Metric("fab.run.steady_force", 0.823, "1", "Sec. 3.3.5.2", thesis=0.82,
               origin="simulation"),
        Metric("fab.run.delta_h", 0.0455, "1", "Table 3-IV", thesis=0.76, origin="closed form",
               note="no combination of printed values gives 0.76 (docs/thesis-errata.md item 8)"),
        Metric("fab.run.flow_gain", 5.9e-5, "m**5/(s*A)", "Table 4-I", thesis=1.74e-4,
               origin="prediction", note="the model's flow gain at null is below the rig's",
               explained_by="docs/rig.md#what-was-identified-and-from-what"),
        Metric("fab.run.far", 2.0, "m/s", "p. 59", thesis=1.0),
        Metric("fab.run.pole", -30.0, "1/s", "Fig. 4-6", thesis=-31.0, origin="simulation"),
        Metric("fab.run.no_thesis", 0.14, "s", "Fig. 3-12 (lost)"),
        Metric("fab.run.commanded", 1000.0, "N/m", "Fig. 5-6 (lost)", expected=1010.0,
               expected_formula="K_x commanded"),
        Metric("fab.run.nan_ours", math.nan, "m", "Fig. 3-14 (lost)", thesis=0.1),
    ]


def _rig_metrics() -> list[Metric]:
    return [
        Metric("rig.impedance.min_stiffness", 430.0, "N/m", "Sec. 5.5.1", parameter_set=RIG),
        Metric("rig.impedance.max_stable_stiffness", 34750.0, "N/m", "Sec. 5.5.1",
               thesis=29920.0, parameter_set=RIG, origin="prediction",
               note="the thesis's 'more than 2000 lbf/ft' is a lower bound that ours passes",
               explained_by="docs/impedance.md#the-reachable-impedance-measured-551-table-5-i"),
        Metric("rig.impedance.min_damping", 4.19, "N*s/m", "Sec. 5.5.1", parameter_set=RIG),
        Metric("rig.table4_1.fitted_damping", 182.9, "N*s/m", "Table 4-I", thesis=172.2,
               parameter_set=RIG, origin="fit target"),
    ]


def observations() -> list[Observation]:
    """Three observations of the rig set (one of each of three verdicts) and one of the
    thesis's model, not attempted."""
    def seen(slug: str, verdict: str, parameter_set: str = RIG, reason: str = "") -> Observation:
        return Observation(
            f"observation.4_4_2.{slug}", parameter_set, "Sec. 4.4.2, p. 80",
            f"the hardware {slug.replace('_', ' ')}", f"criterion of {slug}",
            f"measured {slug}", verdict, reason)
    return [
        seen("force_loop_unstable", "reproduced"),
        seen("thirty_times_gain", "partly", reason="20 times, not 30"),
        seen("coasts_at_ten_psig", "not reproduced"),
        seen("chatters", "not attempted", "thesis1983", reason="no chatter model"),
    ]


def _plot(path: Path, size: tuple[float, float], title: str) -> Path:
    fig = canvas(title, size)
    ax = fig.subplots()
    t = np.linspace(0.0, 1.0, 50)
    ax.plot(t, np.sin(6 * t), label="a line")
    ax.legend(fontsize=6)  # below the report's smallest: save() raises it to 9 pt
    return save(fig, path)


def fabricated_sections(folder: Path, with_observations: bool = True) -> list[Section]:
    """Three sections (two with a figure drawn into ``folder``) and a table without one."""
    folder.mkdir(parents=True, exist_ok=True)
    first = Reproduction(
        "fab_1", "Fabricated responses", "Figure 9-1: A fabricated caption.",
        "Made up for the page's tests.", metrics=_metrics(),
        settings={"setting": "value", "a long one": "x" * 300})
    wide = Reproduction(
        "fab_2", "A wide figure on the rig set", "Figure 9-2: Wider than the window.",
        "Its figure is 14 inches wide.", metrics=_rig_metrics(),
        observations=observations() if with_observations else [])
    table = Reproduction("fab_3", "A table", "Table 9-I: Numbers only.", "No figure.",
                         metrics=[Metric("fab3.count", 3.0, "1", "p. 1", thesis=3.0,
                                         origin="input")])
    _plot(folder / "fab_1.png", NARROW_IN, "narrow")
    _plot(folder / "fab_2.png", WIDE_IN, "wide")
    return [Section(first, "fab_1.png"), Section(wide, "fab_2.png"), Section(table)]


def fabricated_report(folder: Path, with_observations: bool = True
                      ) -> tuple[list[Section], ReportFiles]:
    """The sections and the report written from them into ``folder``."""
    sections = fabricated_sections(folder, with_observations)
    return sections, write_report(folder, sections)
