"""The mazes of one run: ``[maze]`` (named ``main``) and the extra ``[mazes.NAME]`` tables
that phases and probe trials name. They stand in one room: the same coordinates and the same
posts, so one rat (one model, one set of landmarks) runs in all of them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.errors import require

if TYPE_CHECKING:
    from tamwg_mj.config.run import PhaseConfig, RunConfig

MAIN = "main"        # the [maze] table's name in trial records and in phase keys


def maze_named(cfg: "RunConfig", name: str) -> MazeConfig:
    """The maze ``name`` names ("" or "main": ``[maze]``); the config has checked it."""
    return cfg.maze if name in ("", MAIN) else cfg.mazes[name]


def phase_maze(phase: "PhaseConfig") -> str:
    """The name of the maze a phase's regular trials run in."""
    return phase.maze or MAIN


def probe_maze(phase: "PhaseConfig") -> str:
    """The name of the maze a phase's probe trials run in."""
    return phase.probe_maze or phase_maze(phase)


def used_mazes(cfg: "RunConfig") -> list[str]:
    """Every maze name the protocol runs a trial in, ``main`` first."""
    names = [MAIN]
    for phase in cfg.phase:
        for name in (phase_maze(phase), probe_maze(phase) if phase.has_probes else MAIN):
            if name not in names:
                names.append(name)
    return names


def check_mazes(cfg: "RunConfig") -> None:
    """Every maze name a phase gives is a maze of the run, every extra maze is used, and all
    stand in the room of ``[maze]``: the same posts."""
    require(MAIN not in cfg.mazes, f"mazes.{MAIN}",
            f"'{MAIN}' is the name of the [maze] table: give this maze another name")
    known = ", ".join([MAIN, *cfg.mazes])
    for i, phase in enumerate(cfg.phase):
        for key in ("maze", "probe_maze"):
            name = getattr(phase, key)
            require(name in ("", MAIN) or name in cfg.mazes, f"phase[{i}].{key}",
                    f"no maze is named '{name}': add a [mazes.{name}] table or name one of: "
                    f"{known}")
    used = used_mazes(cfg)
    for name, maze in cfg.mazes.items():
        require(name in used, f"mazes.{name}", "no phase runs a trial in this maze (it would "
                "still widen the rat's map): name it in a phase's maze or probe_maze, or "
                "remove the table")
        require(maze.posts == cfg.maze.posts, f"mazes.{name}.posts",
                "differ from [maze]'s posts: every maze of a run stands in one room with the "
                "same posts (one rat, one set of landmarks); copy the [[maze.posts]] tables "
                f"into [[mazes.{name}.posts]]")


def run_bounds(cfg: "RunConfig") -> tuple[float, float, float, float]:
    """The extent (xmin, xmax, ymin, ymax, m) of every maze of the run together: the rat's
    dynamic remapping layer covers them all (one room's coordinates)."""
    boxes = [maze_named(cfg, name).layout_maze.bounds for name in used_mazes(cfg)]
    return (min(b[0] for b in boxes), max(b[1] for b in boxes),
            min(b[2] for b in boxes), max(b[3] for b in boxes))
