"""The registry of every thesis table and figure phact reproduces, and running it into a report.

Adding a reproduction is one line in ``REGISTRY``: a key (also the figure's file name), a
callable returning a :class:`~phact.experiments.base.Reproduction`, and optionally the
function that draws its figure (runs without one get :func:`phact.report.figures.plot_runs`).
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable, Iterable, Sequence
from contextlib import nullcontext
from functools import partial
from multiprocessing.pool import Pool
from pathlib import Path
from typing import Any, NamedTuple

import numba

from phact.engine.limits import limits_environment
from phact.errors import ParameterError
from phact.experiments import (
    chapter3,
    chapter4_frequency,
    chapter4_loci,
    chapter5_catch,
    chapter5_damping,
    chapter5_dynamics,
    chapter5_loci,
    chapter5_map,
    chapter5_position,
    chapter5_stiffness,
    delta_h,
    rig,
    rig_band,
    rig_position,
)
from phact.experiments.base import Metric, Reproduction
from phact.experiments.chapter6 import baseline as ch6_baseline
from phact.experiments.chapter6 import damper_outside, pressure_feedback, semi_active_damper
from phact.experiments.chapter6 import design as ch6_design
from phact.experiments.chapter6 import friction as ch6_friction
from phact.experiments.chapter6 import lead_lag as ch6_lead_lag
from phact.experiments.chapter6 import state_feedback as ch6_state_feedback
from phact.experiments.chapter6 import valves as ch6_valves
from phact.experiments.chapter6 import zwidth as ch6_zwidth
from phact.experiments.observations import data_chapter3 as obs3
from phact.experiments.observations import data_chapter4 as obs4
from phact.experiments.observations import data_chapter5 as obs5
from phact.experiments.observations import data_chapter6 as obs6
from phact.experiments.observations import score
from phact.parameters import THESIS_SET, load_parameter_set, load_payload
from phact.parameters.reference import dimensionless_parameters, reference_variables
from phact.report import ReportFiles, Section, write_report
from phact.report import figures as fig
from phact.report import figures_chapter6 as fig_ch6
from phact.report import figures_chapter6_items as fig_ch6_items
from phact.report import figures_damping as fig_damping
from phact.report import figures_dynamics as fig_dynamics
from phact.report import figures_impedance as fig_impedance
from phact.report import figures_linear as fig4
from phact.report import figures_map as fig_map
from phact.report import figures_rig as fig_rig
from phact.report import figures_stiffness as fig_stiffness
from phact.simulation import load_kernels
from phact.system import unspecialized
from phact.units import convert
from phact.workers import start_workers

__all__ = [
    "REGISTRY",
    "Entry",
    "reproduce",
    "run_entry",
    "select",
    "table3_2",
    "table3_4",
]


# Table 3-II, p. 54, the foot (lbf-ft-slug) column as printed, in the units of
# ReferenceVariables.as_rows(); the formula printed for b* is a misprint (errata item 7).
TABLE3_2_PRINTED: dict[str, float] = {
    "pressure": 1.8e4,
    "temperature": 520.0,
    "density": 0.02,
    "volume": 3.5e-3,
    "spool_position": 0.0017,
    "position": 0.47,
    "velocity": 9.4,
    "current": 10.0,
    "damper_orifice_area": 1.9e-4,
    "hydraulic_load_pressure": 4.4e3,
    "stiffness": 290.0,
    "damping": 14.0,
    "natural_frequency": 76.0,
    "damping_ratio": 1.9,
}

# Table 3-IV, p. 57, as printed; delta_h and r_m are misprints (errata items 8 and 9).
TABLE3_4_PRINTED: dict[str, float] = {
    "delta_b": 0.40,
    "delta_h": 0.76,
    "l_a": 0.050,
    "r_m": 0.37,
    "r_b": 1.0,
    "r_rho": 0.81,
    "p_av": 0.64,
    "k": 1.4,
    "t_omega": 0.6,
    "c_d": 0.65,
    "c_do": 0.16,
    "p_atm": 0.12,
    "f_stat_without_damper": 0.044,
    "f_slip_without_damper": 0.016,
    "f_stat_with_damper": 0.052,
    "f_slip_with_damper": 0.030,
}

_TABLE_NOTES: dict[str, str] = {
    "table3_2.damping": "the table prints the formula A_p P*/V*, a misprint for A_p P*/v*; "
    "the value agrees (docs/thesis-errata.md item 7)",
    "table3_4.delta_h": "no combination of printed values gives 0.76; phact computes "
    "(A_h/A_p) P_hl*/P* (docs/thesis-errata.md item 8)",
    "table3_4.r_m": "r_m = (m + M_L)/m >= 1; 0.37 is the total mass M_T = 0.37 slug printed "
    "in its place (docs/thesis-errata.md item 9)",
}


def _table_metric(name: str, symbol: str, ours: float, unit: str, thesis: float,
                  source: str, **thesis_units: Any) -> Metric:
    return Metric(
        name, ours, unit or "1", source, thesis=thesis,
        note=_TABLE_NOTES.get(name, symbol), **thesis_units,
    )


def table3_2() -> Reproduction:
    """Table 3-II: the reference variables computed from thesis1983 vs the printed values."""
    ref = reference_variables(load_parameter_set(THESIS_SET))
    metrics = []
    for name, symbol, si, si_unit, ours_t, thesis_unit in ref.as_rows():
        if name not in TABLE3_2_PRINTED:
            continue
        printed = TABLE3_2_PRINTED[name]
        dimensional = bool(thesis_unit) and thesis_unit != si_unit
        metrics.append(
            _table_metric(
                f"table3_2.{name}", symbol, si, si_unit,
                convert(printed, thesis_unit, si_unit), "Table 3-II, p. 54",
                thesis_unit=thesis_unit if dimensional else "",
                ours_in_thesis_unit=ours_t if dimensional else None,
                thesis_in_thesis_unit=printed if dimensional else None,
            )
        )
    params = load_parameter_set(THESIS_SET)
    metrics.append(Metric(
        "sec_6_5.maximum_supply_pressure", params.supply_pressure, "Pa",
        "Sec. 6.5, p. 120: 'a maximum supply pressure of only 120 psig'",
        thesis=convert(120.0, "psi", "Pa") + params.atmospheric_pressure,
        note="the set's supply, Table 3-II's P* = 125 psia (110 psig, as Sec. 4.3's tests), "
        "against the 120 psig of Sec. 6.5 (errata item 46)",
        thesis_unit="psi", ours_in_thesis_unit=convert(params.supply_pressure, "Pa", "psi"),
        thesis_in_thesis_unit=120.0 + convert(params.atmospheric_pressure, "Pa", "psi"),
        origin="input"))
    return Reproduction(
        "table3_2", "Reference variables", "Table 3-II: Reference Variables",
        "Computed by phact from the thesis1983 parameter set (never typed in) and compared "
        "with the table's printed foot-column values, rounded there to two figures. "
        "Nothing is simulated.",
        metrics=metrics, settings={"parameter set": THESIS_SET},
    )


def table3_4() -> Reproduction:
    """Table 3-IV: the dimensionless groups of thesis1983 and its payload vs the printed ones."""
    params = load_parameter_set(THESIS_SET)
    payload = load_payload(THESIS_SET)
    mass, damping = (0.0, 0.0) if payload is None else (payload.mass, payload.damping)
    groups = dimensionless_parameters(params, mass, damping)
    metrics = [
        _table_metric(
            f"table3_4.{name}", symbol, value, "", TABLE3_4_PRINTED[name], "Table 3-IV, p. 57"
        )
        for name, symbol, value, *_ in groups.as_rows()
        if name in TABLE3_4_PRINTED
    ]
    return Reproduction(
        "table3_4", "Dimensionless parameter values",
        "Table 3-IV: Dimensionless Parameter Values Used for Simulations",
        "Computed by phact from the thesis1983 parameter set and its payload. Most groups "
        "were used to build that set, so they agree to the print's rounding by construction; "
        "delta_h and r_m are computed from dimensional values and expose misprints of the "
        "table. Nothing is simulated.",
        metrics=metrics,
        settings={"parameter set": THESIS_SET, "payload": f"M_L = {mass:.4g} kg, b_L = "
                  f"{damping:.4g} N s/m"},
    )


class Entry(NamedTuple):
    """One registered reproduction: key, builder and (optionally) its figure's plotter.

    ``cost`` is its rough run time in seconds (build and figure, one core), used only to
    start the longest first when entries run in parallel.
    """

    key: str
    build: Callable[[], Reproduction]
    plot: fig.Plotter | None = None
    cost: float = 0.5


REGISTRY: tuple[Entry, ...] = (
    Entry("table3_2", table3_2, cost=0.05),
    Entry("table3_4", table3_4, cost=0.05),
    Entry("fig3_12", chapter3.force_immobilized, fig.plot_fig3_12),
    Entry("fig3_13", chapter3.velocity_open_loop, fig.plot_fig3_13),
    Entry("fig3_14", chapter3.position_closed_loop, fig.plot_fig3_14),
    Entry("fig4_3", chapter4_frequency.mass_family, fig4.plot_bode_family, cost=1.5),
    Entry("fig4_4", chapter4_frequency.pressure_family, fig4.plot_bode_family, cost=0.9),
    Entry("fig4_5", chapter4_frequency.damping_family, fig4.plot_bode_family, cost=1.1),
    Entry("fig4_6", chapter4_frequency.fitted_poles, fig4.plot_pole_map),
    Entry("table4_1", chapter4_loci.table4_1, fig4.plot_pole_map),
    Entry("fig4_8", chapter4_loci.position_locus, fig4.plot_locus_with_steps),
    Entry("fig4_9", chapter4_loci.velocity_locus, fig4.plot_locus_with_steps),
    Entry("fig4_10", chapter4_loci.damped_position_loci, fig4.plot_locus_with_steps),
    Entry("fig4_11", chapter4_loci.force_locus, fig4.plot_locus_with_steps),
    Entry("parameter_loci", chapter4_loci.parameter_loci, fig4.plot_parameter_loci),
    Entry("fig5_1", chapter5_stiffness.stiffness_curves, fig_stiffness.plot_fig5_1),
    Entry("fig5_2", chapter5_stiffness.stiffness_vs_pressure, fig_stiffness.plot_fig5_2,
          cost=1.3),
    Entry("fig5_3", chapter5_stiffness.stiffness_vs_position, fig_stiffness.plot_fig5_3),
    Entry("damping_5_2_2", chapter5_damping.passive_damping, fig_damping.plot_passive_damping,
          cost=2.2),
    Entry("position_stiffness_5_3", chapter5_position.position_feedback_stiffness,
          fig_impedance.plot_position_stiffness),
    Entry("fig5_5", chapter5_loci.impedance_loci, fig_impedance.plot_impedance_loci),
    Entry("table5_1", chapter5_map.reachable_impedance, fig_map.plot_impedance_map, cost=17.0),
    Entry("fig5_6", chapter5_dynamics.initial_condition_responses,
          fig_dynamics.plot_initial_condition_responses),
    Entry("tracking_5_5_2", chapter5_dynamics.bungee_tracking, fig_dynamics.plot_bungee_tracking),
    Entry("fig5_7", chapter5_catch.catch_open_loop, fig_dynamics.plot_catch),
    Entry("fig5_8", chapter5_catch.catch_impedance, fig_dynamics.plot_catch),
    Entry("fig6_1", chapter5_loci.force_control_loci_with_spool, fig_impedance.plot_impedance_loci),
    Entry("fig6_3", chapter5_damping.valve_selection_chart, fig_damping.plot_valve_selection_chart),
    Entry("rig_table4_1", rig.rig_frequency_response, fig4.plot_bode_family, cost=3.0),
    Entry("rig_force_loop", rig.force_loop_limits, fig_rig.plot_force_loop_limits, cost=4.0),
    Entry("rig_position_loop", rig_position.rig_position_loop, cost=1.0),
    Entry("rig_table5_1", rig.rig_impedance, fig_map.plot_impedance_map, cost=12.0),
    Entry("rig_line_band", rig_band.rig_line_band, cost=6.0),
    Entry("ch6_baseline", ch6_baseline.baseline, fig_ch6.plot_figures_of_merit, cost=1.5),
    Entry("ch6_zwidth", ch6_zwidth.passivity, fig_ch6.plot_z_width_maps, cost=3.0),
    Entry("ch6_state_feedback", ch6_state_feedback.state_feedback_impedance,
          fig_ch6.plot_sweeps, cost=3.0),
    Entry("ch6_pressure_feedback", pressure_feedback.pressure_feedback,
          fig_ch6_items.plot_against_unchanged, cost=3.0),
    Entry("ch6_semi_active_damper", semi_active_damper.semi_active_damper,
          fig_ch6_items.plot_against_unchanged, cost=2.5),
    Entry("ch6_damper_outside", damper_outside.damper_outside,
          fig_ch6_items.plot_against_unchanged, cost=3.0),
    Entry("ch6_valves", ch6_valves.valve_choices, fig_ch6_items.plot_valve_choices, cost=3.5),
    Entry("ch6_friction", ch6_friction.friction_laws, fig_ch6_items.plot_friction_laws,
          cost=6.5),
    Entry("ch6_lead_lag", ch6_lead_lag.lead_lag_limits, fig_ch6_items.plot_lead_lag_limits,
          cost=2.5),
    Entry("ch6_design", ch6_design.design_studies, fig_ch6.plot_sweeps, cost=4.0),
    Entry("printed_delta_h", delta_h.printed_against_corrected, cost=8.0),
    *(Entry(f"observations{chapter}_{name}", partial(build, name), cost=cost)
      for name in (THESIS_SET, rig.RIG_SET)
      for chapter, build, cost in ((3, obs3.chapter3_data, 1.0), (4, obs4.chapter4_data, 6.0),
                                   (5, obs5.chapter5_data, 5.0), (6, obs6.chapter6_data, 3.0))),
)
"""Every reproduction, in report order; the scoreboard of the hardware's observations is
judged from them all once they are done (:func:`with_scoreboard`)."""


def select(keys: Iterable[str] | None, entries: Sequence[Entry] = REGISTRY) -> list[Entry]:
    """The entries named by ``keys`` (registry order), all of them for None or empty.

    Raises KeyError naming the unknown keys and the known ones.
    """
    wanted = list(keys or [])
    if not wanted:
        return list(entries)
    known = [e.key for e in entries]
    unknown = [k for k in wanted if k not in known]
    if unknown:
        raise KeyError(f"unknown reproduction {', '.join(unknown)}; known: {', '.join(known)}")
    return [e for e in entries if e.key in wanted]


def with_scoreboard(sections: list[Section]) -> list[Section]:
    """``sections`` and, where they measured the observations of the hardware, the
    scoreboard judged from their metrics (``phact.experiments.observations``)."""
    board = score(section.reproduction for section in sections)
    return sections if board is None else [*sections, Section(board)]


def run_entry(entry: Entry, out_dir: str | Path) -> Section:
    """Build one reproduction and draw its figure (``<key>.png`` in ``out_dir``) if it has runs."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    # One compiled system for every reproduction: the few runs of the thesis's own
    # composition would not repay compiling its specialized system too.
    with unspecialized():
        reproduction = entry.build()
    if not reproduction.runs and entry.plot is None:
        return Section(reproduction)
    plot = entry.plot or fig.plot_runs
    name = f"{entry.key}.png"
    plot(reproduction, out / name)
    return Section(reproduction, name)


