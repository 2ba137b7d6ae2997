"""Mazes as data (pure numpy): presets, text layouts, named places, walls and their checks.

``tamwg_mj.config.maze.MazeConfig`` (the ``[maze]`` table) builds a ``Maze`` through
``build``; everything downstream (the MJCF builder, the worlds, the runner, figures) reads the
``Maze``, never the preset parameters.
"""

from tamwg_mj.maze.layout import Link, Maze, Place, Region
from tamwg_mj.maze.presets import multiple_t, plus_maze, radial_maze, radial_platform, t_maze
from tamwg_mj.maze.text import text_maze

__all__ = ["Link", "Maze", "Place", "Region", "multiple_t", "plus_maze", "radial_maze",
           "radial_platform", "t_maze", "text_maze"]
