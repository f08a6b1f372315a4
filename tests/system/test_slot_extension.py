"""docs/architecture.md's "Add a slot", run as written: a package adds a slot, and it runs.

The section's titled blocks are written to a folder as the files they name: a package
``groundspring`` whose entry point (group ``phact.slots``) names the row of a slot ``tether``
hooked at the ram's force, its kind ``linear`` (F = -k (x - x0)), and a scenario that names
it. On ``PYTHONPATH`` in a process of its own (the ``.dist-info`` folder shows the entry point
to ``importlib.metadata`` as an installed distribution's would be), the scenario runs; the
tethered payload settles where the physics says, and a scenario that does not name the slot
gives what it gives without the package, bit for bit.
"""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

import phact
from phact.parameters import load_parameter_set

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "architecture.md"
SECTION = "### Add a slot: one row and one package"
EXAMPLE = ROOT / "examples" / "open_loop_pulse_payload.toml"
_FENCE = re.compile(r'^```(\w+)(?: title="([^"]+)")?\n(.*?)^```$', re.MULTILINE | re.DOTALL)

# Run where the package is importable: the tethered scenario's end, and the example's channels.
_SCRIPT = """
import json, sys
import numpy as np
import phact
from phact import slot_table
tethered = phact.load_scenario("tether.toml")
result = tethered.run()
untethered = phact.load_scenario(sys.argv[1]).run()
np.savez("untethered.npz", **untethered.channels)
print(json.dumps({
    "rows": [row.name for row in slot_table.SLOT_TABLE],
    "position": float(result.channels["position"][-1]),
    "velocity": float(result.channels["velocity"][-1]),
    "kernels": tethered.simulation.kernels.module_name,
}))
"""


def files() -> dict[str, str]:
    """The section's titled blocks, the package's and the scenario's files, by path."""
    text = DOC.read_text()
    start = text.index(SECTION)
    end = text.index("\n### ", start + len(SECTION))
    return {m[2]: m[3] for m in _FENCE.finditer(text[start:end]) if m[2] is not None}


def settled_position() -> float:
    """Where the tethered ram rests, m: k (x0 - x) balances the air springs' force. With no
    flow (the valve shut at null, no leakage) the chambers' law dP/dt = gamma P_av (-dV/dt) / V
    (eqs. 3.20-3.21) integrates to P = P0 - gamma P_av ln(V / V_c), so the piston's force is
    -gamma P_av A_p ln((V_c + A_p x) / (V_c - A_p x))."""
    params = load_parameter_set("thesis1983")
    stiffness, anchor = 20000.0, 0.01
    area, centre = params.piston_area, params.centre_chamber_volume
    spring = params.heat_capacity_ratio * params.average_pressure * area

    def unbalanced(x: float) -> float:
        return (stiffness * (anchor - x)
                - spring * math.log((centre + area * x) / (centre - area * x)))

    return brentq(unbalanced, 0.0, anchor, xtol=1e-15)


def written(folder: Path, **scenario: str) -> dict[str, str]:
    """The section's files written into ``folder``, the tether.toml's ``key = value`` lines
    replaced by ``scenario``'s; the environment that shows the package to a process."""
    for name, body in files().items():
        if name == "tether.toml":
            for key, value in scenario.items():
                body = re.sub(rf"^{key} = .*$", f"{key} = {value}", body, flags=re.MULTILINE)
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        (folder / name).write_text(body)
    path = os.pathsep.join(p for p in (str(folder), os.environ.get("PYTHONPATH")) if p)
    return {**os.environ, "PYTHONPATH": path, "COLUMNS": "200"}



def _distribution(folder: Path, name: str, entry: str, modules: dict[str, str]) -> None:
    """An installed distribution ``name`` 0.1 in ``folder`` as importlib.metadata reads one:
    its dist-info with the ``phact.slots`` entry point ``entry`` and its modules' files."""
    info = folder / f"{name}-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(f"[phact.slots]\n{entry}\n")
    for module, source in modules.items():
        (folder / f"{module}.py").write_text(source)


