"""The ``phact app`` command: serve the interactive page (options only; phact.app does the rest)."""

from __future__ import annotations

from typing import Annotated

import typer

from phact.cli.common import app, options_named, stderr_console, user_errors

__all__ = ["app_command"]


@app.command("app")
def app_command(
    port: Annotated[int, typer.Option("--port", help="TCP port to listen on.")] = 5006,
    host: Annotated[
        str, typer.Option("--host", help="Address to listen on; 0.0.0.0 for every interface "
                          "(the page is then open to your network).")
    ] = "127.0.0.1",
    allow_origin: Annotated[
        list[str] | None,
        typer.Option("--allow-origin", help="Another NAME:PORT a browser reaches the page "
                     "by (behind a proxy, or by this machine's name); repeatable."),
    ] = None,
) -> None:
    """Serve the interactive page: pick a set and a scenario, tune the impedance controller."""
    with user_errors(), options_named({"host": "--host", "port": "--port"}):
        from phact.app.server import serve

        def ready(url: str, warm: float) -> None:
            stderr_console().print(f"phact app: kernels warm in {warm:.1f} s; serving {url} "
                                   "(Ctrl-C stops it)")

        try:
            serve(host=host, port=port, allow_origins=allow_origin or (), ready=ready)
        except KeyboardInterrupt:
            stderr_console().print("phact app: stopped")
