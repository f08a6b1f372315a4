"""What a new user met in the first hour (issue 13, item 5), each kept fixed.

One set of verdict words for the impedance map; ``phact parameters`` naming only the sets it
accepts; the report's errata page rendered as tables; ``simulate --plot`` drawing the command
and a caught mass; a notice while numba compiles instead of ~13 s of silence.
"""

from __future__ import annotations

import importlib.util
import re
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from phact.analysis.testbench import verdicts
from phact.analysis.testbench.verdicts import STABLE_VERDICTS, VERDICTS
from phact.cli import app
from phact.errors import ParameterError

runner = CliRunner()
ROOT = Path(__file__).resolve().parents[2]
OLD_WORDS = ("decays", "rings", "creeps", "stuck", "never broke away", "stable, still")
"""The words the README, the table and the legend used to say differently (issue 13)."""


# ----- verdict words ---------------------------------------------------------------------------


def test_the_verdict_words_are_defined_once_and_plain():
    constants = {value for name, value in vars(verdicts).items() if name.isupper()
                 and isinstance(value, str)}
    assert constants == set(VERDICTS)
    assert set(STABLE_VERDICTS) == {"settled", "still ringing", "still drifting"}
    for word in VERDICTS:
        assert word not in OLD_WORDS
        assert re.fullmatch(r"[a-z ]+", word), word  # words, no codes


def test_the_plot_legend_says_the_verdict_words():
    from phact.report.figures_map import VERDICT_STYLE

    assert list(VERDICT_STYLE) == list(VERDICTS)
    assert all(style["label"] == verdict for verdict, style in VERDICT_STYLE.items())


def test_readme_and_the_impedance_doc_list_every_verdict_word():
    readme = " ".join((ROOT / "README.md").read_text().split())
    doc = (ROOT / "docs" / "impedance.md").read_text()
    for word in VERDICTS:
        assert f"`{word}`" in readme, word
        assert re.search(rf"^\| {word} \| (yes|no) \|", doc, re.MULTILINE), word
    for old in ("decays, rings", "grows, limit cycle, end stop)", "never broke away"):
        assert old not in readme and old not in doc


def test_the_map_table_prints_the_verdict_words_of_its_rows():
    """At 0.3 mA/lbf without velocity feedback, 300 lbf/ft settles and 2050 lbf/ft breaks the
    Routh limit of eq. 5.12 by far (tests/integration/test_impedance_map.py): one stable word,
    one not."""
    arguments = ["impedance-map", "--stiffness", "300,2050 lbf/ft", "--force-gain",
                 "0.3 mA/lbf"]
    result = runner.invoke(app, [*arguments, "--json"])
    assert result.exit_code == 0, result.output
    import json

    rows = json.loads(result.stdout)["rows"]
    assert {row["verdict"] for row in rows} <= set(VERDICTS)
    verdict = {round(row["stiffness"] / 14.5939): row["verdict"] for row in rows}  # lbf/ft
    assert verdict[300] == "settled"
    assert verdict[2050] not in STABLE_VERDICTS
    table = runner.invoke(app, arguments, env={"COLUMNS": "80"})
    for row in rows:
        assert row["verdict"] in table.stdout


# ----- parameter sets named in errors ----------------------------------------------------------


def test_an_unknown_set_lists_only_the_sets_that_command_accepts():
    from phact.parameters import (
        available_parameter_sets,
        load_linear_parameters,
        load_parameter_set,
    )

    actuator, linear = available_parameter_sets("actuator"), available_parameter_sets("linear")
    assert "thesis1983" in actuator and "thesis1983_linear" in linear
    assert not set(actuator) & set(linear)
    assert sorted(actuator + linear) == available_parameter_sets()
    for name in actuator:  # every set it lists, it loads
        load_parameter_set(name)
    with pytest.raises(ParameterError) as error:
        load_parameter_set("nosuchset")
    for name in linear:
        assert name not in str(error.value)
    assert "thesis1983_rig" in str(error.value)
    with pytest.raises(ParameterError) as error:
        load_linear_parameters("nosuchset")
    assert "thesis1983_linear" in str(error.value)
    assert "thesis1983_rig" not in str(error.value)
    with pytest.raises(ParameterError, match="kind"):
        available_parameter_sets("nonlinear")


def test_phact_parameters_nosuchset_names_only_what_it_accepts(assert_user_error):
    result = runner.invoke(app, ["parameters", "nosuchset"])
    assert_user_error(result, "nosuchset", "thesis1983")
    assert "thesis1983_linear" not in result.output


# ----- the errata page -------------------------------------------------------------------------


