"""The ``phact`` command line: one module per group of commands, all on one Typer app.

:mod:`phact.cli.common` holds the app and what every command shares; importing this package
imports each command module, which registers its commands on :data:`app` (the console script
``phact = "phact.cli:app"``).
"""

from phact.cli.common import EXIT_USER_ERROR, app

# isort: off
# Registration order is the order of ``phact --help``: the report, one run, the inputs, then
# the analyses chapter by chapter.
from phact.cli import reproduce, simulate, sweep, parameters, kinds  # noqa: F401
from phact.cli import linear, fit, identify, impedance, passivity, design  # noqa: F401
from phact.cli import datasheet  # noqa: F401
# isort: on

__all__ = ["EXIT_USER_ERROR", "app"]