def _phact(folder: Path, *arguments: str) -> subprocess.CompletedProcess:
    """``python -m phact ARGUMENTS`` with ``folder`` first on PYTHONPATH, 200 columns wide."""
    path = os.pathsep.join(p for p in (str(folder), os.environ.get("PYTHONPATH")) if p)
    return subprocess.run([sys.executable, "-m", "phact", *arguments], cwd=folder,
                          env={**os.environ, "PYTHONPATH": path, "COLUMNS": "200"},
                          capture_output=True, text=True, timeout=120)

def test_the_section_has_the_package_and_the_scenario() -> None:
    assert {"groundspring/__init__.py", "groundspring/row.py", "groundspring/tether.py",
            "groundspring-1.0.dist-info/entry_points.txt", "tether.toml"} <= set(files())
    assert "[tether]" in files()["tether.toml"]


@pytest.mark.slow
def test_a_slot_from_a_package_of_its_own_runs_from_a_scenario(tmp_path: Path) -> None:
    for name, body in files().items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(body)
    path = os.pathsep.join(p for p in (str(tmp_path), os.environ.get("PYTHONPATH")) if p)
    # The session's kernel cache: the components' kernels are loaded from it, and only the
    # system with the new slot is compiled.
    ran = subprocess.run([sys.executable, "-c", _SCRIPT, str(EXAMPLE)], cwd=tmp_path,
                         env={**os.environ, "PYTHONPATH": path}, capture_output=True,
                         text=True, timeout=1200)
    assert ran.returncode == 0, ran.stderr
    said = json.loads(ran.stdout.strip().splitlines()[-1])
    assert said["rows"][-1] == "tether"
    # A payload of 1.73 kg in all on 27.6 kN/m (tether and air springs), damped by the seals'
    # 84 N s/m: 0.5 s is 12 of its time constants, so what is left of the 1 cm start is 1e-7 m.
    assert said["position"] == pytest.approx(settled_position(), abs=1e-6)
    assert abs(said["velocity"]) < 1e-4
    # Without the slot in the scenario: the same channels as without the package, bit for bit.
    here = phact.load_scenario(EXAMPLE).run().channels
    there = np.load(tmp_path / "untethered.npz")
    assert set(there.files) == set(here)
    for name, values in here.items():
        np.testing.assert_array_equal(there[name], values, err_msg=name)


def test_a_broken_slot_distribution_is_named_without_a_traceback(tmp_path: Path) -> None:
    """An installed distribution whose phact.slots entry point fails to import: every command
    that reads the slot table says which distribution and why, exit status 2."""
    _distribution(tmp_path, "brokenslot", "tether = brokenslot:ROW",
                  {"brokenslot": 'raise RuntimeError("no such tether")\n'})
    for command in (["kinds"], ["parameters", "thesis1983"]):
        ran = _phact(tmp_path, *command)
        assert ran.returncode == 2, (command, ran.stderr)
        assert "Traceback" not in ran.stderr + ran.stdout
        assert ("error: entry point 'tether' (phact.slots) of brokenslot 0.1 = 'brokenslot:ROW': "
                "fails to import: RuntimeError: no such tether") in ran.stderr


def test_a_slot_whose_package_is_missing_is_named_without_a_traceback(tmp_path: Path) -> None:
    """A valid row whose package cannot be imported: the slot and the package are named."""
    _distribution(tmp_path, "halfslot", "tether = halfslot:ROW", {"halfslot": (
        "from phact.slot_table import SlotRow\n"
        'ROW = SlotRow("tether", "halfslot_missing.tether", states=False, hook="ram_force")\n')})
    ran = _phact(tmp_path, "simulate", str(EXAMPLE))
    assert ran.returncode == 2, ran.stderr
    assert "Traceback" not in ran.stderr + ran.stdout
    assert ("error: slot 'tether' (phact.slots) = 'halfslot_missing.tether': its package fails "
            "to import: ModuleNotFoundError: No module named 'halfslot_missing'") in ran.stderr


