"""What the commands that answer at once import: ``phact --help`` none of the heavy libraries,
``phact parameters NAME`` only the units and the parts (whose kernels are numba's), never the
simulation, the report or the analyses' libraries.

Importing numba, SciPy, pandas, matplotlib, python-control, Dask and the compiled system is
what made every command spend seconds before printing; each is imported where a command uses
it. The check runs each command in a fresh interpreter and reads its ``sys.modules`` as it
exits.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

HEAVY = ("numba", "scipy", "scipy.optimize", "scipy.linalg", "scipy.integrate", "scipy.signal",
         "pandas", "matplotlib", "control", "dask", "pint", "phact.system", "phact.simulation",
         "phact.report", "phact.parameters")

_RUN = (
    "import atexit, json, sys\n"
    f"atexit.register(lambda: print(json.dumps(sorted(m for m in {HEAVY!r} "
    "if m in sys.modules)), file=sys.stderr))\n"
    "sys.argv = ['phact', *sys.argv[1:]]\n"
    "from phact.cli import app\n"
    "app()\n"
)


def _imported(*arguments: str) -> set[str]:
    done = subprocess.run([sys.executable, "-c", _RUN, *arguments], capture_output=True,
                          text=True, timeout=300, env={**os.environ, "COLUMNS": "100"})
    assert done.returncode == 0, done.stderr
    assert done.stdout  # it printed what it was asked for
    return set(json.loads(done.stderr.strip().splitlines()[-1]))


def test_help_imports_none_of_the_heavy_libraries() -> None:
    assert _imported("--help") == set()


@pytest.mark.parametrize("command", [["parameters", "thesis1983"], ["parameters", "--help"]])
def test_parameters_imports_the_parameter_stack_and_nothing_of_a_simulation(command) -> None:
    imported = _imported(*command)
    # numba, which the parts' kernels are compiled with, imports SciPy's top package alone.
    assert not imported & {"scipy.optimize", "scipy.linalg", "scipy.integrate", "scipy.signal",
                           "pandas", "matplotlib", "control", "phact.system",
                           "phact.simulation", "phact.report"}
    if command[-1] != "--help":
        assert {"phact.parameters", "pint"} <= imported  # it did load the set


def test_the_default_set_written_out_in_the_commands_is_the_parameters_one() -> None:
    from phact.cli import impedance, parameters
    from phact.parameters import THESIS_SET

    assert parameters.THESIS_SET == impedance.THESIS_SET == THESIS_SET
