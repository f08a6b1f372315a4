"""What a plugin costs on its first run: the compile of a system with one new kind, timed.

    python benchmarks/plugin_first_run.py                      # this checkout
    python benchmarks/plugin_first_run.py --against OTHER/src  # and another tree, side by side

Each measured child process shares this machine's kernel cache (``PHACT_CACHE_DIR``), warmed
first with the built-in system, as a user's is after their first run; it then imports a new
load from a file (the walkthrough's constant push of docs/architecture.md, made new each time
by a token in a comment, so that nothing of it is cached) and runs a 0.05 s scenario with it.
numba's compile events give the CPU and wall time of every top-level compile and how many
functions were compiled at all. ``--against`` runs the same child on another source tree
(``git worktree`` or ``git archive`` of an earlier revision) at the same time, so that both
see the same load; compare CPU times.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import uuid
from pathlib import Path

PUSH = '''
"""A constant push on the ram (token {token})."""
from dataclasses import dataclass
from numba import njit
from phact.components import Key
from phact.loads.base import Load
from phact.units import FORCE


@njit(error_model="numpy", cache=True)
def push_force(t, x, v, states, parameters):
    return parameters[0]


@dataclass(frozen=True)
class ConstantPush(Load):
    push: float = 0.0
    KIND = "constant_push"
    KEYS = (Key("push", FORCE, "the push along +x", 0.0),)
    PACKED = ("push",)
    force = push_force
'''

CHILD = r"""
import importlib.util, json, sys, time
from numba.core import event

compiles = {"top_cpu": 0.0, "top_wall": 0.0, "functions": 0}
depth = []

class Timer(event.Listener):
    def on_start(self, ev):
        depth.append((time.perf_counter(), time.process_time()))

    def on_end(self, ev):
        wall, cpu = depth.pop()
        compiles["functions"] += 1
        if not depth:
            compiles["top_cpu"] += time.process_time() - cpu
            compiles["top_wall"] += time.perf_counter() - wall

from phact.scenario import parse_scenario
scenario = {"duration": "0.05 s", "actuator": {"parameters": "thesis1983"},
            "load": {"kind": "immobilized"}, "control": {"kind": "open_loop", "current": "0 mA"}}
parse_scenario(scenario).run()  # the built-in system: loaded from the warm cache
if sys.argv[1] != "warm":
    spec = importlib.util.spec_from_file_location("constant_push_plugin", sys.argv[1])
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    scenario["load"] = {"kind": "constant_push", "push": "20 lbf"}
    event.register("numba:compile", Timer())
    wall, cpu = time.perf_counter(), time.process_time()
    parse_scenario(scenario).run()
    compiles["run_cpu"] = time.process_time() - cpu
    compiles["run_wall"] = time.perf_counter() - wall
print(json.dumps(compiles))
"""


def _child(source: Path | None, argument: str) -> subprocess.Popen:
    env = dict(os.environ)
    if source is not None:
        env["PYTHONPATH"] = str(source)
    return subprocess.Popen([sys.executable, "-c", CHILD, argument], env=env,
                            stdout=subprocess.PIPE, text=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--against", type=Path, help="another tree's src/ to time beside this")
    options = parser.parse_args()
    trees = {"this checkout": None}
    if options.against is not None:
        trees["against"] = options.against.resolve()
    print(f"load average {os.getloadavg()[0]:.1f}", file=sys.stderr)
    for child in [_child(tree, "warm") for tree in trees.values()]:
        child.communicate()
    results = {}
    with tempfile.TemporaryDirectory(prefix="phact-plugin-") as scratch:
        running = {}
        for name, tree in trees.items():
            plugin = Path(scratch) / f"push_{len(running)}.py"
            plugin.write_text(PUSH.format(token=uuid.uuid4().hex))
            running[name] = _child(tree, str(plugin))
        start = time.perf_counter()
        for name, child in running.items():
            out, _ = child.communicate()
            results[name] = json.loads(out.strip().splitlines()[-1])
        elapsed = time.perf_counter() - start
    print(f"load average {os.getloadavg()[0]:.1f}; both done in {elapsed:.0f} s", file=sys.stderr)
    for name, found in results.items():
        print(f"{name}: first run with the plugin {found['run_cpu']:.1f} s cpu "
              f"({found['run_wall']:.1f} s wall), of which compiling {found['top_cpu']:.1f} s "
              f"cpu, {found['functions']} functions compiled")
    return 0


if __name__ == "__main__":
    sys.exit(main())
