"""Every command's terminal output fits an 80-column terminal, nothing cut (issue 13, item 5).

Each command registered on the app is run here at COLUMNS=80 (or named in ``NO_TABLE`` with
the reason it prints no table): no line is wider than 80 characters, rich never cut a cell
to an ellipsis, and the numbers and names a user reads come out whole. Wider detail is under
``--out``/``--json``.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from phact.cli import app

runner = CliRunner()
ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
WIDTH = 80

MEASURED = """frequency [Hz],magnitude [ft/s/mA],phase [deg]
1,1.203,-5.1
2,1.3,-11.0
4,1.825,-32.4
6,2.27,-93.1
8,1.09,-140.3
12,0.3577,-161.7
20,0.111,-170.6
"""
"""Table 4-I's no-damper model at seven frequencies (the README's fit-frf example)."""


def _cases(tmp: Path) -> dict[str, tuple[list[str], tuple[str, ...]]]:
    """Command path -> (arguments, texts that must come out whole)."""
    (tmp / "measured.csv").write_text(MEASURED)
    position_step = str(EXAMPLES / "closed_loop_position_step.toml")
    return {
        # Identifiers whole (centre_chamber_volume, not folded mid-word) and pressures in
        # psi, as the thesis's text gives them (125 psia), not 1.8e+04 lbf/ft^2.
        "parameters": (["parameters", "thesis1983"],
                       ("supply_pressure", "Reference variables (Table 3-II)",
                        "centre_chamber_volume", "damper_discharge_coefficient",
                        "125 psi", "30.5 psi")),
        "kinds": (["kinds"], ("force_noise_bandwidth", "observer_state_feedback",
                              "`measured_velocity`,")),
        "simulate": (["simulate", str(EXAMPLES / "immobilized_force_step.toml"), "--out",
                      str(tmp / "run.csv")], ("sensor force", "psia")),
        "sweep": (["sweep", position_step, "--vary", "control.kx=values(1.2, 1.7)", "--out",
                   str(tmp / "runs.csv")], ("ok",)),
        "linearize": (["linearize", position_step], ("Closed-loop poles",)),
        "bode": (["bode", "thesis1983_linear", "--output", "velocity"], ("Hz",)),
        "rlocus": (["rlocus", position_step, "--loop", "velocity"], ("2.336 mA/(ft/s)",)),
        "fit-frf": (["fit-frf", str(tmp / "measured.csv"), "--source", "thesis1983_linear",
                     "--case", "no_damper"], ("G_o",)),
        "identify": (["identify", "thesis1983", str(EXAMPLES / "identify_open_loop.csv"),
                      "--free", "viscous_damping", "--load", "payload:thesis", "--out",
                      str(tmp / "fitted.toml")], ("viscous_damping",)),
        "impedance-map": (["impedance-map", "--stiffness", "300,2050 lbf/ft", "--force-gain",
                           "0.1,1 mA/lbf", "--duration", "1 s"], ("2050", "K_aK_F", "psia")),
        "stiffness": (["stiffness", "thesis1983", "--position", "2 in"], ("lbf/ft",)),
        "zwidth": (["zwidth", "thesis1983_linear", "--force-gain", "2e-6 A/N"],
                   ("1.33e+03", "7.4e3", "1e5")),
        "design place": (["design", "place", "thesis1983_linear", "--poles",
                          "-15,-25+25j,-25-25j,-300"], ("poles",)),
        "design lqr": (["design", "lqr", "thesis1983_linear", "--q", "1e4,1,0,0", "--r",
                        "1e4"], ("poles",)),
        "datasheet": (["datasheet", "thesis1983", "--no-measure", "--units", "thesis"],
                      ("natural stiffness, centred", "648 lbf/ft")),
        "optimize": (["optimize", "thesis1983", "--free",
                      "centre_chamber_volume=6 in**3..12 in**3", "--target",
                      "natural_stiffness_centred=500 lbf/ft"],
                     ("centre_chamber_volume", "natural_stiffness_centred", "7296.951 N/m")),
        "reproduce": (["reproduce", "--only", "table3_2", "--only", "table3_4", "--jobs", "1",
                       "--out", str(tmp / "report")],
                      ("table3_2.natural_frequency", "misprint 8", "unexplained")),
    }


NO_TABLE: dict[str, str] = {
    "fmu": "writes the FMU and prints one line, its path (tests/system/test_fmu.py runs it)",
    "app": "serves the page until stopped; what it shows is tested in a browser "
           "(tests/system/test_app_browser.py)",
}
"""Commands that print no table, each with the reason."""

SLOW = {"sweep", "identify", "impedance-map", "reproduce"}


def _registered(command=None, path=()) -> list[str]:
    command = typer.main.get_command(app) if command is None else command
    subcommands = getattr(command, "commands", None)
    if subcommands is None:
        return [" ".join(path)]
    return [name for key, sub in sorted(subcommands.items())
            for name in _registered(sub, (*path, key))]


def test_every_registered_command_is_run_here_or_says_why_not(tmp_path):
    """A command added to the app must be added to ``_cases`` (or ``NO_TABLE``)."""
    assert set(CASE_NAMES) == set(_cases(tmp_path))
    covered = set(_cases(tmp_path)) | set(NO_TABLE)
    assert set(_registered()) <= covered, set(_registered()) - covered
    assert not set(NO_TABLE) & set(_cases(tmp_path))


CASE_NAMES = ("parameters", "kinds", "simulate", "sweep", "linearize", "bode", "rlocus",
              "fit-frf", "identify", "impedance-map", "stiffness", "zwidth", "design place",
              "design lqr", "datasheet", "optimize", "reproduce")


@pytest.mark.parametrize("name", [
    pytest.param(name, marks=pytest.mark.slow) if name in SLOW else name for name in CASE_NAMES
])
def test_the_command_fits_80_columns(name, tmp_path):
    arguments, whole = _cases(tmp_path)[name]
    result = runner.invoke(app, arguments, env={"COLUMNS": str(WIDTH)})
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    widest = max(lines, key=len)
    assert len(widest) <= WIDTH, widest
    assert "…" not in result.stdout, "rich cut a cell to fit"
    for text in whole:
        assert text in result.stdout, f"{text!r} not printed whole at {WIDTH} columns"


def test_the_status_table_fits_80_columns_with_a_long_set_name():
    """The full report's sets include "thesis1983 with delta_h = 0.76 (printed)" (40
    characters): its name wraps, every count column stays whole."""
    from rich.console import Console

    from phact.cli.reproduce import status_table
    from phact.experiments.base import Metric, Reproduction
    from phact.experiments.delta_h import PRINTED_SET

    metrics = [Metric("fig4_5.x", 1.0, "1", "Fig. 4-5", thesis=1.0, parameter_set=PRINTED_SET),
               Metric("table5_1.y", 2.0, "1", "Table 5-I")]
    console = Console(width=WIDTH, record=True)
    console.print(status_table([Reproduction("k", "t", "c", "n", metrics=metrics)]))
    text = console.export_text()
    assert max(len(line) for line in text.splitlines()) <= WIDTH
    assert "…" not in text
    header = next(line for line in text.splitlines() if line.startswith("parameter set"))
    assert header.split() == ["parameter", "set", "chapter", "agrees", "misprint",
                              "explained", "unexplained", "no.", "all"]
    assert "delta_h = 0.76" in text
