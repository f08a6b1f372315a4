"""Run each tutorial notebook of this folder as a test (nbmake), without ``--nbmake``.

nbmake collects notebooks only under its ``--nbmake`` flag, and then everywhere it looks;
this collects the notebooks of docs/tutorials/ alone, always, so that ``./phact-dev test``
(pyproject's ``testpaths`` include this folder) executes them top to bottom in a fresh kernel.
A cell's failed ``assert`` fails its notebook. Each runs from a copy in a temporary folder
outside the clone, as a reader's downloaded copy runs: a notebook that reached for the
repository's files would fail here. Each is marked slow (several seconds each, the first
compiling the model's kernels): ``-m "not slow"`` leaves them out.
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

import pytest
from nbmake.nb_run import NotebookRun
from nbmake.pytest_items import NotebookFailedException, NotebookFile, NotebookItem


class OutsideNotebookItem(NotebookItem):
    """nbmake's item, run from a copy of the notebook in a folder of its own."""

    def runtest(self):
        option = self.parent.config.option
        with tempfile.TemporaryDirectory(prefix="phact-tutorial-") as folder:
            copy = Path(folder) / Path(self.filename).name
            shutil.copyfile(Path(self.config.rootdir) / self.filename, copy)
            result = NotebookRun(copy, option.nbmake_timeout, verbose=bool(option.verbose),
                                 kernel=option.nbmake_kernel,
                                 find_import_errors=option.nbmake_find_import_errors).execute()
        if result.error is not None:
            raise NotebookFailedException(result)


class TutorialNotebook(NotebookFile):
    """A notebook whose one item, run outside the clone, is marked slow."""

    def collect(self):
        item = OutsideNotebookItem.from_parent(self, filename=str(Path(self.fspath)))
        item.add_marker(pytest.mark.slow)
        yield item


def pytest_collect_file(file_path: Path, parent: pytest.Collector):
    """Collect ``*.ipynb`` here unless nbmake's own ``--nbmake`` already does."""
    if file_path.suffix == ".ipynb" and not parent.config.option.nbmake:
        return TutorialNotebook.from_parent(parent, path=file_path)
    return None
