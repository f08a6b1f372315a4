"""Optional dependencies: each belongs to an extra of the package and is imported when used.

``import phact`` and everything else work without them; a feature that needs one imports it
through :func:`require`, which names the extra to install if it is missing.
"""

from __future__ import annotations

from importlib import import_module
from types import ModuleType

from phact.errors import MissingDependencyError

__all__ = ["EXTRAS", "require"]

EXTRAS: dict[str, tuple[str, str]] = {
    "dask": ("distributed", "running batches on a Dask cluster (--cluster)"),
    "parquet": ("pyarrow", "writing Parquet files (.parquet)"),
    "fmu": ("pythonfmu", "writing the Python-embedding FMU (phact fmu --python)"),
    "app": ("panel", "the interactive page (phact app)"),
}
"""Extra -> (the module it installs, what needs it)."""


def require(extra: str) -> ModuleType:
    """The module of ``extra`` (``"dask"``, ``"parquet"``, ``"app"``), imported now; if it is not
    installed, MissingDependencyError saying which ``pip install`` brings it."""
    module, purpose = EXTRAS[extra]
    try:
        return import_module(module)
    except ImportError as exc:
        raise MissingDependencyError(
            f"{purpose} needs the package {module!r}, which is not installed here: "
            f'pip install "phact[{extra}]"'
        ) from exc
