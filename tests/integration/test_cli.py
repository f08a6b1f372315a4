"""The phact command line: parameters, kinds, simulate (good and bad files), a quick reproduce."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from phact.cli import app

runner = CliRunner()

CSV_COLUMNS = [
    "time_s", "position_m", "velocity_m_per_s", "pressure_left_pa", "pressure_right_pa",
    "spool_position_m", "current_a", "command_a", "piston_force_n", "sensor_force_n",
    "friction_force_n",
]

GOOD = """\
duration = "0.02 s"
[actuator]
parameters = "thesis1983"
[load]
kind = "immobilized"
[control]
kind = "open_loop"
current = "10 mA"
[initial]
pressure_left = "100 psi"
pressure_right = "100 psi"
"""






def test_parameters_thesis1983(flat):
    result = runner.invoke(app, ["parameters", "thesis1983"])
    assert result.exit_code == 0, result.output
    printed = flat(result.stdout)
    for text in ("piston_area", "Table 3-II, p. 54", "lbf", "Reference variables",
                 "omega_n*", "76.27 rad/s", "Dimensionless groups", "0.04554", "Payload"):
        assert text in printed


def test_parameters_unknown_set_is_a_user_error(assert_user_error):
    result = runner.invoke(app, ["parameters", "nosuch"])
    assert_user_error(result, "nosuch", "thesis1983")


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (GOOD.replace('current = "10 mA"', 'current = "10 psi"'), ("control.current",)),
        (GOOD.replace("[actuator]", "[actuator]\nsupply_presure = \"1 psi\""),
         ("actuator.supply_presure", "supply_pressure")),
        (GOOD.replace('[load]\nkind = "immobilized"\n', ""), ("[load]",)),
        ("duration = \n", ("scenario",)),
    ],
)
def test_simulate_bad_file_exits_2_naming_the_key(tmp_path, text, expected, assert_user_error):
    scenario = tmp_path / "bad.toml"
    scenario.write_text(text)
    result = runner.invoke(app, ["simulate", str(scenario), "--out", str(tmp_path / "x.csv")])
    assert_user_error(result, *expected)
    assert not (tmp_path / "x.csv").exists()


def test_simulate_missing_file_exits_2(tmp_path, assert_user_error):
    result = runner.invoke(app, ["simulate", str(tmp_path / "none.toml")])
    assert_user_error(result, "no such scenario file")


def test_simulate_good_scenario_writes_csv_and_plot(tmp_path, flat):
    scenario = tmp_path / "good.toml"
    scenario.write_text(GOOD)
    csv, png = tmp_path / "run.csv", tmp_path / "run.png"
    result = runner.invoke(app, ["simulate", str(scenario), "--out", str(csv), "--plot", str(png)])
    assert result.exit_code == 0, result.output
    frame = pd.read_csv(csv)
    assert list(frame.columns) == CSV_COLUMNS
    assert frame["time_s"].iloc[-1] == pytest.approx(0.02)
    assert png.read_bytes()[:4] == b"\x89PNG"
    printed = flat(result.stdout)
    for text in ("duration", "0.02 s", "step", "ms (RK4)", "sensor force", "lbf", "psia"):
        assert text in printed


def test_simulate_without_out_writes_into_the_working_directory(tmp_path, monkeypatch):
    # Beside the scenario would be the repository's examples/ (or the installed package).
    scenario = tmp_path / "scenarios" / "good.toml"
    scenario.parent.mkdir()
    scenario.write_text(GOOD)
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    result = runner.invoke(app, ["simulate", str(scenario)])
    assert result.exit_code == 0, result.output
    assert (work / "good.csv").is_file()
    assert not (scenario.parent / "good.csv").exists()


def test_a_run_ends_at_its_duration_when_the_record_interval_does_not_divide_it(tmp_path):
    # 0.021 s at the default step (about 0.1 ms for thesis1983, shortened to divide the
    # duration) and the default ~2000 samples: 10.5 us apart, not a whole number of steps,
    # so the last sample falls short of the end unless the last step is kept too.
    scenario = tmp_path / "odd.toml"
    scenario.write_text(GOOD.replace('"0.02 s"', '"0.021 s"'))
    csv = tmp_path / "odd.csv"
    result = runner.invoke(app, ["simulate", str(scenario), "--out", str(csv)])
    assert result.exit_code == 0, result.output
    time = pd.read_csv(csv)["time_s"]
    assert time.iloc[-1] == pytest.approx(0.021, rel=1e-12)
    assert time.is_monotonic_increasing and time.is_unique


def test_parameters_export_is_quiet_and_names_the_set_after_its_file(tmp_path):
    from phact.parameters import load_parameter_set

    path = tmp_path / "my_actuator.toml"
    result = runner.invoke(app, ["parameters", "thesis1983", "--export", str(path)])
    assert result.exit_code == 0, result.output
    # One line, what was written: the tables are `phact parameters FILE`'s.
    assert result.stdout.strip().splitlines()[0].startswith("Written:")
    assert len(result.stdout.strip().splitlines()) <= 2
    assert load_parameter_set(path).name == "my_actuator"
    assert 'name = "my_actuator"' in path.read_text()


def test_reproduce_tables_only(tmp_path, flat):
    out = tmp_path / "rep"
    result = runner.invoke(
        app, ["reproduce", "--out", str(out), "--only", "table3_2", "--only", "table3_4"],
        env={"COLUMNS": "200"},  # the one-row-per-metric table (two lines each below 120)
    )
    assert result.exit_code == 0, result.output
    printed = flat(result.stdout)
    assert "table3_4.delta_h" in printed and "diff %" in printed
    # The misprints of Table 3-IV by their errata items, and the statuses counted.
    assert "misprint 8" in printed and "misprint 9" in printed
    assert "Status of every number" in printed
    records = {r["name"]: r for r in json.loads((out / "metrics.json").read_text())}
    assert records["table3_4.delta_h"]["status"] == "misprint"
    assert records["table3_2.natural_frequency"]["status"] == "agrees"
    assert str(out / "index.html") in "".join(result.stdout.split())
    names = {r["name"] for r in json.loads((out / "metrics.json").read_text())}
    assert "table3_2.natural_frequency" in names


def test_reproduce_unknown_key_is_a_user_error(tmp_path, assert_user_error):
    result = runner.invoke(app, ["reproduce", "--out", str(tmp_path), "--only", "fig9_9"])
    assert_user_error(result, "fig9_9", "fig3_12")


def _status_counts(records) -> dict[tuple[str, str, str], int]:
    counts: dict[tuple[str, str, str], int] = {}
    for record in records:
        if record.get("kind", "metric") != "metric":
            continue  # an observation has a verdict, not a status (the scoreboard counts it)
        key = (record["parameter_set"], record["chapter"], record["status"])
        counts[key] = counts.get(key, 0) + 1
    return counts


def _documented_counts() -> dict[tuple[str, str, str], int]:
    """The count tables of docs/report.md's "The counts": the set named before each."""
    text = (Path(__file__).resolve().parents[2] / "docs" / "report.md").read_text()
    section = text.split("## The counts", 1)[1]
    counts, parameter_set, statuses = {}, "thesis1983", []
    for line in section.splitlines():
        if line.endswith(":") and not line.startswith("|"):
            parameter_set = line[:-1]
        elif line.startswith("| chapter"):
            statuses = [c.strip() for c in line.strip("|").split("|")][1:-1]
        elif line.startswith("| ") and statuses and not line.startswith("| all"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            if cells[0] and cells[0] != "all":
                for status, n in zip(statuses, cells[1:-1], strict=True):
                    if int(n):
                        counts[(parameter_set, cells[0], status)] = int(n)
    return counts


@pytest.mark.slow
def test_full_reproduce_end_to_end(tmp_path):
    result = runner.invoke(app, ["reproduce", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    for name in ("index.html", "metrics.json", "fig3_12.png", "fig3_13.png", "fig3_14.png"):
        assert (tmp_path / name).is_file()
    records = {r["name"]: r for r in json.loads((tmp_path / "metrics.json").read_text())}
    assert {name.split(".")[0] for name in records} >= {"table3_2", "fig3_14"}
    # Section 3.3.5.2: the immobilized ram's steady force is about 0.82 of A_p P*.
    steady = records["fig3_12.steady_force.s_x_+0.00"]
    assert steady["thesis"] == 0.82
    assert steady["ours"] == pytest.approx(0.82, abs=0.01)
    # Section 3.3.5.2: the response is faster the smaller the exhaust chamber.
    ratio = records["fig3_12.response_time_ratio.smallest_to_largest_exhaust_chamber"]
    assert ratio["ours"] < 1.0
    # Section 3.3.5.3: deceleration lengthens with damping.
    assert records["fig3_13.deceleration_lengthens_with_damping"]["ours"] == 1.0
    # Section 3.3.5.4: the model ends in a stiction limit cycle about the command (the
    # hardware does not): a sustained oscillation of about a millimetre or more, every case.
    for key in ("kx_1.3.damper", "kx_1.7.damper", "kx_1.3.no_damper", "kx_1.7.no_damper"):
        assert records[f"fig3_14.limit_cycle_amplitude.{key}"]["ours"] > 1e-3
        assert records[f"fig3_14.limit_cycle_period.{key}"]["ours"] is not None
    # Every record has a status, and the counts per set and chapter are docs/report.md's.
    assert _status_counts(records.values()) == _documented_counts()
    # Eq. 3.32: k_x = 1.3 and 1.7 are 28 and 37 mA/ft to the printed two figures.
    assert records["fig3_14.position_gain_ma_per_ft.kx_1.3.damper"]["ours"] == pytest.approx(
        28.0, abs=0.5
    )


def test_simulate_can_add_dimensionless_columns(tmp_path):
    scenario = tmp_path / "good.toml"
    scenario.write_text(GOOD)
    csv = tmp_path / "run.csv"
    result = runner.invoke(app, ["simulate", str(scenario), "--out", str(csv), "--dimensionless"])
    assert result.exit_code == 0, result.output
    frame = pd.read_csv(csv)
    assert list(frame.columns[: len(CSV_COLUMNS)]) == CSV_COLUMNS
    # Table 3-I: p_L = P_L/P*, with P* = 125 psia; the run starts at 100 psia.
    assert frame["p_L"].iloc[0] == pytest.approx(100.0 / 125.0, rel=1e-3)
    assert frame["i_s"].iloc[-1] == pytest.approx(1.0)


def test_parameters_export_writes_a_loadable_file(tmp_path):
    from phact.parameters import load_parameter_set

    path = tmp_path / "mine.toml"
    result = runner.invoke(app, ["parameters", "thesis1983", "--export", str(path)])
    assert result.exit_code == 0, result.output
    assert load_parameter_set(path).piston_area == pytest.approx(
        load_parameter_set("thesis1983").piston_area, rel=1e-8
    )


# ----- kinds ----------------------------------------------------------------------------------

SLOTS = ("load", "control", "signal")


def test_kinds_markdown_is_the_registry_table():
    import phact.system  # noqa: F401  (registers the built-in components)
    from phact.components import kinds_table
    from phact.components import public_kinds as kinds

    result = runner.invoke(app, ["kinds", "--markdown"])
    assert result.exit_code == 0, result.output
    assert result.stdout == kinds_table() + "\n"
    for slot in SLOTS:
        assert f"## [{slot}]" in result.stdout
        assert kinds(slot), slot
        for kind in kinds(slot):
            assert f'### `kind = "{kind}"`' in result.stdout


def test_kinds_table_lists_every_kind_with_its_keys(flat):
    import phact.system  # noqa: F401  (registers the built-in components)
    from phact.components import component_class
    from phact.components import public_kinds as kinds

    result = runner.invoke(app, ["kinds"], env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    printed = flat(result.stdout)
    for slot in SLOTS:
        assert f"[{slot}]" in printed
        for kind in kinds(slot):
            assert f"\n{kind} " in result.stdout
            for key in component_class(slot, kind).scenario_keys():
                assert key.name in printed
    # Units and defaults: a mass is written with its unit; the payload mass is required.
    assert 'mass such as "0.32 slug"' in printed and "required" in printed
