"""The compiled-code cache under faults: a truncated numba file, a folder that cannot be written,
a stale generated module, another numba version. Each run is correct and says so once at most.

Each case runs in a fresh process (a process holds what it compiled in memory) on a tiny
generated kernel, ``3 x + 1``, so that it compiles in well under a second; the slow test does
the same with the whole system.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numba
import pytest

from phact import kernel_cache
from phact.kernel_cache import generate_module

ROOT = Path(__file__).resolve().parents[2]

_PROBE = textwrap.dedent(
    '''
    import warnings
    from phact.kernel_cache import KernelCacheWarning, generate_module
    SOURCE = """from numba import njit


    @njit(cache=True)
    def affine(x):
        return 3.0 * x + 1.0
    """
    with warnings.catch_warnings(record=True) as told:
        warnings.simplefilter("always")
        module = generate_module("probe", SOURCE, [])
        first, second = module.affine(2.0), module.affine(5.0)
        module.affine(2)  # a second signature: a second fault would be a second warning
    print(first, second)
    print(sum(issubclass(w.category, KernelCacheWarning) for w in told))
    for w in told:
        print("told:", w.message)
    '''
)


def _environment(cache: Path) -> dict[str, str]:
    """This environment with ``cache`` as PHACT_CACHE_DIR and numba's files in it, beside the
    generated modules (where phact puts them unless NUMBA_CACHE_DIR sends them elsewhere)."""
    env = {key: value for key, value in os.environ.items() if key != "NUMBA_CACHE_DIR"}
    return {**env, "PHACT_CACHE_DIR": str(cache)}


def _probe(cache: Path) -> tuple[list[str], str]:
    """Run the probe with ``cache`` as PHACT_CACHE_DIR: (its stdout lines, stderr)."""
    env = _environment(cache)
    done = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr
    return done.stdout.splitlines(), done.stderr


def test_two_processes_compiling_at_once_on_an_empty_cache_agree_quietly(tmp_path) -> None:
    env = _environment(tmp_path / "cache")
    both = [subprocess.Popen([sys.executable, "-c", _PROBE], env=env, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True) for _ in range(2)]
    for process in both:
        out, err = process.communicate(timeout=300)
        assert process.returncode == 0, err
        assert out.splitlines()[:2] == ["7.0 16.0", "0"]
    assert _probe(tmp_path / "cache")[0][:2] == ["7.0 16.0", "0"]


def test_a_truncated_cache_file_is_compiled_again_and_said_once(tmp_path) -> None:
    cache = tmp_path / "cache"
    _probe(cache)
    files = list((cache / "__pycache__").glob("*.nbc")) + list(
        (cache / "__pycache__").glob("*.nbi"))
    for path in files:
        data = path.read_bytes()
        path.write_bytes(data[: len(data) // 2])  # a writer killed halfway
    lines, _ = _probe(cache)
    assert lines[:2] == ["7.0 16.0", "1"]
    assert "compiling it again" in lines[2]
    # It was rewritten: the next process loads it without a word.
    assert _probe(cache)[0][:2] == ["7.0 16.0", "0"]


def test_a_cache_folder_that_cannot_be_written_falls_back_and_says_so(tmp_path) -> None:
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    # A folder under a plain file can be neither made nor written, even by root (chmod 555
    # would not stop root, which the test machines may be).
    lines, _ = _probe(blocker / "cache")
    assert lines[:2] == ["7.0 16.0", "1"]
    assert "cannot be written" in lines[2] and "PHACT_CACHE_DIR" in lines[2]


def test_a_stale_or_truncated_generated_module_is_rewritten(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("PHACT_CACHE_DIR", str(tmp_path))
    kernel_cache.cache_dir.cache_clear()
    try:
        source = "VALUE = 41 + 1\n"
        name = f"phact_kernels_stale_{kernel_cache._fingerprint(source, [])}"
        (tmp_path / f"{name}.py").write_text("VALUE = 4")  # half of another writer's file
        module = generate_module("stale", source, [])
        assert module.VALUE == 42
        assert (tmp_path / f"{name}.py").read_text() == source
    finally:
        kernel_cache.cache_dir.cache_clear()


def test_another_numba_or_python_version_never_reads_this_cache(monkeypatch) -> None:
    # The version is in the module's name, hence in every cache file's name: files of
    # another version are never opened (numba's own index checks its version too).
    source = "VALUE = 1\n"
    here = kernel_cache._fingerprint(source, [])
    monkeypatch.setattr(numba, "__version__", "0.0.1")
    assert kernel_cache._fingerprint(source, []) != here


def test_another_phact_version_compiles_under_another_name(tmp_path) -> None:
    kernel = tmp_path / "kernel.py"
    kernel.write_text("def f(x):\n    return x\n")
    before = kernel_cache._fingerprint("VALUE = 1\n", [kernel])
    kernel.write_text("def f(x):\n    return x + 0\n")  # one kernel changed by an upgrade
    assert kernel_cache._fingerprint("VALUE = 1\n", [kernel]) != before


_SYSTEM = textwrap.dedent(
    """
    import warnings
    from phact.kernel_cache import KernelCacheWarning
    from phact.scenario import load_scenario
    with warnings.catch_warnings(record=True) as told:
        warnings.simplefilter("always")
        result = load_scenario({path!r}).simulation.run(0.05)
    print(repr(float(result["pressure_left"][-1])), repr(float(result["spool_position"][-1])))
    print(sum(issubclass(w.category, KernelCacheWarning) for w in told))
    """
)


@pytest.mark.slow
def test_the_whole_system_with_every_cache_file_truncated_runs_the_same(tmp_path) -> None:
    code = _SYSTEM.format(path=str(ROOT / "examples" / "closed_loop_position_step.toml"))
    env = _environment(tmp_path / "cache")

    def run() -> list[str]:
        done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                              text=True, timeout=900)
        assert done.returncode == 0, done.stderr
        return done.stdout.splitlines()

    clean = run()
    assert clean[1] == "0"
    for path in (tmp_path / "cache").rglob("*.nb*"):  # the system, its kernels' copies
        path.write_bytes(path.read_bytes()[:100])
    faulty = run()
    assert faulty == [clean[0], "1"]  # the same numbers to the last bit, said once