WORTH_A_WORKER = 4.0
"""Estimated seconds of work below which the entries run in this process: starting a worker
process (importing phact) takes about two."""


def reproduce(
    out_dir: str | Path,
    entries: Sequence[Entry] = REGISTRY,
    on_start: Callable[[Entry], None] | None = None,
    on_done: Callable[[Entry, Section], None] | None = None,
    jobs: int = 1,
    workers: Pool | None = None,
) -> tuple[list[Section], ReportFiles]:
    """Run ``entries`` and write the report into ``out_dir``; sections keep registry order.

    With ``jobs`` > 1 the entries run in that many processes, this one and ``jobs - 1``
    workers, longest first; each entry's numbers are the same however it runs. Worker
    processes are spawned: a script that asks for them must guard its own work with
    ``if __name__ == "__main__":``.

    Parameters
    ----------
    out_dir : str or Path
        The report's folder.
    entries : sequence of Entry, optional
        The reproductions to run (default: all of ``REGISTRY``).
    on_start : callable, optional
        Called with each entry as it starts (for progress display).
    on_done : callable, optional
        Called with each entry and its section as it ends.
    jobs : int, optional
        Processes, >= 1 (default 1; ``phact reproduce`` uses ``phact.workers.default_jobs``).
    workers : Pool, optional
        The ``jobs - 1`` workers, started by the caller with ``phact.workers.start_workers``;
        None (default): started here with the work limits in force.

    Returns
    -------
    tuple of (list of Section, ReportFiles)
        The sections in registry order, and the report's files.

    Raises
    ------
    ParameterError
        For ``jobs`` that is not a whole number >= 1.
    """
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ParameterError("jobs", jobs, "must be a whole number of worker processes >= 1")
    if jobs == 1 or len(entries) < 2 or sum(e.cost for e in entries) < WORTH_A_WORKER:
        sections = []
        for entry in entries:
            if on_start is not None:
                on_start(entry)
            section = run_entry(entry, out_dir)
            sections.append(section)
            if on_done is not None:
                on_done(entry, section)
        sections = with_scoreboard(sections)
        return sections, write_report(out_dir, sections)
    return _reproduce_in_parallel(out_dir, entries, on_start, on_done, jobs, workers)


