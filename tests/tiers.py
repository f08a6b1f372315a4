"""The test suite's three tiers, and the time a test of the fast two may take.

A test's tier is its folder: ``tests/unit`` (nothing compiled: parameter files, closed forms,
the command line's help, the docs' bookkeeping), ``tests/integration`` (the compiled system
on a warm kernel cache: simulations, analyses, the command line's runs) and ``tests/system``
(whole reproductions, fresh processes, the browser, the FMU, Dask, the wheel, the docs
build; the tutorial notebooks of docs/tutorials too). A test marked ``slow`` (or ``system``)
beside the fast tests of its subject is of the system tier wherever it is. conftest.py marks
every test with its tier (``-m unit``, ``-m integration``, ``-m system``; a system test is
marked ``slow`` too, so ``-m "not slow"`` is the fast two tiers) and runs the unit tier
first, so that a process runs its unit tests before anything has loaded compiled code, then
the system tier's files (the longest) and the integration tier's, each folder as collected
(a file's tests together, so that its module fixtures are made once).

Two rules, checked on every run (a breach fails the test, naming it and its time):

- A unit or integration test takes at most 2 s (``PHACT_DURATION_LIMIT`` seconds, if set).
  Its time is the lesser of its wall-clock time and its CPU time (its process's, with the
  subprocesses it waited for), setup, call and teardown together, less what numba spent
  compiling or loading compiled code from the cache (how warm the cache is, not what the
  test does) and what the first imports of modules cost (paid by whichever test of a process
  needs them first). CPU time does not grow on a busy machine; wall-clock time does not grow
  with threads; so a loaded machine or a cold cache does not fail a fast test, and the
  check is the same whichever tests run with it (a test that only waits is not caught).
  Not checked under ``--pdb`` or ``--trace``.
- A unit test compiles nothing: numba's compiler (compiling, or loading from the cache) is
  not entered while it runs.

It also keeps the bytecode of what collection compiles where PYTHONDONTWRITEBYTECODE is set
(``_keep_collections_bytecode``), which made collection twice as long.
"""

from __future__ import annotations

import builtins
import functools
import importlib
import os
import sys
import threading
import time
from pathlib import Path

import pytest
from numba.core import event

TESTS = Path(__file__).resolve().parent
TIERS = ("unit", "integration", "system")
LIMIT_ENV = "PHACT_DURATION_LIMIT"
DEFAULT_LIMIT = 2.0
"""Seconds a unit or integration test may take (the issue's 2 s)."""

_TIER = pytest.StashKey[str]()
_START = pytest.StashKey[tuple[float, float, float, float, int]]()
_MAIN = threading.main_thread()


def _cpu() -> float:
    """CPU seconds of this process, its threads and the subprocesses it has waited for (those in
    clock ticks, os.times's)."""
    times = os.times()
    return time.process_time() + times.children_user + times.children_system


class _Uncharged:
    """Time a test's process spends that is not the test's own: in numba's compiler and in
    imports (the main thread's; nested spans counted once). ``entered`` counts the spans in
    numba's compiler."""

    def __init__(self) -> None:
        self.wall = self.cpu = 0.0
        self.entered = 0
        self._depth = 0
        self._since = (0.0, 0.0)

    def enter(self) -> bool:
        if threading.current_thread() is not _MAIN:
            return False
        if self._depth == 0:
            self._since = (time.perf_counter(), _cpu())
        self._depth += 1
        return True

    def leave(self) -> None:
        self._depth -= 1
        if self._depth == 0:
            self.wall += time.perf_counter() - self._since[0]
            self.cpu += _cpu() - self._since[1]


UNCHARGED = _Uncharged()


class _Compiler(event.Listener):
    """numba's compiler lock: held while a function compiles or loads from the cache."""

    def on_start(self, event: event.Event) -> None:
        if UNCHARGED.enter():
            UNCHARGED.entered += 1

    def on_end(self, event: event.Event) -> None:
        if threading.current_thread() is _MAIN:
            UNCHARGED.leave()


def _timed(function):
    @functools.wraps(function)
    def timed(*args, **kwargs):
        if not UNCHARGED.enter():
            return function(*args, **kwargs)
        try:
            return function(*args, **kwargs)
        finally:
            UNCHARGED.leave()
    return timed


def _keep_collections_bytecode() -> tuple[bool, str | None]:
    """Where PYTHONDONTWRITEBYTECODE is set nothing is compiled for good: each run rewrites
    and compiles every test module (pytest's assertions) and phact's source again, about
    6 s of a process's collection on the 2-core machine. While conftest.py imports and the
    tests are collected, their bytecode is kept in the environment's own folder instead
    (``sys.prefix``/pycache, as ``sys.pycache_prefix``: no __pycache__ in the tree); the
    tests run under the interpreter's settings as they were (``pytest_collection``)."""
    was = (sys.dont_write_bytecode, sys.pycache_prefix)
    if sys.dont_write_bytecode and sys.pycache_prefix is None and sys.prefix != sys.base_prefix:
        sys.pycache_prefix = str(Path(sys.prefix) / "pycache")
        sys.dont_write_bytecode = False
    return was


