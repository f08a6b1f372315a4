"""Hostile input, tried as a hostile user would (issue 19): every one ends at once with exit
status 2 and one ``error:`` line naming the input (or a documented warning), no traceback, no
partial output, and nothing it holds runs as code.

Unit expressions are checked before pint reads them (``phact.units``), input files are read
under limits (``phact.files``), sizes are refused against the work limits before any array is
made (``phact.engine.limits``), outputs are checked before any work, analysis inputs past what
the analysis can mean are refused in phact's words, Ctrl-C exits 130 with one line, and a
sweep's checkpoint folder is validated. The FMU, the kernel cache and the page's uploads have
their own files (test_fmu.py, test_kernel_cache.py, test_app_model.py).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from phact.cli import app
from phact.engine.limits import work_limits
from phact.errors import ECHOED, ParameterError, WorkLimitError
from phact.files import MAX_TOML_NESTING, parse_toml
from phact.units import MAX_UNIT_POWER, check_unit_text, parse_quantity

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
SCENARIO = EXAMPLES / "immobilized_force_step.toml"
STEP = EXAMPLES / "closed_loop_position_step.toml"
THESIS = ROOT / "src" / "phact" / "parameters" / "sets" / "thesis1983.toml"
HANGING = "125 psi*(m/m)**(9**9**9)"
"""The issue's unit: pint would compute 9**387420489 exactly, for hours."""


def _run(*args: str):
    return CliRunner().invoke(app, [str(a) for a in args])


def _with_supply(tmp_path: Path, value: str) -> Path:
    text = THESIS.read_text().replace(
        'supply_pressure = { value = "18000 lbf/ft**2"', f'supply_pressure = {{ value = "{value}"',
        1)
    assert value in text
    path = tmp_path / "hostile.toml"
    path.write_text(text, encoding="utf-8")
    return path


# ----- unit expressions ------------------------------------------------------------------------


@pytest.mark.parametrize("unit, why", [
    ("psi*(m/m)**(9**9**9)", "an exponent must be a plain number"),
    ("psi*9**9**9", "a power of a power"),
    ("psi*m**1e9/m**1e9", "a power of 1e+09"),
    ("psi*((m**10)**10)**11", "a power of 1100 through its parentheses"),
    ("psi*(10**1000)**1000", "a power of 1e+06 through its parentheses"),
    ("psi" + "*(m" * 7 + ")" * 7 + "/m**7", "parentheses nested deeper than 6"),
    ("psi" + "*m/m" * 20, "more than 80"),
    ("psi;__import__('os')", "the character ';'"),
])
def test_a_unit_that_would_not_end_is_refused_before_pint_reads_it(unit, why):
    with pytest.raises(ParameterError) as refused:
        parse_quantity(f"125 {unit}", "[pressure]", "supply_pressure")
    assert refused.value.field == "supply_pressure"
    assert "is not a unit expression phact reads" in str(refused.value)
    assert why in str(refused.value)


@pytest.mark.parametrize("unit", ["psi", "ft**5/(lbf*s)", "mA/(ft/s)", "lbf*s/ft", "m**(1/2)",
                                  "m^2", "m**-1", "degF", "µm", "%", "kg m/s**2",
                                  f"m*(km/m)**{MAX_UNIT_POWER}"])
def test_every_everyday_unit_still_reads(unit):
    assert check_unit_text(unit) is None


def test_a_parameter_file_with_the_hanging_unit_is_refused_naming_the_key(tmp_path,
                                                                         assert_user_error):
    path = _with_supply(tmp_path, HANGING)
    assert_user_error(_run("parameters", path), "supply_pressure =", "9**9**9",
                      "is not a unit expression phact reads")
    assert_user_error(_run("simulate", _scenario_using(tmp_path, path), "-o",
                           tmp_path / "run.csv"), "supply_pressure")
    assert not (tmp_path / "run.csv").exists()


def _scenario_using(tmp_path: Path, parameters: Path) -> Path:
    text = SCENARIO.read_text()
    assert 'parameters = "thesis1983"' in text
    path = tmp_path / "scenario.toml"
    path.write_text(text.replace('parameters = "thesis1983"', f'parameters = "{parameters}"'))
    return path


