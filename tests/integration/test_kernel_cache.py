"""Generated kernel modules: one compiled system, named by what it compiles, safe to share."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import phact
from phact import _system_kernels
from phact.components import kinds
from phact.kernel_cache import generate_module
from phact.system import compiled_system, kernel_dependencies

SOURCE = Path(phact.__file__).resolve().parent


def test_every_composition_runs_in_the_one_compiled_system(thesis) -> None:
    from phact.scenario import load_scenario

    examples = sorted((SOURCE.parents[1] / "examples").glob("*.toml"))
    compositions = {
        (type(s.load), type(s.controller), type(s.controller.signal))
        for s in (load_scenario(path).simulation for path in examples)
    }
    assert len(compositions) >= 5
    # The system's dispatchers hold every registered kind: nothing is compiled per composition.
    module = sys.modules[compiled_system().module_name]
    for slot, role in (("load", "force"), ("control", "current"), ("signal", "value")):
        assert len(kinds(slot)) >= 3
        assert callable(getattr(module, f"{slot}_{role}"))
    assert module.load_force is not _system_kernels.load_force


def test_the_system_depends_on_the_kernel_sources_only() -> None:
    files = {path.relative_to(SOURCE).as_posix() for path in kernel_dependencies()}
    for needed in (
        "_system_kernels.py", "model/actuator.py", "elements/orifice.py", "elements/friction.py",
        "loads/mass.py", "loads/free_mass.py", "control/impedance.py", "signals/sine.py",
    ):
        assert needed in files, needed
    # An edit to the report, the CLI, an analysis or an experiment recompiles nothing.
    for path in files:
        assert not path.startswith(("report/", "cli", "analysis/", "experiments/")), path
    assert "scenario/__init__.py" not in files and "reproduce.py" not in files


def test_a_changed_dependency_gives_a_new_module_and_an_unchanged_one_the_same(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("PHACT_CACHE_DIR", str(tmp_path / "cache"))
    from phact import kernel_cache

    kernel_cache.cache_dir.cache_clear()
    try:
        dependency = tmp_path / "kernel.py"
        dependency.write_text("def f(x):\n    return x\n")
        source = "VALUE = 1\n"
        first = generate_module("probe", source, [dependency])
        assert generate_module("probe", source, [dependency]) is first
        assert Path(first.__file__).parent == tmp_path / "cache"
        dependency.write_text("def f(x):\n    return 2 * x\n")
        second = generate_module("probe", source, [dependency])
        assert second.__name__ != first.__name__
        assert second.VALUE == 1
        # The same source text under a changed one is yet another module.
        assert generate_module("probe", "VALUE = 2\n", [dependency]).VALUE == 2
    finally:
        kernel_cache.cache_dir.cache_clear()


_RUN = textwrap.dedent(
    """
    from phact.scenario import load_scenario
    scenario = load_scenario({path!r})
    result = scenario.simulation.run(0.02)
    print(repr(float(result["position"][-1])), repr(float(result["sensor_force"][-1])))
    """
)


@pytest.mark.slow
def test_two_processes_on_an_empty_cache_both_succeed_and_agree(tmp_path: Path) -> None:
    example = SOURCE.parents[1] / "examples" / "closed_loop_position_step.toml"
    env = {**os.environ, "PHACT_CACHE_DIR": str(tmp_path / "cache")}
    code = _RUN.format(path=str(example))
    first, second = (
        subprocess.Popen(
            [sys.executable, "-c", code], env=env, stdout=subprocess.PIPE,
            stderr=subprocess.PIPE, text=True,
        )
        for _ in range(2)
    )
    outputs = [process.communicate(timeout=600) for process in (first, second)]
    assert first.returncode == 0, outputs[0][1]
    assert second.returncode == 0, outputs[1][1]
    assert outputs[0][0] == outputs[1][0]
    # A third process loads what they wrote, and agrees too.
    third = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=600,
    )
    assert third.returncode == 0, third.stderr
    assert third.stdout == outputs[0][0]


# ----- the cache trusts nothing it did not check (issue 19) -----------------------------------


def test_a_planted_pyc_beside_a_generated_module_never_runs(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The generated source is compared with its file and compiled in memory: a .pyc planted
    in its __pycache__ with the file's own fixed time and size would pass Python's staleness
    check, but is never read."""
    import importlib.util
    import marshal

    from phact import kernel_cache

    monkeypatch.setenv("PHACT_CACHE_DIR", str(tmp_path / "cache"))
    kernel_cache.cache_dir.cache_clear()
    try:
        source = "VALUE = 'checked'\n"
        module = generate_module("planted", source, [])
        path = Path(module.__file__)
        del sys.modules[module.__name__]
        # What Python's import would load instead: a valid pyc of other code, stamped with
        # the source's own modification time and size.
        stat = path.stat()
        planted = compile("VALUE = 'planted'\nRAN = True\n", str(path), "exec")
        header = importlib.util.MAGIC_NUMBER + (0).to_bytes(4, "little") + int(
            stat.st_mtime).to_bytes(4, "little") + (stat.st_size & 0xFFFFFFFF).to_bytes(4, "little")
        pyc = Path(importlib.util.cache_from_source(str(path)))
        pyc.parent.mkdir(exist_ok=True)
        pyc.write_bytes(header + marshal.dumps(planted))
        again = generate_module("planted", source, [])
        assert again.VALUE == "checked" and not hasattr(again, "RAN")
    finally:
        kernel_cache.cache_dir.cache_clear()


@pytest.mark.skipif(os.name != "posix", reason="POSIX permissions")
def test_a_cache_folder_others_can_write_is_refused_said_once(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """numba's index and data files are pickles no check can read safely: a cache folder
    another user can write is not used (a private temporary one is), and it is said."""
    from phact import kernel_cache

    shared = tmp_path / "shared"
    shared.mkdir()
    shared.chmod(0o777)
    assert "other users may write" in kernel_cache.private_problem(shared)
    private = tmp_path / "private"
    private.mkdir(mode=0o700)
    assert kernel_cache.private_problem(private) is None
    (private / "__pycache__").mkdir()
    (private / "__pycache__").chmod(0o775)  # numba's files are there
    assert "__pycache__" in kernel_cache.private_problem(private)
    monkeypatch.setenv("PHACT_CACHE_DIR", str(shared))
    monkeypatch.setattr(kernel_cache, "_TOLD", set())
    kernel_cache.cache_dir.cache_clear()
    try:
        with pytest.warns(kernel_cache.KernelCacheWarning, match="is not private"):
            folder = kernel_cache.cache_dir()
        assert folder != shared and not list(shared.iterdir())
    finally:
        kernel_cache.cache_dir.cache_clear()


def test_a_cache_folder_made_by_phact_is_private(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from phact import kernel_cache

    made = tmp_path / "new" / "kernels"
    monkeypatch.setenv("PHACT_CACHE_DIR", str(made))
    kernel_cache.cache_dir.cache_clear()
    try:
        assert kernel_cache.cache_dir() == made
    finally:
        kernel_cache.cache_dir.cache_clear()
    assert made.stat().st_mode & 0o077 == 0  # only its owner may write (or read) it
    assert kernel_cache.private_problem(made) is None