def test_the_errata_page_renders_its_tables():
    from phact.report.html import errata_html

    page = errata_html((ROOT / "docs" / "thesis-errata.md").read_text())
    assert page.count("<table>") >= 3  # parameter values, equations, chapters 4-5
    assert "|---" not in page and "| # |" not in page  # no raw markdown pipes
    items = re.findall(r'<tr id="item-(\d+)">', page)
    assert [int(n) for n in items] == list(range(1, len(items) + 1))
    assert len(items) >= 45  # the items docs/report.md cites, 1 to 45
    assert "<strong>7.5e-3 ft^2</strong>" in page  # markdown bold, rendered


# ----- simulate --plot -------------------------------------------------------------------------


def _labels(axis) -> list[str]:
    return [line.get_label() for line in axis.get_lines()]


def test_the_run_plot_draws_the_set_point_and_the_caught_mass():
    from phact.report.figures import RUN_PANELS, run_figure
    from phact.scenario import load_scenario

    catch = load_scenario(ROOT / "examples" / "impedance_catch.toml")
    result = catch.run()
    figure = run_figure(result, "catch")
    assert len(figure.axes) >= len(RUN_PANELS) == 5
    position, velocity = figure.axes[0], figure.axes[1]
    assert "command (set-point)" in _labels(position)
    assert "free mass's face" in _labels(position) and "free mass" in _labels(velocity)
    face = next(line for line in position.get_lines() if line.get_label() == "free mass's face")
    # The mass starts 1 mm from the load cell (examples/impedance_catch.toml), in mm.
    assert np.asarray(face.get_ydata())[0] == pytest.approx(1.0, abs=1e-9)
    command = next(line for line in position.get_lines()
                   if line.get_label() == "command (set-point)")
    assert np.allclose(command.get_ydata(), 0.0)  # x_set = 0 in


def test_simulate_plot_help_says_what_it_draws():
    result = runner.invoke(app, ["simulate", "--help"], terminal_width=400,
                           env={"COLUMNS": "400"})
    text = " ".join(result.output.split())
    from phact.report.figures import RUN_PANELS

    for panel in RUN_PANELS:
        assert panel in text
    assert "command or set-point" in text and "free mass" in text
    assert "position and velocity to" not in text


# ----- the first compile ----------------------------------------------------------------------


def test_a_kernel_missing_from_the_cache_is_announced(tmp_path, monkeypatch):
    """A new cached njit function (its own module, its own empty cache folder) is compiled:
    the listener hears of it once, before numba compiles."""
    from phact import kernel_cache

    heard: list[str] = []
    monkeypatch.setattr(kernel_cache, "_COMPILE_LISTENERS", [heard.append])
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba"))
    module = tmp_path / "fresh_kernel_for_the_notice.py"
    module.write_text(textwrap.dedent("""
        from numba import njit

        @njit(cache=True)
        def triple(x):
            return 3.0 * x
    """))
    spec = importlib.util.spec_from_file_location("fresh_kernel_for_the_notice", module)
    loaded = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = loaded
    try:
        spec.loader.exec_module(loaded)
        assert loaded.triple(2.0) == 6.0
    finally:
        del sys.modules[spec.name]
    assert heard == ["triple"]


def test_the_command_line_says_it_is_compiling_once(monkeypatch, capsys):
    """Every command installs the notice (the app's callback); it is said once, on stderr."""
    from phact import kernel_cache
    from phact.cli import common

    result = runner.invoke(app, ["kinds", "--markdown"])
    assert result.exit_code == 0
    assert common._say_compiling in kernel_cache._COMPILE_LISTENERS
    monkeypatch.setitem(common._NOTICE, "said", False)
    capsys.readouterr()
    common._say_compiling("rhs")
    common._say_compiling("post_step")
    said = capsys.readouterr()
    assert said.out == ""
    text = " ".join(said.err.split())
    assert text.count("compiling phact's model") == 1
    assert "the first run only" in text and str(kernel_cache.cache_dir()) in text


def test_a_large_maps_verdict_count_fits_80_columns():
    """A map of more than LISTED_TESTS tests prints its verdicts counted: every word whole."""
    from types import SimpleNamespace

    from rich.console import Console

    from phact.cli.impedance import LISTED_TESTS, _verdict_table

    rows = [{"verdict": word} for word in VERDICTS for _ in range(LISTED_TESTS // 8)]
    console = Console(width=80)
    with console.capture() as captured:
        console.print(_verdict_table(SimpleNamespace(rows=rows, duration=3.0)))
    text = captured.get()
    assert max(len(line) for line in text.splitlines()) <= 80 and "…" not in text
    for word in VERDICTS:
        assert f"│ {word} " in text