_BYTECODE = _keep_collections_bytecode()


@pytest.hookimpl(wrapper=True)
def pytest_collection(session: pytest.Session):
    try:
        return (yield)
    finally:
        sys.dont_write_bytecode, sys.pycache_prefix = _BYTECODE


if not getattr(builtins.__import__, "_phact_timed", False):
    # Counted from the moment conftest.py imports this module, before it imports phact: what
    # binds ``importlib.import_module`` (phact's lazy names) binds the counted one.
    builtins.__import__ = _timed(builtins.__import__)
    builtins.__import__._phact_timed = True
    importlib.import_module = _timed(importlib.import_module)
    event.register("numba:compiler_lock", _Compiler())


def tier(item: pytest.Item) -> str:
    """The test's tier: ``system`` where it is marked slow or system, else its folder's."""
    if item.get_closest_marker("slow") or item.get_closest_marker("system"):
        return "system"
    path = Path(item.path)
    if not path.is_relative_to(TESTS):
        return "system"  # the tutorials' notebooks (nbmake)
    folder = path.relative_to(TESTS).parts[0]
    if folder not in TIERS:
        raise pytest.UsageError(f"{path}: a test belongs in tests/unit, tests/integration or "
                                "tests/system (tests/tiers.py says which)")
    for other in ("unit", "integration"):
        if other != folder and item.get_closest_marker(other):
            raise pytest.UsageError(f"{item.nodeid} is marked {other} but is in tests/{folder}")
    return folder


TIER_ORDER = {"unit": 0, "system": 1, "integration": 2}
"""The order the folders' tests run in (``pytest_collection_modifyitems``): a file's tests
stay together and in their order, but for a unit file's slow tests, which follow the unit
tier."""


def _folder_tier(item: pytest.Item) -> str:
    path = Path(item.path)
    return path.relative_to(TESTS).parts[0] if path.is_relative_to(TESTS) else "system"


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        item.stash[_TIER] = tier(item)
        item.add_marker(item.stash[_TIER])
        if item.stash[_TIER] == "system":
            item.add_marker("slow")
    # Stable, so each folder keeps its collected order. The unit tier first (a unit test that
    # reached compiled code must be the first to load it, or the rule above cannot see
    # it), then the system tier, the longest files, so that under xdist the many short
    # integration files even out the workers at the end rather than a long file alone.
    items.sort(key=lambda item: (TIER_ORDER[_folder_tier(item)],
                                 item.stash[_TIER] != _folder_tier(item) == "unit"))


_LIMIT = pytest.StashKey["float | None"]()
_FAILED = pytest.StashKey[bool]()


def pytest_configure(config: pytest.Config) -> None:
    text = os.environ.get(LIMIT_ENV, "").strip()
    try:
        limit = float(text) if text else DEFAULT_LIMIT
    except ValueError:
        raise pytest.UsageError(f"{LIMIT_ENV}={text!r}: a number of seconds") from None
    if config.getoption("usepdb", False) or config.getoption("trace", False):
        limit = None  # a debugger's pauses are no test's time
    config.stash[_LIMIT] = limit


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_setup(item: pytest.Item) -> None:
    item.stash[_START] = (time.perf_counter(), _cpu(), UNCHARGED.wall, UNCHARGED.cpu,
                          UNCHARGED.entered)


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo):
    """A test that passed but broke its tier's rules fails at its teardown, saying why."""
    report = yield
    if report.failed:
        item.stash[_FAILED] = True
    elif call.when == "teardown" and not item.stash.get(_FAILED, False) \
            and _START in item.stash:
        breach = _breach(item)
        if breach:
            report.outcome = "failed"
            report.longrepr = f"{item.nodeid}: {breach}"
    return report


def _breach(item: pytest.Item) -> str | None:
    """What the test broke of its tier's two rules, if anything."""
    tier_of = item.stash.get(_TIER, "system")
    if tier_of == "system":
        return None
    wall0, cpu0, uncharged_wall0, uncharged_cpu0, entered0 = item.stash[_START]
    if tier_of == "unit" and UNCHARGED.entered > entered0:
        return ("a unit test compiles nothing, but numba compiled or loaded compiled code "
                "during it: it belongs in tests/integration")
    limit = item.config.stash[_LIMIT]
    if limit is None:
        return None
    wall = time.perf_counter() - wall0 - (UNCHARGED.wall - uncharged_wall0)
    cpu = _cpu() - cpu0 - (UNCHARGED.cpu - uncharged_cpu0)
    took = min(wall, cpu)
    if took <= limit:
        return None
    a_tier = f"an {tier_of}" if tier_of == "integration" else f"a {tier_of}"
    return (f"took {took:.2f} s (wall {wall:.2f} s, CPU {cpu:.2f} s, without compiling and "
            f"first imports), over the {limit:g} s {a_tier} test may take ({LIMIT_ENV} to "
            "change it): make it cheaper, or move it to tests/system")