def test_an_option_or_a_vary_with_the_hanging_unit_is_refused(tmp_path, assert_user_error):
    assert_user_error(_run("sweep", STEP, "--vary", f"supply_pressure=uniform({HANGING}, 130 psi)",
                           "-n", "2", "-o", tmp_path / "s.csv"), "--vary supply_pressure")
    assert_user_error(_run("stiffness", "--position", "1 in*(m/m)**(9**9**9)"), "--position")
    assert not list(tmp_path.iterdir())


def test_a_csv_header_with_the_hanging_unit_is_refused_naming_the_column(tmp_path,
                                                                        assert_user_error):
    record = tmp_path / "run.csv"
    record.write_text("time [s*(m/m)**(9**9**9)],current [mA],position [m]\n"
                      + "".join(f"{i * 1e-3},{np.sin(i)},{1e-4 * i}\n" for i in range(30)))
    assert_user_error(_run("identify", "thesis1983", record, "--free", "viscous_damping",
                           "--load", "payload:thesis", "-o", tmp_path / "fit.toml"),
                      "column 'time [s*(m/m)**(9**9**9)]'", "an exponent must be a plain number")
    response = tmp_path / "frf.csv"
    response.write_text("frequency [Hz*(s*Hz)**(9**9**9)],magnitude [m/s/A],phase [deg]\n1,2,3\n")
    assert_user_error(_run("fit-frf", response), "frequency", "not a unit expression")
    assert not (tmp_path / "fit.toml").exists()


# ----- input files ---------------------------------------------------------------------------


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="named pipes are POSIX")
def test_a_named_pipe_or_a_device_is_refused_by_name_never_waited_on(tmp_path,
                                                                    assert_user_error):
    pipe = tmp_path / "pipe.toml"
    os.mkfifo(pipe)
    assert_user_error(_run("simulate", pipe), "is a named pipe, not a scenario file")
    assert_user_error(_run("parameters", pipe), "is a named pipe, not a parameter file")
    assert_user_error(_run("identify", "thesis1983", pipe, "--free", "viscous_damping",
                           "--load", "immobilized", "-o", tmp_path / "f.toml"), "pipe.toml")
    if Path("/dev/zero").exists():
        assert_user_error(_run("parameters", "/dev/zero"), "'/dev/zero': is a device")


def test_a_file_past_the_size_cap_is_refused_with_the_limit_and_its_variable(
        tmp_path, monkeypatch, assert_user_error):
    path = tmp_path / "big.toml"
    path.write_text(SCENARIO.read_text() + "# " + "x" * 5000 + "\n")
    monkeypatch.setenv("PHACT_MAX_INPUT", "4 kB")
    assert_user_error(_run("simulate", path), "is 5.", "more than the limit of 4 kB",
                      "PHACT_MAX_INPUT")
    monkeypatch.setenv("PHACT_MAX_INPUT", "1 MB")  # raised: the same file is read
    assert _run("kinds").exit_code == 0
    from phact.scenario import read_scenario_document

    assert read_scenario_document(path)["duration"]


@pytest.mark.parametrize("nested", [
    "a = " + "[" * 100_000 + "]" * 100_000,
    "a = " + "{ b = " * 50_000 + "1" + " }" * 50_000,
    "a" + ".b" * 50_000 + " = 1",
])
def test_deep_toml_is_refused_before_the_parser_recurses(nested, tmp_path, assert_user_error):
    with pytest.raises(ParameterError, match=f"nest deeper than {MAX_TOML_NESTING}"):
        parse_toml(nested.encode(), "scenario", "deep.toml")
    path = tmp_path / "deep.toml"
    path.write_text(nested)
    assert_user_error(_run("parameters", path), "deep.toml", "nest deeper than")


def test_a_number_too_long_for_python_is_refused(tmp_path, assert_user_error):
    with pytest.raises(ParameterError, match="4300 digits"):
        parse_toml(b"a = " + b"9" * 5000, "scenario", "long.toml")
    assert_user_error(_run("sweep", STEP, "--vary",
                           f"supply_pressure=grid(90 psi, 110 psi, {'9' * 5000})", "-o",
                           tmp_path / "s.csv"), "--vary supply_pressure", "whole number")


