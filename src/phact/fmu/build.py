"""Writing the FMU of a scenario file: its script, resources and model description, zipped.

``build_fmu`` checks the scenario (every key, as ``phact simulate`` does, and that the FMU can
carry its kinds), then has pythonfmu write an FMI 2.0 co-simulation FMU whose resources hold
the scenario document, its parameter file (a file the scenario names travels inside the FMU),
a script subclassing :class:`~phact.fmu.slave.PhactSlave`, and where phact was installed when
the FMU was built, so that an importer without phact on its own path can still find it
(``PHACT_FMU_SITE`` overrides; docs/fmu.md). The FMU is written whole or not at all.
"""

from __future__ import annotations

import json
import re
import shutil
import sysconfig
import tempfile
from importlib.metadata import version
from pathlib import Path

from phact.extras import require
from phact.files import atomic_path, check_output
from phact.fmu.cosimulation import CoSimulation
from phact.parameters import is_parameter_file
from phact.scenario import load_scenario, read_scenario_document

__all__ = ["PARAMETER_FILE", "SITE_VARIABLE", "build_fmu", "model_identifier"]

PARAMETER_FILE = "parameters.toml"
"""The name a scenario's own parameter file has inside the FMU's resources."""
SITE_VARIABLE = "PHACT_FMU_SITE"
"""Environment variable naming the site-packages folder where the FMU finds phact."""

# The FMU's script carries no name, path or value of the user's: those are data in its
# resources (phact_fmu.json, scenario.json), read when it runs. Only phact's own constants are
# put into it, as Python literals (repr), so no file name can become code.
_SCRIPT = '''"""FMU of a phact scenario, by `phact fmu`: the model is phact's (which scenario:
resources/phact_fmu.json)."""

import json
import os
import site
import sys
from pathlib import Path


def _first_on_path(folder):
    """Put ``folder`` (a site-packages, its .pth files read) before everything else on
    sys.path, so that its packages win over a base Python's own (numpy, scipy ...)."""
    before = list(sys.path)
    site.addsitedir(folder)
    sys.path[:] = [p for p in sys.path if p not in before] + before


def _find_phact():
    """Make phact importable: the folder {site_variable} names, else the importer's own
    Python, else the site-packages of the environment this FMU was built from."""
    named = os.environ.get({site_variable!r})
    if named:
        _first_on_path(named)
        return
    try:
        import phact  # noqa: F401
    except ImportError:
        meta = json.loads((Path(__file__).parent / {meta!r}).read_text(encoding="utf-8"))
        _first_on_path(meta["site_packages"])


_find_phact()

from phact.fmu.slave import PhactSlave  # noqa: E402


class PhactScenario(PhactSlave):
    """The scenario's actuator with its load and controller (FMI 2.0 co-simulation); its
    model identifier and description come from resources/phact_fmu.json."""
'''


def model_identifier(scenario: Path) -> str:
    """The FMU's model identifier (and binary's name) for a scenario file: ``phact_<stem>``."""
    # ASCII letters, digits and _ only: FMI wants a C identifier (it names the binary).
    return "phact_" + re.sub(r"\W", "_", scenario.stem, flags=re.ASCII)


def _check_out(out: Path) -> Path:
    return check_output(out, "--out", (".fmu",))


def _document_inside(scenario: Path, folder: Path) -> dict:
    """The scenario's document as the FMU carries it: its parameter file copied beside it."""
    document = read_scenario_document(scenario)
    actuator = dict(document["actuator"])
    named = actuator["parameters"]
    if is_parameter_file(named):
        source = Path(named).expanduser()
        if not source.is_absolute():
            source = scenario.resolve().parent / source
        shutil.copyfile(source, folder / PARAMETER_FILE)
        actuator["parameters"] = PARAMETER_FILE
    return {**document, "actuator": actuator}


def build_fmu(scenario: str | Path, out: str | Path) -> Path:
    """Write the FMI 2.0 co-simulation FMU of the scenario file ``scenario`` to ``out``
    (a ``.fmu`` path in an existing folder); the path written.

    ScenarioError for a scenario that is not one or holds a kind the FMU cannot carry,
    ParameterError for an output path it cannot write, MissingDependencyError without
    pythonfmu (the ``fmu`` extra).
    """
    scenario = Path(scenario).expanduser()
    out = _check_out(Path(out))
    loaded = load_scenario(scenario)  # every key checked, with the file named in errors
    require("fmu")
    from pythonfmu import FmuBuilder

    from phact.fmu.slave import META_FILE, SCENARIO_FILE

    identifier = model_identifier(scenario)
    phact_version = version("phact")
    with tempfile.TemporaryDirectory(prefix="phact-fmu-") as temporary:
        folder = Path(temporary)
        resources = folder / "resources"
        resources.mkdir()
        document = _document_inside(scenario, resources)
        model = CoSimulation(document, resources)  # what the FMU will carry, checked here
        simulation = loaded.simulation
        solver = loaded.solver.for_run(simulation.default_step(), loaded.duration,
                                       loaded.recording)
        record_every = max(1, round(loaded.recording.spacing(loaded.duration) / solver.step))
        meta = {
            "model_identifier": identifier,
            "description": (f"phact {phact_version}: the scenario {scenario.name} (actuator "
                            f"{simulation.actuator.name}, load {simulation.load.KIND}, "
                            f"control {simulation.controller.KIND}); inputs "
                            f"{', '.join(model.inputs)}"),
            "phact_version": phact_version,
            "stop_time": loaded.duration,
            "step_size": record_every * solver.step,
            "site_packages": sysconfig.get_path("purelib"),
        }
        (resources / SCENARIO_FILE).write_text(json.dumps(document, indent=2), encoding="utf-8")
        (resources / META_FILE).write_text(json.dumps(meta, indent=2), encoding="utf-8")
        shutil.copyfile(scenario, resources / f"{scenario.stem}.scenario.toml")
        script = folder / f"{identifier}.py"
        script.write_text(_SCRIPT.format(site_variable=SITE_VARIABLE, meta=META_FILE),
                          encoding="utf-8")
        built = FmuBuilder.build_FMU(
            script, dest=folder / "built" / f"{identifier}.fmu",
            project_files=sorted(resources.iterdir()),
        )
        with atomic_path(out) as partial:
            shutil.copyfile(built, partial)
    return out
