"""The interactive page (``phact app``): tune the impedance controller in a browser.

The page's model is plain Python, testable without a browser: :mod:`phact.app.sets` (the
parameter sets it may read: the shipped ones by name, and uploaded files), and
:mod:`phact.app.model` (from the sliders' settings to the numbers and curves shown). The page
itself (:mod:`phact.app.page`, Panel widgets and Bokeh plots) and its server
(:mod:`phact.app.server`) import Panel, the ``app`` extra, only when asked for.
"""

from phact.app.model import SCENARIOS, Outcome, Scenario, Settings, evaluate, scenario_settings
from phact.app.sets import PageSet, load_page_set, page_sets, read_uploaded_set

__all__ = [
    "SCENARIOS",
    "Outcome",
    "PageSet",
    "Scenario",
    "Settings",
    "evaluate",
    "load_page_set",
    "page_sets",
    "read_uploaded_set",
    "scenario_settings",
]