def test_brackets_inside_strings_and_comments_are_not_nesting():
    text = "".join(f'a{i} = "[[[[{{{{{{{{"\nb{i} = \'[[[[\'\nc{i} = """ [[[ \\" """\n# [[[[[[\n'
                   for i in range(20)) + "d = [[1], {e = 2}]\n"
    assert text.count("[") > MAX_TOML_NESTING  # the scan runs, and reads past the strings
    document = parse_toml(text.encode(), "f", "ok.toml")
    assert document["d"] == [[1], {"e": 2}] and document["a3"] == "[[[[{{{{"


def test_a_huge_value_is_echoed_cut_to_a_few_dozen_characters(tmp_path):
    path = tmp_path / "echo.toml"
    path.write_text(SCENARIO.read_text() + "\nsurprise = [" + ", ".join(["1"] * 200_000) + "]\n"
                    + "k" * 5000 + " = 1\n")
    result = _run("simulate", path)
    assert result.exit_code == 2
    assert len(result.stderr) < 600, len(result.stderr)  # not the 1 MB of it
    assert "surprise" in result.stderr or "kkkk" in result.stderr
    long = ParameterError("x", "a" * 10_000, "bad")
    assert len(str(long)) < ECHOED + 30


# ----- sizes refused before allocation -------------------------------------------------------


@pytest.mark.parametrize("vary, draws, size", [
    (["supply_pressure=uniform(90 psi, 110 psi)"], "1000000000000", "1,000,000,000,000 runs"),
    (["supply_pressure=uniform(90 psi, 110 psi)"], "100000000", "100,000,000 runs"),
    (["supply_pressure=uniform(90 psi, 110 psi)"], str(10**20), f"{10**20:,} runs"),
    (["supply_pressure=grid(90 psi, 110 psi, 1000000000)"], None, "1,000,000,000 runs"),
    (["supply_pressure=grid(90 psi, 110 psi, 100000)",
      "load.mass=grid(0.2 slug, 0.4 slug, 100000)"], None, "10,000,000,000 runs"),
])
def test_a_sweep_too_large_is_refused_before_any_value_is_made(vary, draws, size, tmp_path,
                                                               assert_user_error):
    args = ["sweep", STEP, *[word for v in vary for word in ("--vary", v)], "-o",
            tmp_path / "s.csv"]
    if draws is not None:
        args += ["-n", draws]
    assert_user_error(_run(*args), f"this sweep's {size}", "more than the limit of 1 GB",
                      "--max-memory")
    assert not list(tmp_path.iterdir())  # no table, no checkpoint


def test_the_sweep_size_is_its_packed_runs_and_figures_and_the_limit_raises_it():
    from phact.sweeps import sweep_plan

    vary = ["supply_pressure=uniform(90 psi, 110 psi)"]
    with pytest.raises(WorkLimitError, match=r"x 1\.\d+ kB"):  # docs/scale.md: about 1.5 kB
        sweep_plan(STEP, vary, 1_000_000)
    with work_limits(max_memory="4 GB"):
        plan, _ = sweep_plan(STEP, vary, 1_000_000)  # allowed: nothing is built yet
    assert len(plan) == 1_000_000


def test_an_impedance_map_too_large_is_refused_before_a_test_is_made(tmp_path,
                                                                    assert_user_error):
    assert_user_error(_run("impedance-map", "--stiffness",
                           "loggrid(30 lbf/ft, 6000 lbf/ft, 1000000)", "-o", tmp_path / "map"),
                      "this map's 5,000,000 tests", "--max-memory")
    assert_user_error(_run("impedance-map", "--stiffness",
                           "loggrid(30 lbf/ft, 6000 lbf/ft, 1000000000)"),
                      "(1000000000 points) would hold 8 GB")
    assert not (tmp_path / "map").exists()


# ----- outputs checked first -----------------------------------------------------------------


