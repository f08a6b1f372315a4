"""The ``phact`` command line: one module per group of commands, all on one Typer app.

:mod:`phact.cli.common` holds the app and what every command shares; importing this package
imports each command module, which registers its commands on :data:`app` (the console script
``phact = "phact.__main__:main"``, which runs :data:`app`).
"""

from importlib import import_module

from phact.cli.common import EXIT_USER_ERROR
from phact.cli.common import app as _typer_app

# isort: off
# Registration order is the order of ``phact --help``: the report, one run, the inputs, then
# the analyses chapter by chapter, then the page.
from phact.cli import reproduce, simulate, fmu, sweep, parameters, kinds  # noqa: F401
from phact.cli import linear, fit, identify, impedance, passivity, design  # noqa: F401
from phact.cli import datasheet, optimize  # noqa: F401
# isort: on

import_module("phact.cli.app")  # `phact app`; importing it binds this package's name `app`
app = _typer_app  # to the submodule, and `phact.__main__` runs the Typer app

__all__ = ["EXIT_USER_ERROR", "app"]
