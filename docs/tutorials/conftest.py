"""Run each tutorial notebook of this folder as a test (nbmake), without ``--nbmake``.

nbmake collects notebooks only under its ``--nbmake`` flag, and then everywhere it looks;
this collects the notebooks of docs/tutorials/ alone, always, so that ``./phact-dev test``
(pyproject's ``testpaths`` include this folder) executes them top to bottom in a fresh kernel.
A cell's failed ``assert`` fails its notebook. Each is marked slow (several seconds each,
the first compiling the model's kernels): ``-m "not slow"`` leaves them out.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from nbmake.pytest_items import NotebookFile


class TutorialNotebook(NotebookFile):
    """A notebook whose one item is marked slow."""

    def collect(self):
        for item in super().collect():
            item.add_marker(pytest.mark.slow)
            yield item


def pytest_collect_file(file_path: Path, parent: pytest.Collector):
    """Collect ``*.ipynb`` here unless nbmake's own ``--nbmake`` already does."""
    if file_path.suffix == ".ipynb" and not parent.config.option.nbmake:
        return TutorialNotebook.from_parent(parent, path=file_path)
    return None
