"""``phact sweep``: the table written, the summary printed, wrong input told as exit 2."""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from phact.cli import app
from phact.simulation import CHUNK

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def scenario(tmp_path_factory) -> Path:
    """Fig. 3-14's closed loop, 0.2 s."""
    path = tmp_path_factory.mktemp("sweep") / "step.toml"
    text = (ROOT / "examples" / "closed_loop_position_step.toml").read_text()
    path.write_text(text.replace('duration = "2 s"', 'duration = "0.2 s"'))
    return path


def _sweep(*args: str):
    return CliRunner().invoke(app, ["sweep", *args])


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_a_sweep_writes_its_table_and_summarizes_it(scenario, tmp_path, flat, suffix) -> None:
    out = tmp_path / f"runs{suffix}"
    result = _sweep(str(scenario), "--vary", "supply_pressure=uniform(90 psi, 110 psi)",
                    "--vary", "load.mass=normal(0.3 kg, 0.5 kg)", "-n", "10", "--seed", "3",
                    "--out", str(out))
    assert result.exit_code == 0, result.output
    frame = pd.read_csv(out) if suffix == ".csv" else pd.read_parquet(out)
    assert len(frame) == 10
    assert list(frame.columns[:2]) == ["supply_pressure_pa", "load_mass_kg"]
    text = flat(result.stdout)
    assert "phact sweep step.toml: 10 runs" in text
    assert "invalid: load.mass" in text and " ok " in text
    for figure in ("final_position_m", "peak_abs_position_m", "peak_sensor_force_n",
                   "settling_time_s"):
        assert figure in text
    assert "10 rows, 20 columns." in text
    assert text.endswith(f"Written: {out}")  # last: a folded path is made whole again
    assert "10/10" in flat(result.stderr)  # the progress bar: runs built


def test_the_same_seed_writes_the_same_table(scenario, tmp_path) -> None:
    tables = []
    for name in ("a.csv", "b.csv"):
        out = tmp_path / name
        assert _sweep(str(scenario), "--vary", "load.mass=uniform(2 kg, 4 kg)", "-n", "4",
                      "--seed", "9", "--out", str(out)).exit_code == 0
        tables.append(out.read_text())
    assert tables[0] == tables[1]


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--vary", "load.mas=uniform(1 kg, 2 kg)", "-n", "2"],
         ["--vary load.mas", "did you mean 'mass'?"]),
        (["--vary", "supply_pressure=uniform(90, 110 psi)", "-n", "2"],
         ["--vary supply_pressure", "argument 1 of uniform(...): has no unit"]),
        (["--vary", "supply_pressure=between(90 psi, 110 psi)", "-n", "2"],
         ["--vary supply_pressure", "is not a law of variation"]),
        (["--vary", "supply_pressure"], ["--vary", "must be NAME=SPEC"]),
        (["--vary", "load.mass=uniform(1 kg, 2 kg)"], ["-n", "number of random draws"]),
        (["--vary", "load.mass=values(1 kg)", "-n", "3"], ["-n = 3", "counts random draws"]),
        (["--vary", "load.mass=values(1 kg)", "--seed", "-1"], ["--seed", "whole number >= 0"]),
        (["--vary", "load.mass=values(1 kg)", "--chunk", "0"], ["--chunk", "whole number"]),
        (["--vary", "load.mass=values(1 kg)", "--cluster", "local:0"],
         ["--cluster", "local:N with N >= 1"]),
    ],
)
def test_wrong_options_are_named_with_their_fix(scenario, tmp_path, assert_user_error,
                                                args, words) -> None:
    result = _sweep(str(scenario), *args, "--out", str(tmp_path / "x.csv"))
    assert_user_error(result, *words)
    assert not (tmp_path / "x.csv").exists()


def test_a_wrong_destination_is_refused_before_running(scenario, tmp_path,
                                                       assert_user_error) -> None:
    result = _sweep(str(scenario), "--vary", "load.mass=values(1 kg)",
                    "--out", str(tmp_path / "x.xlsx"))
    assert_user_error(result, "--out", "must be a file ending in .csv or .parquet")


def test_a_wrong_scenario_file_is_the_scenarios_error(tmp_path, assert_user_error) -> None:
    path = tmp_path / "bad.toml"
    path.write_text('duration = "1 s"\n[actuator]\nparameters = "thesis1983"\n')
    result = _sweep(str(path), "--vary", "load.mass=values(1 kg)", "--out",
                    str(tmp_path / "x.csv"))
    assert_user_error(result, "the table [load] is missing", str(path))


@pytest.mark.parametrize(
    ("extra", "module", "args"),
    [("dask", "distributed", ["--cluster", "local:2", "--out", "x.csv"]),
     ("parquet", "pyarrow", ["--out", "x.parquet"])],
)
def test_a_missing_extra_names_the_install(scenario, tmp_path, monkeypatch, assert_user_error,
                                           extra, module, args) -> None:
    monkeypatch.setitem(sys.modules, module, None)
    monkeypatch.chdir(tmp_path)
    result = _sweep(str(scenario), "--vary", "load.mass=values(1 kg)", *args)
    assert_user_error(result, f'pip install "phact[{extra}]"')


def test_the_chunk_default_is_the_librarys(flat) -> None:
    result = CliRunner().invoke(app, ["sweep", "--help"])
    assert f"[default: {CHUNK}]" in flat(result.stdout)


def test_impedance_map_takes_a_cluster_too(assert_user_error) -> None:
    result = CliRunner().invoke(app, ["impedance-map", "--cluster", "somewhere"])
    assert_user_error(result, "--cluster", "local:N")
