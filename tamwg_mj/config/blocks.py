"""The ``[[maze.blocks]]`` and ``[[maze.routes]]`` tables: walls a phase sets across a corridor
(``[[phase]] blocks = ["A"]``), and the named routes a trial's places are scored against.

A block stands at a digit of a text layout (``at = "1"``) or at a point of any maze
(``at = [x, y]``), which must lie in a straight corridor. A route is taken when the rat goes
from its first place straight to its second (``via = ["J", "P"]``: it leaves J towards P).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from tamwg_mj.errors import ConfigError, check_label, require
from tamwg_mj.maze import Maze
from tamwg_mj.maze.blocks import Block, corridor_axis, where

if TYPE_CHECKING:
    from tamwg_mj.config.maze import MazeConfig

MAX_BLOCKS = 16
MAX_ROUTES = 16


@dataclass(frozen=True)
class BlockConfig:
    """A wall across a corridor that a phase can set (``[[phase]] blocks``)."""

    name: str = "block"            # what a phase's blocks list names it by
    at: str | tuple[float, float] = ""  # a digit of the text layout, or [x, y] (m) on a straight corridor

    def __post_init__(self) -> None:
        check_label(self.name, "name")
        require(self.at != "", "at", 'give a digit of the layout ("1") or a point [x, y]')


@dataclass(frozen=True)
class RouteConfig:
    """A route to score trials by: taken when the rat goes from via[0] straight to via[1]."""

    name: str = "route"            # its name in trial records (route, route_after_block)
    via: tuple[str, ...] = ()      # two places: the choice place and the next place along the route

    def __post_init__(self) -> None:
        check_label(self.name, "name")
        require(len(self.via) == 2 and self.via[0] != self.via[1], "via",
                f"expected two different places [choice, next], got {list(self.via)}")


def resolve_blocks(cfg: "MazeConfig", maze: Maze) -> tuple[Block, ...]:
    """Each block's slab, or a ConfigError naming the block's key and the fix."""
    require(len(cfg.blocks) <= MAX_BLOCKS, "blocks",
            f"{len(cfg.blocks)} blocks; a maze has at most {MAX_BLOCKS}")
    marks = {m: (x, y) for m, x, y in maze.marks}
    out: list[Block] = []
    for i, b in enumerate(cfg.blocks):
        key = f"blocks[{i}].at"
        require(b.name not in [o.name for o in out], f"blocks[{i}].name",
                f"'{b.name}' names two blocks; each block needs its own name")
        if isinstance(b.at, str):
            if b.at not in marks:
                known = ", ".join(sorted(marks)) or "none"
                raise ConfigError(key, f"block '{b.name}': mark {b.at!r} is not in the layout "
                                  f"(its block marks: {known}); write the digit on a corridor "
                                  "cell of the layout, or give at = [x, y]")
            x, y = marks[b.at]
        else:
            x, y = (float(v) for v in b.at)
        found = corridor_axis(maze, x, y)
        if found is None:
            raise ConfigError(key, f"block '{b.name}' at ({x:g}, {y:g}) does not sit in a "
                              f"straight corridor ({where(maze, x, y)}); move it between two "
                              "places, at least a corridor width from a junction, bend or end")
        out.append(Block(b.name, x, y, found[0], found[1], cfg.wall_thickness))
    used = {b.at for b in cfg.blocks if isinstance(b.at, str)}
    for mark in marks:
        require(mark in used, "layout", f"block mark {mark!r} is in the layout but no "
                f"[[maze.blocks]] stands there: add one with at = \"{mark}\", or make the "
                "cell '.'")
    return tuple(out)


def check_routes(cfg: "MazeConfig", maze: Maze) -> None:
    """Route names are unique and their places are places of the maze, side by side."""
    require(len(cfg.routes) <= MAX_ROUTES, "routes",
            f"{len(cfg.routes)} routes; a maze has at most {MAX_ROUTES}")
    names = set()
    for i, r in enumerate(cfg.routes):
        require(r.name not in names, f"routes[{i}].name",
                f"'{r.name}' names two routes; each route needs its own name")
        names.add(r.name)
        for place in r.via:
            require(place in maze.place_names, f"routes[{i}].via",
                    f"unknown place {place!r}; this maze's places: "
                    f"{', '.join(maze.place_names)}")
        a, b = r.via
        require(any({ln.a, ln.b} == {a, b} for ln in maze.links), f"routes[{i}].via",
                f"no corridor joins {a!r} and {b!r} without a place between: name the "
                "choice place and the next place along the route")
    pairs = [r.via for r in cfg.routes]
    require(len(set(pairs)) == len(pairs), "routes", "two routes leave by the same places: "
            "give each route its own [choice, next] pair")


def block_names(cfg: "MazeConfig") -> tuple[str, ...]:
    return tuple(b.name for b in cfg.blocks)
