"""The ``phact`` command (the console script, and ``python -m phact``): Ctrl-C at any moment,
while phact imports included, exits with status 130 and one line, never a traceback.

Only ``sys`` is imported before the interrupt is guarded: the command line's own imports
(typer, numpy, numba, the commands) take most of a second, and a Ctrl-C among them would
otherwise print Python's traceback of the import.
"""

import sys

EXIT_INTERRUPTED = 130
"""Exit status after Ctrl-C (128 + SIGINT), as ``phact.cli.common`` gives it."""


def _interrupted(what: str) -> None:
    sys.stderr.write(f"interrupted: {what}\n")
    sys.stderr.flush()
    raise SystemExit(EXIT_INTERRUPTED)


def main() -> None:
    """Run the ``phact`` command line (``sys.argv``); exit with its status."""
    try:
        from phact.cli import app
        from phact.cli.common import interrupt_said
    except KeyboardInterrupt:
        _interrupted("phact was starting; nothing was done")
    try:
        app()
    except KeyboardInterrupt:  # outside any command (typer turns a command's into 130)
        _interrupted("nothing was written")
    except SystemExit as exit_:
        if exit_.code == EXIT_INTERRUPTED and not interrupt_said():
            _interrupted("stopped; nothing half-written is left")
        raise


if __name__ == "__main__":
    main()
