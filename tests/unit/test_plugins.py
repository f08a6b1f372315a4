"""Components from outside phact: refused at registration when their declarations disagree
with their slot, and plugins that cannot be loaded told by the scenario key that names them.

Nothing here registers a kind in this process (a refused class is never registered), so the
compiled system the other tests share is left as it is; what loads and runs a plugin is in
tests/system/test_walkthrough.py, in processes of its own.
"""

from __future__ import annotations

import textwrap
from dataclasses import dataclass
from pathlib import Path

import pytest
from numba import njit
from typer.testing import CliRunner

import phact.system
from phact.cli import app
from phact.component_checks import check_declarations, number_fields
from phact.components import (
    Component,
    Key,
    check_registry,
    kinds,
    origin,
    registered,
    registry_signature,
)
from phact.control.base import Controller
from phact.errors import ComponentError, PhactError, ScenarioError
from phact.loads.base import Load
from phact.scenario import load_scenario, parse_scenario
from phact.units import FORCE

SCENARIO = {
    "duration": "0.01 s", "actuator": {"parameters": "thesis1983"},
    "load": {"kind": "immobilized"}, "control": {"kind": "open_loop", "current": "0 mA"},
}


@njit(error_model="numpy", cache=True)
def two_argument_force(t, parameters):
    return parameters[0]


@njit(error_model="numpy", cache=True)
def swapped_force(t, x, v, parameters, states):
    return parameters[0]


@njit(error_model="numpy", cache=True)
def second_parameter_force(t, x, v, states, parameters):
    return parameters[1]


@njit(error_model="numpy", cache=True)
def unpacking_force(t, x, v, states, parameters):
    push, stiffness = parameters
    return push + stiffness * x


@njit(error_model="numpy", cache=True)
def unused_arguments_force(_t, _x, _v, _states, parameters):
    (push,) = parameters
    return push


@njit(error_model="numpy", cache=True)
def spring_rates(t, x, v, states, parameters):
    return (states[1], -parameters[0] * states[0])


def plain_force(t, x, v, states, parameters):
    return parameters[0]


def _refused(**body: object) -> ComponentError:
    """The error registering a load with ``body`` as its class body raises."""
    namespace = {"__annotations__": {"push": "float"}, "push": 0.0, "KIND": "refused_push",
                 **body}
    with pytest.raises(ComponentError) as error:
        type("RefusedPush", (Load,), namespace)
    assert "refused_push" not in kinds("load")  # refused means not registered
    return error.value


def test_a_kernel_with_the_wrong_arguments_is_refused_naming_it_and_the_call() -> None:
    error = _refused(force=two_argument_force)
    assert error.field == "RefusedPush.force"
    assert error.value == "two_argument_force(t, parameters)"
    assert "takes 2 arguments where 5 are passed" in str(error)
    assert "force(t, x, v, states, parameters)" in str(error)


def test_arguments_in_the_wrong_order_are_refused_by_name() -> None:
    error = _refused(force=swapped_force)
    assert "its argument 4 is 'parameters' where 'states' is passed" in str(error)


def test_a_plain_python_function_is_refused_as_no_compiled_kernel() -> None:
    error = _refused(force=plain_force)
    assert "is not a compiled kernel" in str(error) and "@njit" in str(error)


def test_a_kernel_reading_past_its_parameters_is_refused() -> None:
    # PACKED defaults to the one number field, push: parameters[1] does not exist.
    error = _refused(force=second_parameter_force)
    assert "reads parameters[1], but the tuple holds 1 (PACKED = ('push',))" in str(error)
    error = _refused(force=unpacking_force)
    assert "unpacks parameters into 2 names, but the tuple holds 1" in str(error)


def test_packed_must_name_fields() -> None:
    error = _refused(force=unused_arguments_force, PACKED=("pushh",))
    assert error.field == "RefusedPush.PACKED"
    assert "names 'pushh', which is no field of RefusedPush (its fields: push)" in str(error)


def test_a_key_must_fill_a_field() -> None:
    error = _refused(force=unused_arguments_force, KEYS=(Key("shove", FORCE, "the push"),))
    assert error.field == "RefusedPush.KEYS" and "fills no field" in str(error)


def test_states_of_its_own_need_a_rate_bound() -> None:
    """Without fastest_rate the default step would ignore the states' time scale."""
    error = _refused(N_STATES=2, STATE_NAMES=("spring_x", "spring_v"), derivatives=spring_rates)
    assert error.field == "RefusedPush.fastest_rate"
    assert "fastest_rate(self, moving_mass)" in str(error)
    error = _refused(N_STATES=2, STATE_NAMES=("spring_x", "spring_v"), derivatives=spring_rates,
                     fastest_rate=lambda self: 1e3)
    assert "must take the arguments its slot passes: fastest_rate(self, moving_mass)" in str(error)


def test_states_need_their_rates_kernel_and_names() -> None:
    error = _refused(N_STATES=1, STATE_NAMES=("spring_x",))
    assert error.field == "RefusedPush.derivatives" and "is missing" in str(error)
    error = _refused(N_STATES=2, STATE_NAMES=("spring_x",))
    assert error.field == "RefusedPush.STATE_NAMES"