def test_a_negative_tether_stiffness_is_named_without_a_traceback(tmp_path: Path) -> None:
    """The section's kind checks its fields: a negative k (no rate for the default step's
    sqrt(k / m)) is the scenario's error naming tether.stiffness, exit status 2."""
    env = written(tmp_path, stiffness='"-20000 N/m"')
    ran = subprocess.run([sys.executable, "-m", "phact", "simulate", "tether.toml"],
                         cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert ran.returncode == 2, ran.stderr
    assert "Traceback" not in ran.stderr + ran.stdout
    assert "tether.stiffness = '-20000 N/m': must be a stiffness >= 0" in ran.stderr


_PREDICTION = """
from phact.analysis.linear.simulation_stability import predicted_instability
from phact.control import ImpedanceController
from phact.loads import RigidPayload
from phact.parameters import load_parameter_set
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.units import convert
from groundspring.tether import LinearTether
thesis = load_parameter_set("thesis1983")
stiff = ImpedanceController(Step(0.01, start=0.02), stiffness=convert(2050.0, "lbf/ft", "N/m"),
                            damping=0.0, force_gain=convert(1.0, "mA/lbf", "A/N"))
bare = Simulation(thesis, RigidPayload(mass=4.5), stiff, InitialState.at_null(thesis))
tethered = Simulation(thesis, RigidPayload(mass=4.5), stiff, InitialState.at_null(thesis),
                      {"tether": LinearTether(stiffness=2e5)})
print(predicted_instability(bare) is not None, predicted_instability(tethered))
"""


def test_the_linear_prediction_says_nothing_of_a_filled_extension(tmp_path: Path) -> None:
    """phact simulate's warning linearizes the actuator and its payload: with a tether on
    the ram it would warn of (or clear) a loop that is not the one run, so it says nothing."""
    ran = subprocess.run([sys.executable, "-c", _PREDICTION], cwd=tmp_path,
                         env=written(tmp_path), capture_output=True, text=True, timeout=300)
    assert ran.returncode == 0, ran.stderr
    assert ran.stdout.split() == ["True", "None"]


def test_the_linear_commands_refuse_a_filled_extension(tmp_path: Path) -> None:
    """phact linearize of a scenario with a tether would give the actuator's linear model
    without the tether's stiffness, unsaid: it refuses the scenario, naming the table."""
    env = written(tmp_path)
    ran = subprocess.run([sys.executable, "-m", "phact", "linearize", "tether.toml"],
                         cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert ran.returncode == 2, ran.stdout + ran.stderr
    assert "Traceback" not in ran.stderr + ran.stdout
    assert "the scenario fills [tether], an installed package's slot" in ran.stderr


_FMU = """
import tomllib
from pathlib import Path
import numpy as np
import phact
from phact.errors import ScenarioError
from phact.fmu import CoSimulation
from phact.fmu.native_model import native_model
document = tomllib.loads(Path("tether.toml").read_text())
try:
    CoSimulation(document, Path.cwd())
    print("carried")
except ScenarioError as exc:
    print(exc.field)
scenario = phact.load_scenario("tether.toml")
model = native_model(scenario)
states = [v.name for v in model.variables if v.kind == "state"]
print(np.array_equal(model.parameters, scenario.simulation.parameter_vector()),
      len(states) == scenario.simulation.n_states)
"""


@pytest.mark.slow
def test_the_fmus_carry_an_extension_or_refuse_it(tmp_path: Path) -> None:
    """The Python FMU imports only phact, so it refuses a scenario with a [tether] table; the
    native FMU's arrays are the simulation's own, the tether's block and kind code in them
    (they were built without it: the tether left out, unsaid)."""
    ran = subprocess.run([sys.executable, "-c", _FMU], cwd=tmp_path, env=written(tmp_path),
                         capture_output=True, text=True, timeout=1200)
    assert ran.returncode == 0, ran.stderr
    assert ran.stdout.split() == ["tether", "True", "True"]



_STATEFUL_KIND = """
from dataclasses import dataclass
from numba import njit
from phact.components import Component, Key, Slot
from phact.slot_hooks import hook_roles, no_ram_force
from phact.slot_table import slot_order
from phact.units import STIFFNESS

CREEP = Slot("creep", "A creep.", hook_roles("ram_force"), order=slot_order("creep"))


@njit(error_model="numpy", cache=True)
def pull(t, x, v, states, parameters):
    return -parameters[0] * (x - states[0])


@njit(error_model="numpy", cache=True)
def rates(t, x, v, states, parameters):
    return (x - states[0],)


class Creep(Component):
    SLOT = CREEP
    force = no_ram_force
    derivatives = None

    def fastest_rate(self, moving_mass):
        return None


@dataclass(frozen=True)
class Maxwell(Creep):
    stiffness: float
    KIND = "maxwell"
    KEYS = (Key("stiffness", STIFFNESS, "k"),)
    N_STATES = 1
    STATE_NAMES = ("creep_offset",)
    force = pull
    derivatives = rates

    def fastest_rate(self, moving_mass):
        return 1.0
"""


def test_a_kind_with_states_in_a_slot_that_keeps_none_is_refused(tmp_path: Path) -> None:
    """A row with states=False has no offset for its kinds' states in the layout: a kind with
    N_STATES = 1 there read the ram's position as its state and wrote its rate into dx/dt.
    Registering it is refused, naming N_STATES and the row."""
    _distribution(tmp_path, "creepslot", "creep = creeprow:ROW", {
        "creeprow": ("from phact.slot_table import SlotRow\n"
                     'ROW = SlotRow("creep", "creepslot", states=False, hook="ram_force")\n'),
        "creepslot": _STATEFUL_KIND})
    ran = _phact(tmp_path, "kinds")
    assert ran.returncode == 2, ran.stdout + ran.stderr
    assert "Traceback" not in ran.stderr + ran.stdout
    assert "Maxwell.N_STATES = 1: must be 0: the slot 'creep' keeps no states" in ran.stderr


_SWEEP = """
import tomllib
from pathlib import Path
from phact.scenario import parse_scenario
from phact.sweeps.build import RunBuilder, same_runs
from phact.sweeps.targets import resolve_target
document = tomllib.loads(Path("tether.toml").read_text())
builder = RunBuilder(document, None, [resolve_target("load.mass", document)],
                     parse_scenario(document))
print(same_runs(builder.replaced([2.0]), builder.parsed([2.0])))
"""


def test_a_sweeps_replaced_run_keeps_the_extension(tmp_path: Path) -> None:
    """A sweep builds each run by replacing the base run's fields; it built them without the
    tether (a sweep then found its first run unlike the parsed one, and parsed every run)."""
    ran = subprocess.run([sys.executable, "-c", _SWEEP], cwd=tmp_path, env=written(tmp_path),
                         capture_output=True, text=True, timeout=300)
    assert ran.returncode == 0, ran.stderr
    assert ran.stdout.split() == ["True"]


_POLES = """
import dataclasses
import numpy as np
import phact
from phact.analysis.testbench.small_signal import rest_poles
tethered = phact.load_scenario("tether.toml").simulation
bare = dataclasses.replace(tethered, extensions={})
stiffer = rest_poles(tethered)
print(stiffer.size, np.max(np.abs(stiffer.imag)) > np.max(np.abs(rest_poles(bare).imag)))
"""


@pytest.mark.slow
def test_the_numerical_linearization_sees_the_extension(tmp_path: Path) -> None:
    """rest_poles linearizes the compiled system with the friction taken out: it rebuilt the
    simulation without its tether (the poles of the untethered ram); the tether's 20 kN/m
    stiffens the ram's mode."""
    ran = subprocess.run([sys.executable, "-c", _POLES], cwd=tmp_path, env=written(tmp_path),
                         capture_output=True, text=True, timeout=1200)
    assert ran.returncode == 0, ran.stderr
    assert ran.stdout.split() == ["5", "True"]


def test_identify_refuses_a_scenario_with_an_extension(tmp_path: Path) -> None:
    """phact identify --scenario fits with the scenario's load, controller and initial state:
    its tether was left out of every run unsaid; the scenario is refused, naming the table."""
    env = written(tmp_path)
    (tmp_path / "record.csv").write_text("time,command,position\n0,0,0\n0.1,0,0\n")
    ran = subprocess.run(
        [sys.executable, "-m", "phact", "identify", "thesis1983", "record.csv", "--free",
         "supply_pressure", "--out", "fitted.toml", "--scenario", "tether.toml"],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert ran.returncode == 2, ran.stdout + ran.stderr
    assert "Traceback" not in ran.stderr + ran.stdout
    assert "fills [tether], an installed package's slot" in ran.stderr