def _reproduce_in_parallel(
    out_dir: str | Path,
    entries: Sequence[Entry],
    on_start: Callable[[Entry], None] | None,
    on_done: Callable[[Entry, Section], None] | None,
    jobs: int,
    workers: Pool | None,
) -> tuple[list[Section], ReportFiles]:
    """This process is one of the ``jobs`` workers, spawned processes the others: it starts on
    the longest entry while they are still importing, and a worker that finishes is handed
    the next entry at once. Ctrl-C stops them all (figures are written whole or not at all)."""
    # Compiled here, so that workers only load them; no reproduction summarizes, so the
    # summary batch is not compiled for them, nor the specialized system (``run_entry``).
    load_kernels(summaries=False, specialized=False)
    waiting = sorted(range(len(entries)), key=lambda i: -entries[i].cost)
    lock = threading.Lock()
    done: dict[int, Section] = {}
    failures: queue.Queue = queue.Queue()
    threads = numba.get_num_threads()
    numba.set_num_threads(1)  # as in the workers: the processes themselves fill the cores

    def next_entry() -> int | None:
        with lock:
            if not waiting:
                return None
            index = waiting.pop(0)
        if on_start is not None:
            on_start(entries[index])
        return index

    def finish(index: int, section: Section) -> None:
        done[index] = section
        if on_done is not None:
            on_done(entries[index], section)

    try:
        with nullcontext(workers) if workers is not None else start_workers(
            jobs - 1, __name__, limits_environment()
        ) as pool:

            def hand_out() -> None:
                index = next_entry()
                if index is None:
                    return

                def succeeded(section: Section, index: int = index) -> None:
                    finish(index, section)
                    hand_out()

                pool.apply_async(
                    run_entry, (entries[index], out_dir),
                    callback=succeeded, error_callback=failures.put,
                )

            mine = next_entry()  # the longest, before the workers have even started
            for _ in range(jobs - 1):
                hand_out()
            while mine is not None:
                finish(mine, run_entry(entries[mine], out_dir))
                mine = next_entry()
            while len(done) < len(entries):
                try:
                    raise failures.get(timeout=0.05)
                except queue.Empty:
                    continue
    finally:
        numba.set_num_threads(threads)
    sections = with_scoreboard([done[i] for i in range(len(entries))])
    return sections, write_report(out_dir, sections)