def test_outputs_are_checked_before_any_work_and_nothing_is_written(tmp_path,
                                                                   assert_user_error):
    folder = tmp_path / "a folder"
    folder.mkdir()
    missing = tmp_path / "missing" / "x.png"
    csv = tmp_path / "run.csv"
    assert_user_error(_run("simulate", SCENARIO, "-o", folder), "--out", "is a folder")
    assert_user_error(_run("simulate", SCENARIO, "-o", csv, "--plot", missing), "--plot",
                      "does not exist")
    assert not csv.exists()  # the CSV is not written when the plot cannot be
    assert_user_error(_run("fmu", SCENARIO, "-o", tmp_path / "no" / "x.fmu"), "--out")
    assert_user_error(_run("fmu", SCENARIO, "--python", "-o", folder), "--out")
    assert_user_error(_run("zwidth", "thesis1983_linear", "--force-gain", "2e-6 A/N",
                           "--plot", missing), "--plot")
    assert_user_error(_run("datasheet", "thesis1983", "--out", folder), "--out", "is a folder")
    taken = tmp_path / "taken.txt"
    taken.write_text("mine")
    assert_user_error(_run("impedance-map", "-o", taken), "--out", "is a file, not a folder")
    taken.unlink()
    assert_user_error(_run("sweep", STEP, "--vary", "supply_pressure=values(90 psi)", "-o",
                           folder / ".." / "a folder"), "--out")
    if Path("/proc/self").is_dir() and os.name == "posix":
        assert_user_error(_run("simulate", SCENARIO, "-o", "/proc/x.csv"), "--out",
                          "cannot be written there")
        for python in ([], ["--python"]):  # the native FMU and the Python-embedding one
            assert_user_error(_run("fmu", SCENARIO, *python, "-o", "/proc/x.fmu"), "--out",
                              "'/proc/x.fmu': cannot be written there")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a folder"]
    assert not list(folder.iterdir())


# ----- analysis inputs in phact's words ------------------------------------------------------


def test_a_force_gain_or_a_rate_past_what_the_analysis_means_is_refused(assert_user_error):
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # never numpy's raw warnings
        assert_user_error(_run("zwidth", "thesis1983_linear", "--force-gain", "1e30 A/N"),
                          "--force-gain = '1e30 A/N'", "inner force loop's fastest pole")
        assert_user_error(_run("zwidth", "thesis1983_linear", "--force-gain", "2e-6 A/N",
                               "--rate", "1e30 Hz"), "--rate = '1e30 Hz'", "at most")
        # Within what it means, the sampled map tends to the continuous one (the law at
        # 1 MHz is the continuous law but for its sample of delay).
        fine = _run("zwidth", "thesis1983_linear", "--force-gain", "2e-6 A/N", "--rate",
                    "1 MHz", "--json")
    assert fine.exit_code == 0, fine.output
    document = json.loads(fine.stdout)
    assert document["sampled"]["passive"] and document["continuous"]["passive"]


def test_design_place_warns_of_an_unstable_loop_and_refuses_poles_it_cannot_place(
        assert_user_error):
    unstable = _run("design", "place", "thesis1983_linear", "--poles=100,200,300,400")
    assert unstable.exit_code == 0, unstable.output
    assert "warning: the designed loop is unstable" in " ".join(unstable.stderr.split())
    stable = _run("design", "place", "thesis1983_linear", "--poles=-15,-25+25j,-25-25j,-300")
    assert stable.exit_code == 0 and "warning" not in stable.stderr
    assert_user_error(_run("design", "place", "thesis1983_linear",
                           "--poles=-1e10,-2e10,-3e10,-4e10"), "--poles", "cannot be placed")
    assert_user_error(_run("design", "lqr", "thesis1983_linear", "--q", "1e4,1,0,0", "--r",
                           "1e-320"), "--r", "Riccati")
    none = _run("design", "lqr", "thesis1983_linear", "--q", "0,0,0,0", "--r", "1")
    assert "not asymptotically stable" in " ".join(none.stderr.split())  # K = 0: the open loop


def test_identify_names_the_load_as_given(tmp_path, assert_user_error):
    assert_user_error(_run("identify", "thesis1983", EXAMPLES / "identify_open_loop.csv",
                           "--free", "viscous_damping", "--load", "payload:-5 lb", "-o",
                           tmp_path / "f.toml"), "--load = 'payload:-5 lb'")


def test_app_names_a_host_it_cannot_listen_on(assert_user_error):
    assert_user_error(_run("app", "--host", "999.1.1.1"), "--host = '999.1.1.1'",
                      "does not resolve")


# ----- Ctrl-C at any moment ------------------------------------------------------------------

