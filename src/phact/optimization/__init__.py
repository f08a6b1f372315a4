"""Design optimization: the parameters, parts or gains that meet a datasheet specification.

``phact optimize`` (docs/optimize.md) and :func:`optimize` free NAMEs of a parameter set or a
scenario between bounds (:mod:`.spec`, :mod:`.design`), read datasheet figures of each design
the way ``phact datasheet`` reads them (:mod:`.figures`), and search with SciPy: seeded
differential evolution over the population in batches (on the engine, and on a Dask cluster
when asked), then a local polish (:mod:`.search`); two figures give a Pareto front
(:mod:`.run`). The result is written back as a loadable set or scenario whose sources name
the optimization (:mod:`.output`).
"""

from .design import CONTROL_GAINS, Design, Source, apply_values, freeable, read_source
from .figures import ALIASES, FIGURES, Figure, evaluate_chunk, figure_dimensions
from .output import optimized_toml, source_note, write_optimized
from .run import FRONT_POINTS, GENERATIONS, POPULATION, Optimization, optimize, problem_of
from .search import UNREACHABLE, Evaluation, Problem, Search
from .spec import Bound, Goal, Range, parse_constraint, parse_free, parse_target

__all__ = [
    "ALIASES",
    "CONTROL_GAINS",
    "FIGURES",
    "FRONT_POINTS",
    "GENERATIONS",
    "POPULATION",
    "UNREACHABLE",
    "Bound",
    "Design",
    "Evaluation",
    "Figure",
    "Goal",
    "Optimization",
    "Problem",
    "Range",
    "Search",
    "Source",
    "apply_values",
    "evaluate_chunk",
    "figure_dimensions",
    "freeable",
    "optimize",
    "optimized_toml",
    "parse_constraint",
    "parse_free",
    "parse_target",
    "problem_of",
    "read_source",
    "source_note",
    "write_optimized",
]
