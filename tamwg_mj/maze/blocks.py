"""Blocks: walls an experimenter sets across a corridor for some trials (Tolman and Honzik's
detour maze, 1930), pure numpy.

A block is a slab across a straight corridor, wall face to wall face, ``thickness`` thick
along it. The kinematic world adds its two faces to the maze's walls for the ideal percepts;
the physics world moves a box of the same size into place (``tamwg_mj.sim``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tamwg_mj.maze.layout import Maze
from tamwg_mj.maze.rays import ray_distances

AXES_DEG = (0.0, 90.0, 45.0, 135.0)   # the directions a maze's corridors can run in
WIDTH_TOLERANCE = 0.05                # a corridor is this close (relative) to its width


@dataclass(frozen=True)
class Block:
    """A slab across a corridor at (x, y): the corridor runs along ``axis_deg``."""

    name: str
    x: float
    y: float
    axis_deg: float        # the corridor's direction (mod 180); the slab lies across it
    span: float            # wall face to wall face across the corridor (m)
    thickness: float       # along the corridor (m)

    def segments(self) -> np.ndarray:
        """Its two faces as wall segments (2, 4): x0, y0, x1, y1."""
        a = math.radians(self.axis_deg)
        ux, uy, nx, ny = math.cos(a), math.sin(a), -math.sin(a), math.cos(a)
        h, s = self.thickness / 2, self.span / 2
        rows = []
        for side in (-1.0, 1.0):
            cx, cy = self.x + side * h * ux, self.y + side * h * uy
            rows.append((cx - s * nx, cy - s * ny, cx + s * nx, cy + s * ny))
        return np.asarray(rows, dtype=float)


def corridor_axis(maze: Maze, x: float, y: float) -> tuple[float, float] | None:
    """(direction in degrees, width wall to wall) of the straight corridor at (x, y), or None
    when (x, y) is not in one: across one axis the walls stand a corridor width apart, and
    along it the corridor runs on for at least a width each way (not a junction, bend or
    dead end)."""
    if not maze.in_free_space(x, y):
        return None
    w = maze.corridor_width
    for axis in AXES_DEG:
        a = math.radians(axis)
        d = ray_distances(maze.walls, x, y, np.array([a, a + math.pi, a + math.pi / 2,
                                                      a - math.pi / 2]))
        across = float(d[2] + d[3])
        if abs(across - w) <= WIDTH_TOLERANCE * w and min(d[0], d[1]) >= w:
            return axis, across
    return None


def where(maze: Maze, x: float, y: float) -> str:
    """What stands at (x, y), for an error message."""
    region = maze.region_at(x, y)
    return "outside the maze" if region is None else f"in {region.kind} '{region.name}'"


def with_blocks(walls: np.ndarray, blocks: tuple[Block, ...]) -> np.ndarray:
    """The maze's wall segments with the blocks' faces added."""
    if not blocks:
        return walls
    out = np.vstack([walls, *[b.segments() for b in blocks]])
    out.setflags(write=False)
    return out