_INTERRUPT_IMPORT = """
import sys
class Interrupt:
    def find_spec(self, name, path=None, target=None):
        if name == "phact.cli.common":
            raise KeyboardInterrupt
sys.meta_path.insert(0, Interrupt())
sys.argv = ["phact", "kinds"]
from phact.__main__ import main
main()
"""


def test_ctrl_c_while_phact_imports_exits_130_with_one_line():
    done = subprocess.run([sys.executable, "-c", _INTERRUPT_IMPORT], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 130, done.stderr
    assert done.stderr.strip().splitlines() == [
        "interrupted: phact was starting; nothing was done"]


@pytest.mark.slow
@pytest.mark.skipif(os.name != "posix", reason="SIGINT to a child is POSIX")
def test_a_real_ctrl_c_at_any_moment_is_one_line_and_130(tmp_path):
    """Sent as phact starts (during its imports, or just after): the outcome is the same."""
    for delay in (0.3, 1.5):
        child = subprocess.Popen([sys.executable, "-m", "phact", "simulate", str(SCENARIO), "-o",
                                  str(tmp_path / "run.csv")], stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True)
        try:
            child.communicate(timeout=delay)
        except subprocess.TimeoutExpired:
            child.send_signal(signal.SIGINT)
        _, err = child.communicate(timeout=120)
        if child.returncode == 0:
            continue  # it finished first (a fast machine): nothing to interrupt
        assert child.returncode == 130, err
        assert "Traceback" not in err
        assert [line for line in err.splitlines() if line.startswith("interrupted")], err
        assert not list(tmp_path.glob("*.partial"))


# ----- a sweep's checkpoint folder -----------------------------------------------------------


def test_a_stray_or_malformed_checkpoint_file_is_skipped_with_a_warning(tmp_path):
    from phact.sweeps.checkpoint import Checkpoint, CheckpointWarning

    folder = tmp_path / "s.csv.resume"
    kept = Checkpoint(folder, "key", 10, width=3)
    kept.start(resume=False)
    kept.save(0, np.ones((4, 3)))
    np.save(folder / "rows-abc.npy", np.ones(2))
    np.save(folder / "rows-000000000004.npy", np.ones(5))  # not rows of 3 figures
    with pytest.warns(CheckpointWarning) as told:
        done = Checkpoint(folder, "key", 10, width=3).start(resume=True)
    assert done.shape == (4, 3)  # the good beginning; the rest runs again
    said = " ".join(str(w.message) for w in told)
    assert "rows-abc.npy: not a chunk's name" in said
    assert "rows-000000000004.npy: not a chunk of this sweep's rows" in said


def test_a_checkpoint_folder_holding_a_users_files_is_never_deleted(tmp_path,
                                                                   assert_user_error):
    folder = tmp_path / "s.csv.resume"
    folder.mkdir()
    (folder / "thesis.tex").write_text("years of work")
    assert_user_error(_run("sweep", STEP, "--vary", "supply_pressure=values(90 psi, 100 psi)",
                           "-o", tmp_path / "s.csv"), "--out", "phact deletes nothing of yours",
                      "thesis.tex")
    assert (folder / "thesis.tex").read_text() == "years of work"
    assert not (tmp_path / "s.csv").exists()


@pytest.mark.slow
def test_a_name_that_is_mathtext_is_a_plain_title(tmp_path):
    """A scenario's name titles its figure as plain text: matplotlib's mathtext parser raised
    on it (after the CSV was written)."""
    scenario = tmp_path / "x$\\frac{$y.toml"
    scenario.write_text(SCENARIO.read_text())
    result = _run("simulate", scenario, "-o", tmp_path / "run.csv", "--plot", tmp_path / "p.png")
    assert result.exit_code == 0, result.output
    assert (tmp_path / "p.png").stat().st_size > 1000 and (tmp_path / "run.csv").is_file()


def test_a_file_name_holding_a_nul_is_refused_by_name(tmp_path, assert_user_error):
    scenario = tmp_path / "nul.toml"
    scenario.write_text(SCENARIO.read_text().replace('parameters = "thesis1983"',
                                                     'parameters = "a\\u0000b.toml"'))
    assert_user_error(_run("simulate", scenario, "-o", tmp_path / "run.csv"),
                      "holds a NUL character")
    assert not (tmp_path / "run.csv").exists()
