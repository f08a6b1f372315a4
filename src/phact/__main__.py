"""The ``phact`` command (the console script, and ``python -m phact``): Ctrl-C at any moment,
while phact imports included, exits with status 130 and one line, never a traceback.

Only ``sys`` is imported before the interrupt is guarded: the command line's own imports
(typer, numpy, numba, the commands) take most of a second, and a Ctrl-C among them would
otherwise print Python's traceback of the import.
"""

import sys

EXIT_INTERRUPTED = 130
"""Exit status after Ctrl-C (128 + SIGINT), as ``phact.cli.common`` gives it."""


def _interrupted(what: str | None) -> None:
    """Say ``interrupted: <what>`` (unless the command said what it kept) and exit 130."""
    if what is not None:
        sys.stderr.write(f"interrupted: {what}\n")
    _exit_interrupted()


def _exit_interrupted() -> None:
    """Exit with status 130 now, the exit handlers run first. Not by SystemExit alone: a
    Ctrl-C that landed in code an extension module runs through ``PyRun_String`` (Cython's,
    in scipy) leaves CPython's flag of an unhandled KeyboardInterrupt set, and the
    interpreter would then kill itself with SIGINT at the end instead of exiting 130."""
    import atexit
    import contextlib
    import os

    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(OSError, ValueError):  # a closed pipe: nothing more to say
            stream.flush()
    os._exit(EXIT_INTERRUPTED)


def main() -> None:
    """Run the ``phact`` command line (``sys.argv``); exit with its status."""
    try:
        from phact.cli import app
        from phact.cli.common import interrupt_said
    except KeyboardInterrupt:
        _interrupted("phact was starting; nothing was done")
    from phact.errors import PhactError

    try:
        app()
    except KeyboardInterrupt:  # outside any command (typer turns a command's into 130)
        _interrupted("nothing was written")
    except PhactError as exc:
        # Raised where no command's user_errors() reaches: while a command imports what it
        # needs, e.g. an installed distribution's broken phact.slots entry point, read when
        # the slot table is first imported.
        from phact.cli.common import EXIT_USER_ERROR, fail

        fail(str(exc))  # prints the message; outside click, its Exit is not raised
        sys.exit(EXIT_USER_ERROR)
    except SystemExit as exit_:
        if exit_.code == EXIT_INTERRUPTED:
            _interrupted(None if interrupt_said() else "stopped; nothing half-written is left")
        raise


if __name__ == "__main__":
    main()