def test_unused_arguments_may_be_named_with_an_underscore() -> None:
    class Unregistered(Load):  # no KIND: checked here, never registered
        push: float = 0.0
        force = unused_arguments_force

    Unregistered.PACKED = number_fields(Unregistered)
    check_declarations(Unregistered)


def test_packed_defaults_to_the_number_fields() -> None:
    @dataclass(frozen=True)
    class Unregistered(Controller):
        push: float = 0.0
        gain: int = 2
        closed: bool = True
        label: str = ""

    # A controller's signal (a component) and a string are no numbers to pack.
    assert number_fields(Unregistered) == ("push", "gain", "closed")


def test_every_built_in_kind_passes_the_checks_plugins_get() -> None:
    """phact's own kinds skip the bytecode check at import (their tests run it: here)."""
    for _, cls in registered():
        designed = cls.from_scenario.__func__ is not Component.from_scenario.__func__
        check_declarations(cls, designed, read_bytecode=True)
        assert origin(cls) == "phact"


def _scenario_with(plugins: object, tmp_path: Path) -> ScenarioError:
    with pytest.raises(ScenarioError) as error:
        parse_scenario({**SCENARIO, "plugins": plugins}, base_dir=tmp_path)
    assert error.value.field == "plugins"
    return error.value


def test_a_plugin_path_that_does_not_exist_or_is_a_folder_is_told_by_its_key(
    tmp_path: Path
) -> None:
    error = _scenario_with(["lib/missing.py"], tmp_path)
    assert f"no such file: {tmp_path / 'lib' / 'missing.py'}" in str(error)
    assert "relative path is taken from the scenario file's folder" in str(error)
    (tmp_path / "lib").mkdir()
    assert "is a folder" in str(_scenario_with(["lib/"], tmp_path))
    (tmp_path / "notes.txt").write_text("")
    assert "not a Python file ending in .py" in str(_scenario_with(["./notes.txt"], tmp_path))


def test_plugins_must_be_a_list_of_names(tmp_path: Path) -> None:
    assert "is a string; give a list" in str(_scenario_with("push.py", tmp_path))
    assert "holds a number" in str(_scenario_with(["push.py", 3], tmp_path))
    assert "neither a module name" in str(_scenario_with(["os; rm -rf"], tmp_path))


def test_a_plugin_that_fails_to_import_is_told_with_its_line(tmp_path: Path) -> None:
    (tmp_path / "broken.py").write_text("import math\n\nvalue = math.sqrt(-1)\n")
    error = _scenario_with(["broken.py"], tmp_path)
    assert "fails to import: ValueError: math domain error" in str(error)
    assert f"at line 3 of {tmp_path / 'broken.py'}" in str(error)
    (tmp_path / "syntax.py").write_text("def push(:\n")
    assert "SyntaxError" in str(_scenario_with(["syntax.py"], tmp_path))
    error = _scenario_with(["no_such_module_of_phact"], tmp_path)
    assert "no module 'no_such_module_of_phact' on the Python path" in str(error)


WRONG = '''
from dataclasses import dataclass

from numba import njit

from phact.loads.base import Load


@njit(error_model="numpy", cache=True)
def push_force(t, parameters):
    return parameters[0]


@dataclass(frozen=True)
class WrongPush(Load):
    push: float = 0.0

    KIND = "wrong_push"
    force = push_force
'''


def test_simulate_refuses_a_wrong_kernel_before_compiling_anything(
    tmp_path: Path, assert_user_error
) -> None:
    (tmp_path / "plugins").mkdir()
    (tmp_path / "plugins" / "wrong.py").write_text(textwrap.dedent(WRONG))
    scenario = tmp_path / "wrong.toml"
    scenario.write_text('plugins = ["plugins/wrong.py"]\nduration = "0.01 s"\n'
                        '[actuator]\nparameters = "thesis1983"\n[load]\nkind = "wrong_push"\n'
                        '[control]\nkind = "open_loop"\ncurrent = "0 mA"\n')
    compiled = []
    phact.kernel_cache.on_compile(compiled.append)
    result = CliRunner().invoke(app, ["simulate", str(scenario), "--out",
                                      str(tmp_path / "run.csv")])
    assert_user_error(result, "plugins = 'plugins/wrong.py': refused: WrongPush.force = "
                      "'push_force(t, parameters)': takes 2 arguments where 5 are passed; "
                      "the load slot calls its 'force' kernel as "
                      "force(t, x, v, states, parameters)", str(scenario))
    assert compiled == []
    assert "wrong_push" not in kinds("load")
    with pytest.raises(ScenarioError):
        load_scenario(scenario)


def test_runs_packed_under_another_registry_are_refused() -> None:
    """A cluster's worker without a scenario's plugin would read its kind codes as other
    kinds: a silently wrong answer, so it refuses, naming the kind it lacks."""
    here = registry_signature()
    check_registry(here)
    elsewhere = tuple((slot, (*names, "constant_push") if slot == "load" else names)
                      for slot, names in here)
    with pytest.raises(PhactError) as error:
        check_registry(elsewhere)
    assert "missing here: load.kind = 'constant_push'" in str(error.value)
    assert "phact.components entry point" in str(error.value)
