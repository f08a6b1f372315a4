"""Writing the native FMU of a scenario: machine code, a C layer and data, compiled and zipped.

``build_native_fmu`` loads the scenario as ``phact simulate`` does (every key checked), reads
its FMU off it (``phact.fmu.native_model``), and links into one shared library:

- the compiled system's machine code (``phact.fmu.machine_code``; cached on disk beside the
  compiled kernels, since it depends only on them);
- the FMI layer: the Modelica Association's Reference-FMUs framework
  (``csource/vendor/reference_fmus``, BSD-2-Clause, its patch in ``csource/README.md``) around
  ``csource/phact_model.c``, and the stand-ins of ``csource/numba_stand_ins.c``;
- the FMU's data (``phact.fmu.c_source``: numbers and escaped names only).

The machine's C compiler (``$CC``, else ``gcc``, else ``cc``) builds it with only the FMI
functions exported and no symbol left undefined but libc's and libm's, so the FMU needs no
Python, no phact and no numba on the importing machine. The FMU is FMI 2.0 or 3.0, Model
Exchange and Co-Simulation in one, for the platform it is built on (Linux, x86-64 or
AArch64). It is written whole or not at all.
"""

from __future__ import annotations

import hashlib
import os
import platform
import shlex
import shutil
import subprocess
import sys
import tempfile
import uuid
import zipfile
from importlib.metadata import version
from importlib.resources import files
from pathlib import Path

import llvmlite
import numba

from phact.engine.rk4 import stepping_loop
from phact.errors import MissingDependencyError, ParameterError
from phact.files import atomic_path, check_output
from phact.fmu import machine_code
from phact.fmu.c_source import data_source, sizes_header
from phact.fmu.model_description import model_description
from phact.fmu.native_model import NativeModel, native_model
from phact.kernel_cache import cache_dir
from phact.scenario import Scenario, load_scenario
from phact.system import SystemKernels

__all__ = ["FMI_VERSIONS", "build_native_fmu", "native_identifier", "platform_folder"]

FMI_VERSIONS = (2, 3)

_C_SOURCES = ("vendor/reference_fmus/src/fmi{version}Functions.c",
              "vendor/reference_fmus/src/cosimulation.c",
              "phact_model.c", "numba_stand_ins.c")
_LICENSE = "vendor/reference_fmus/LICENSE.txt"
_EXPORTS = "{ global: fmi2*; fmi3*; local: *; };\n"


def native_identifier(scenario: Path) -> str:
    """The FMU's model identifier (and its binary's name), a C identifier of ASCII letters,
    digits and underscores whatever the file is called: ``phact_<stem>``."""
    stem = "".join(c if c.isascii() and (c.isalnum() or c == "_") else "_"
                   for c in scenario.stem)
    return ("phact_" + stem)[:64]


def platform_folder(fmi_version: int) -> str:
    """The FMU's folder under binaries/ for this machine, as FMI ``fmi_version`` names it;
    ParameterError where the native FMU cannot be built."""
    machine = platform.machine().lower()
    if sys.platform.startswith("linux") and machine in ("x86_64", "amd64"):
        return "linux64" if fmi_version == 2 else "x86_64-linux"
    if sys.platform.startswith("linux") and machine in ("aarch64", "arm64") and fmi_version == 3:
        return "aarch64-linux"
    raise ParameterError(
        "--fmi-version", fmi_version,
        f"a native FMI {fmi_version}.0 FMU is built for Linux on x86-64 (FMI 2.0 and 3.0) or "
        f"AArch64 (FMI 3.0); this is {sys.platform} on {machine}: build it on such a "
        "machine, or write the Python-embedding FMU (phact fmu --python)",
    )


def _check_out(out: Path) -> Path:
    return check_output(out, "--out", (".fmu",))  # before any work: a folder, a missing one


def _compiler() -> list[str]:
    """The C compiler's command: ``$CC``, else gcc, else cc; MissingDependencyError if none
    can be run (said before anything is built)."""
    named = os.environ.get("CC")
    if named:
        command = shlex.split(named)
        if not command or shutil.which(command[0]) is None:
            raise MissingDependencyError(
                f"the C compiler $CC = {named!r} cannot be run (not found): install one "
                "(Debian: apt-get install gcc) or point $CC at it"
            )
        return command
    for name in ("gcc", "cc"):
        found = shutil.which(name)
        if found:
            return [found]
    raise MissingDependencyError(
        "a native FMU is compiled with the machine's C compiler, and there is none here "
        "(no gcc or cc on PATH, no $CC): install one (Debian: apt-get install gcc), or "
        "write the Python-embedding FMU (phact fmu --python)"
    )


