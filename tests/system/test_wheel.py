"""phact as a user installs it: a wheel, installed (not editable) into a fresh environment.

Built offline from a copy of the checkout (so the checkout gets no build/ or egg-info), the
wheel must hold what phact reads at run time as package data (the parameter sets, the thesis
errata the report renders), and the installed phact, away from any checkout, must render the
report's errata page. A tiny package of components built from docs/architecture.md's
walkthrough (its push.py and its pyproject.toml's ``phact.components`` entry point) is
installed beside it: phact then lists its kind, saying which distribution it came from.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest
from test_walkthrough import files

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.slow


def _pip(*arguments: str, cwd: Path) -> None:
    done = subprocess.run([sys.executable, "-m", "pip", "--disable-pip-version-check",
                           *arguments], cwd=cwd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr


def _wheel(project: Path, out: Path) -> Path:
    """Build ``project``'s wheel offline with this environment's setuptools."""
    _pip("wheel", "--no-deps", "--no-build-isolation", "--no-index", "-w", str(out),
         str(project), cwd=project)
    return next(out.glob(f"{project.name}-*.whl"))


def _fresh_environment(where: Path) -> Path:
    """A new virtual environment whose packages are its own, then this one's (phact's
    dependencies, offline); this environment's editable phact is not among them, since a
    folder named in a .pth file has its own .pth files left unread."""
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(where)], check=True)
    python = where / "bin" / "python"
    site = subprocess.run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        capture_output=True, text=True, check=True,
    ).stdout.strip()
    (Path(site) / "dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    return python


def test_an_installed_wheel_renders_the_errata_page_and_lists_installed_plugins(
    tmp_path: Path
) -> None:
    source = tmp_path / "phact"
    source.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy2(ROOT / name, source / name)
    shutil.copytree(ROOT / "src", source / "src", symlinks=True,
                    ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    (source / "docs").mkdir()
    shutil.copy2(ROOT / "docs" / "thesis-errata.md", source / "docs" / "thesis-errata.md")
    wheels = tmp_path / "wheels"
    wheel = _wheel(source, wheels)
    with zipfile.ZipFile(wheel) as archive:
        shipped = set(archive.namelist())
        errata = archive.read("phact/report/thesis-errata.md").decode()
    assert errata == (ROOT / "docs" / "thesis-errata.md").read_text()
    assert "phact/parameters/sets/thesis1983.toml" in shipped
    # The native FMU's C: phact's own and the vendored Reference-FMUs layer it compiles with.
    vendored = "vendor/reference_fmus"
    for name in (f"{vendored}/src/fmi2Functions.c", f"{vendored}/src/fmi3Functions.c",
                 f"{vendored}/src/cosimulation.c", f"{vendored}/include/fmi3Functions.h",
                 f"{vendored}/LICENSE.txt", "phact_model.c", "numba_stand_ins.c"):
        assert f"phact/fmu/csource/{name}" in shipped, name

    # The walkthrough's component as an installed distribution with an entry point.
    package = tmp_path / "pushes"
    (package / "pushes").mkdir(parents=True)
    (package / "pushes" / "__init__.py").write_text("")
    (package / "pushes" / "push.py").write_text(files()["push.py"])
    (package / "pyproject.toml").write_text(files()["pyproject.toml"])
    plugin = _wheel(package, wheels)

    python = _fresh_environment(tmp_path / "env")
    _pip("--python", str(python), "install", "--no-index", "--no-deps", str(wheel),
         str(plugin), cwd=tmp_path)
    away = tmp_path / "elsewhere"
    away.mkdir()
    render = (
        "import pathlib, phact\n"
        "from phact.report.html import write_errata_page\n"
        "print(pathlib.Path(phact.__file__).resolve())\n"
        "print(write_errata_page(pathlib.Path('.')))\n"
    )
    env = {key: value for key, value in os.environ.items() if key != "PYTHONPATH"}
    done = subprocess.run([str(python), "-c", render], cwd=away, env=env, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    installed, page = done.stdout.split()
    assert Path(installed).is_relative_to((tmp_path / "env").resolve())
    assert page == "thesis-errata.html"
    html = (away / page).read_text()
    items = re.findall(r"^\| (\d+) \|", errata, re.MULTILINE)
    assert len(items) > 10 and re.findall(r'<tr id="item-(\d+)"', html) == items

    listed = subprocess.run([str(tmp_path / "env" / "bin" / "phact"), "kinds"], cwd=away,
                            env={**env, "COLUMNS": "200"}, capture_output=True, text=True,
                            timeout=600)
    assert listed.returncode == 0, listed.stderr
    assert "constant_push" in listed.stdout
    assert "from entry point 'push' of pushes 1.0" in " ".join(listed.stdout.split())
