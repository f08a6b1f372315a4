"""How long the page takes to answer a slider: phact.app.evaluate, warm, per set and scenario.

    python benchmarks/app_update.py            # best of 3 per scenario, each shipped set
    python benchmarks/app_update.py --json     # the same as JSON

What the page does when a slider is let go is one ``evaluate`` (the step-force impedance
test, the scenario's run, the linear limit over the map's 41 stiffnesses); drawing it in the
browser adds the transfer of about 2,000 samples. The kernels are warmed first, as
``phact app`` does before it listens, and left out of every timing.
"""

from __future__ import annotations

import argparse
import json
import os
import time

from phact.app import SCENARIOS, evaluate, load_page_set, page_sets, scenario_settings
from phact.app.server import warm_kernels


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    parser.add_argument("--repeats", type=int, default=3)
    options = parser.parse_args()
    warm = warm_kernels()
    rows = []
    for name in page_sets():
        page_set = load_page_set(name)
        for scenario in SCENARIOS:
            settings = scenario_settings(scenario, page_set.actuator.supply_pressure)
            evaluate(page_set, settings)  # this composition's first run
            times = []
            for _ in range(options.repeats):
                started = time.perf_counter()
                evaluate(page_set, settings)
                times.append(time.perf_counter() - started)
            rows.append({"set": name, "scenario": scenario, "best_s": min(times)})
    load = os.getloadavg()[0]
    if options.json:
        print(json.dumps({"warm_up_s": warm, "load_average": load, "rows": rows}, indent=2))
        return
    print(f"warm-up {warm:.1f} s; load average {load:.1f}")
    print(f"{'set':<16} {'scenario':<24} {'best of ' + str(options.repeats):>10}")
    for row in rows:
        print(f"{row['set']:<16} {row['scenario']:<24} {row['best_s']:>9.3f} s")


if __name__ == "__main__":
    main()
