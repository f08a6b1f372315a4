"""Serving the page on the Bokeh server: where it listens, who may connect, kernels warmed first.

:func:`serve` compiles (or loads from the kernel cache) the system every scenario runs in
before it listens, by evaluating each scenario once, so that the first slider a user moves is
answered as fast as every later one. It listens on 127.0.0.1 unless told otherwise.
"""

from __future__ import annotations

import errno
import ipaddress
import socket
import time
from collections.abc import Callable, Sequence

from phact.app.model import SCENARIOS, evaluate, scenario_settings
from phact.app.sets import load_page_set, page_sets
from phact.errors import ParameterError
from phact.extras import require
from phact.validation import whole_number

__all__ = ["DEFAULT_HOST", "DEFAULT_PORT", "check_address", "origins", "serve", "warm_kernels"]

DEFAULT_HOST = "127.0.0.1"
"""Loopback only: the page is reachable from this machine alone unless ``--host`` says so."""

DEFAULT_PORT = 5006
"""The Bokeh server's usual port."""


def warm_kernels() -> float:
    """Evaluate every scenario once on every shipped set (their parts differ: a rig set's
    valve and lines are further branches of the compiled system); the seconds it took."""
    started = time.perf_counter()
    for set_name in page_sets():
        page_set = load_page_set(set_name)
        for name in SCENARIOS:
            evaluate(page_set, scenario_settings(name, page_set.actuator.supply_pressure))
    return time.perf_counter() - started


def origins(host: str, port: int, extra: Sequence[str] = ()) -> list[str]:
    """The browser origins (``host:port``) whose websocket the server accepts: the host it
    listens on (and both loopback names when that is loopback), and ``extra``."""
    names = {host}
    try:
        if ipaddress.ip_address(host).is_loopback:
            names |= {"localhost", "127.0.0.1"}
    except ValueError:
        if host == "localhost":
            names.add("127.0.0.1")
    return sorted(f"{name}:{port}" for name in names) + list(extra)


def check_address(host: str, port: int) -> None:
    """ParameterError naming ``host`` or ``port`` unless the server can listen there: the host
    must resolve and be one of this machine's addresses, the port free. Tried (a socket bound
    and closed) before the kernels are warmed, so a bad address is said at once."""
    allowed = 'give an address of this machine to listen on, e.g. "127.0.0.1" or "0.0.0.0"'
    try:
        found = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    except (OSError, UnicodeError) as exc:
        raise ParameterError("host", host, f"does not resolve "
                             f"({getattr(exc, 'strerror', None) or exc}): {allowed}") from None
    family, kind, protocol, _, address = found[0]
    with socket.socket(family, kind, protocol) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as the server does
        try:
            probe.bind(address)
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                raise ParameterError("port", port, "is in use by another program (another "
                                     "phact app?): give another port") from None
            raise ParameterError("host", host, f"cannot be listened on here "
                                 f"({exc.strerror or exc}): {allowed}") from None


def serve(host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, allow_origins: Sequence[str] = (),
          ready: Callable[[str, float], None] | None = None) -> None:
    """Serve the page at http://``host``:``port``/ until interrupted (blocks).

    ``allow_origins`` adds browser origins (``name:port``) besides the host's own, for a
    server reached under another name. ``ready(url, warm_seconds)`` is called once the
    kernels are warm, just before the server listens.
    """
    whole_number("port", port, 1, "must be a TCP port from 1 to 65535, e.g. 5006")
    if port > 65535:
        raise ParameterError("port", port, "must be a TCP port from 1 to 65535, e.g. 5006")
    if not host:
        raise ParameterError("host", host, 'must name an address to listen on, e.g. "127.0.0.1"')
    check_address(host, port)
    pn = require("app")
    from phact.app.page import build_page, page_document

    warm = warm_kernels()
    url = f"http://{host}:{port}/"
    if ready is not None:
        ready(url, warm)
    pn.serve({"/": lambda: page_document(build_page())}, address=host, port=port, show=False,
             title="phact", allow_websocket_origin=origins(host, port, allow_origins),
             start=True, print_url=False)
