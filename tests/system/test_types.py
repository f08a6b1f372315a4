"""The type checker over the public API and the component protocol: mypy finds no error.

pyproject.toml's ``[tool.mypy]`` lists the modules and how strict it is. mypy reads every
module they import for its types, about 20 s from an empty cache on the 2-core machine (1 s
warm), over the 2 s of a unit test: so it is a system test. Its cache is the clone's
``.mypy_cache/`` (git ignores it), what ``python -m mypy`` run by hand keeps too.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_mypy_finds_no_type_error() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "mypy", "--no-color-output", "--no-error-summary"],
        cwd=ROOT, capture_output=True, text=True,
    )
    assert done.returncode == 0, (
        f"mypy (pyproject.toml [tool.mypy]) exited {done.returncode}:\n{done.stdout}{done.stderr}"
    )
