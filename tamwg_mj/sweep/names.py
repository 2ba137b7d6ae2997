"""The names of the files a sweep writes beside its seeds (no imports: the command line
reads them without loading matplotlib)."""

from __future__ import annotations

AGGREGATE_FILE = "aggregate.json"
EXTS = ("png", "pdf")                 # every figure: a PNG for screens, a PDF for print
STRATEGY_STEM = "strategies"          # place against response on probes (also a grid's)
# A sweep's figures (probes only with probe trials, strategies only with scored probes, the
# world graph only with a graph).
FIGURE_STEMS = ("learning_curves", "choices", "trials_to_criterion",
                "world_graph_habituation", "probes", "routes", "drives", STRATEGY_STEM)
GRID_STEM = "grid_headlines"          # a grid's headline figures, group by group
ROUTES_STEM = "routes"                # routes and detours (a maze with [[maze.routes]])


def figure_files(stem: str) -> tuple[str, ...]:
    """The files figure ``stem`` is saved as."""
    return tuple(f"{stem}.{ext}" for ext in EXTS)


FIGURES = tuple(name for stem in FIGURE_STEMS for name in figure_files(stem))
GRID_FIGURES = (figure_files(GRID_STEM) + figure_files(ROUTES_STEM)
                + figure_files(STRATEGY_STEM))