def _cached_object(kernels: SystemKernels) -> bytes:
    """The machine code of ``kernels``: from the kernel cache, else emitted and cached."""
    own = Path(machine_code.__file__).read_bytes()
    # the generated modules' names carry the hashes of every kernel source they compile
    loop = stepping_loop(kernels).py_func.__module__
    key = hashlib.sha256(b"\0".join([
        kernels.module_name.encode(), loop.encode(), own, numba.__version__.encode(),
        llvmlite.__version__.encode(), platform.machine().encode(),
    ])).hexdigest()[:24]
    path = cache_dir() / f"native_fmu_{key}.o"
    if path.is_file():
        return path.read_bytes()
    data = machine_code.kernel_object(kernels)
    try:
        with atomic_path(path) as partial:
            partial.write_bytes(data)
    except OSError:
        pass  # a cache that cannot be written costs the next build the emission, nothing more
    return data


def _token(model: NativeModel, fmi_version: int, kernels: SystemKernels) -> str:
    """The FMU's GUID (instantiation token): a hash of its data, FMI version and compiled
    system, so that the same scenario built by the same phact gets the same one."""
    digest = hashlib.sha256("\0".join([
        data_source(model, ""), str(fmi_version), kernels.module_name,
    ]).encode()).hexdigest()
    return "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, f"phact:{digest}")) + "}"


def _description(scenario: Scenario, path: Path, model: NativeModel) -> str:
    simulation = scenario.simulation
    inputs = ", ".join(v.name for v in model.of_kind("input"))
    return (f"phact {version('phact')}: the scenario {path.name} (actuator "
            f"{simulation.actuator.name}, load {simulation.load.KIND}, control "
            f"{simulation.controller.KIND}) as native code; inputs {inputs}")


def _compile(compiler: list[str], folder: Path, identifier: str, fmi_version: int,
             kernels: bytes) -> Path:
    source = Path(str(files("phact.fmu") / "csource"))
    (folder / "phact_kernels.o").write_bytes(kernels)
    (folder / "exports.map").write_text(_EXPORTS, encoding="ascii")
    library = folder / f"{identifier}.so"
    command = [
        *compiler, "-shared", "-fPIC", "-O2", "-std=gnu11", "-fvisibility=hidden",
        f"-DFMI_VERSION={fmi_version}", "-DDISABLE_PREFIX",
        f"-I{folder}", f"-I{source}", f"-I{source / 'vendor' / 'reference_fmus' / 'include'}",
        *(str(source / s.format(version=fmi_version)) for s in _C_SOURCES),
        str(folder / "phact_data.c"), str(folder / "phact_kernels.o"),
        "-o", str(library), "-lm", "-Wl,-z,defs", f"-Wl,--version-script={folder / 'exports.map'}",
    ]
    try:
        run = subprocess.run(command, capture_output=True, text=True, check=False)
    except OSError as error:
        raise MissingDependencyError(
            f"the C compiler {command[0]!r} cannot be run ({error.strerror}): install one "
            "(Debian: apt-get install gcc) or point $CC at it"
        ) from error
    if run.returncode != 0:
        raise MissingDependencyError(
            "the C compiler could not build the FMU's binary (is it a working gcc or clang "
            f"for this machine?): {run.stderr.strip()[-1500:]}"
        )
    return library


def build_native_fmu(scenario: str | Path, out: str | Path, fmi_version: int = 2) -> Path:
    """Write the native FMU (FMI ``fmi_version`` 2 or 3, Model Exchange and Co-Simulation)
    of the scenario file ``scenario`` to ``out`` (a ``.fmu`` path in an existing folder);
    the path written.

    ScenarioError for a scenario that is not one, ParameterError for an output path it
    cannot write or a platform it cannot build for, MissingDependencyError without a C
    compiler or with a numba whose compiled code it cannot read.
    """
    if fmi_version not in FMI_VERSIONS:
        raise ParameterError("--fmi-version", fmi_version, "must be 2 or 3 (FMI 2.0 or 3.0)")
    path = Path(scenario).expanduser()
    out = _check_out(Path(out))
    folder_name = platform_folder(fmi_version)
    compiler = _compiler()
    loaded = load_scenario(path)  # every key checked, with the file named in errors
    model = native_model(loaded)
    identifier = native_identifier(path)
    token = _token(model, fmi_version, loaded.simulation.kernels)
    kernels = _cached_object(loaded.simulation.kernels)
    description = model_description(
        model, fmi_version, identifier, name=path.stem,
        description=_description(loaded, path, model), token=token,
        tool=f"phact {version('phact')}",
    )
    with tempfile.TemporaryDirectory(prefix="phact-native-fmu-") as temporary:
        folder = Path(temporary)
        (folder / "phact_sizes.h").write_text(sizes_header(model), encoding="ascii")
        (folder / "phact_data.c").write_text(data_source(model, token), encoding="ascii")
        library = _compile(compiler, folder, identifier, fmi_version, kernels)
        license_text = (files("phact.fmu") / "csource" / _LICENSE).read_bytes()
        with atomic_path(out) as partial, zipfile.ZipFile(partial, "w",
                                                          zipfile.ZIP_DEFLATED) as fmu:
            fmu.writestr("modelDescription.xml", description)
            fmu.write(library, f"binaries/{folder_name}/{identifier}.so")
            fmu.write(path, "resources/scenario.toml")
            fmu.writestr("documentation/licenses/Reference-FMUs.txt", license_text)
    return out
