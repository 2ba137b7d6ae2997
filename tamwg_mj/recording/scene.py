"""Rerun archetypes for the top-down maze view and the world graph.

Rerun's 2-D views put +y down (image convention); the maze frame has +y north, so every maze
coordinate goes through ``flip`` to draw north up.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
import rerun as rr

from perception.colour import COLOURS, FOOD_COLOUR
from tamwg_mj.config.maze import MazeConfig
from tamwg_mj.model.world_graph import WorldGraphL
from tamwg_mj.recording import paths as P

WALL_RGB = (200, 200, 200)
PATH_RGB = (255, 140, 0)
PAST_RGBA = (255, 140, 0, 70)
ROBOT_RGB = (255, 60, 60)
ODOMETRY_RGB = (90, 170, 255)
NODE_RGB = (150, 150, 150)
CURRENT_RGB = (255, 140, 0)
ARROW_M = 0.25          # pose arrow length (m)


def flip(xy: Sequence[Sequence[float]] | np.ndarray) -> np.ndarray:
    """Maze (x, y) points -> rerun 2-D points (x, -y), shape (N, 2)."""
    a = np.array(xy, dtype=np.float32).reshape(-1, 2)   # a copy: the caller's data stays
    a[:, 1] *= -1.0
    return a


def rgb255(colour: tuple[float, float, float]) -> tuple[int, int, int]:
    return tuple(int(round(255 * c)) for c in colour)  # type: ignore[return-value]


def walls(maze: MazeConfig) -> rr.LineStrips2D:
    segs = maze.layout_maze.walls
    strips = [flip([(s[0], s[1]), (s[2], s[3])]) for s in segs]
    return rr.LineStrips2D(strips, radii=0.02, colors=WALL_RGB)


def posts(maze: MazeConfig) -> rr.Points2D:
    return rr.Points2D(flip([(p.x, p.y) for p in maze.posts]),
                       radii=[p.radius for p in maze.posts],
                       colors=[rgb255(COLOURS[p.colour]) for p in maze.posts],
                       labels=[p.name for p in maze.posts], show_labels=True)


def food(maze: MazeConfig, xy: tuple[float, float]) -> rr.Points2D:
    return rr.Points2D(flip([xy]), radii=maze.food_radius, colors=rgb255(COLOURS[FOOD_COLOUR]),
                       labels="food")


def pose_vectors(pose: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    """A pose (x, y, heading deg) as an arrow's (origin, vector), flipped."""
    x, y, theta = pose
    t = math.radians(theta)
    return flip([(x, y)])[0], flip([(ARROW_M * math.cos(t), ARROW_M * math.sin(t))])[0]


def styles() -> dict[str, rr.AsComponents]:
    """Static styling of the per-decision entities (their data goes out as columns)."""
    return {
        P.ROBOT: rr.Arrows2D.from_fields(radii=0.025, colors=ROBOT_RGB),
        P.ODOMETRY: rr.Arrows2D.from_fields(radii=0.02, colors=ODOMETRY_RGB),
        P.PATH: rr.LineStrips2D.from_fields(radii=0.015, colors=PATH_RGB),
        P.GRAPH: rr.GraphEdges.from_fields(graph_type="directed"),
    }


def past_paths(paths: list[list[tuple[float, float]]]) -> rr.LineStrips2D:
    return rr.LineStrips2D([flip(p) for p in paths], radii=0.01, colors=PAST_RGBA)


GraphKey = tuple[tuple[tuple[int, tuple[int, ...]], ...], int | None]


GRAPH_UNITS_PER_M = 100.0


def graph_key(wg: WorldGraphL) -> GraphKey:
    """What decides whether the graph must be re-logged: its nodes, arcs and current node."""
    return (tuple((nid, tuple(a.target for a in node.arcs.values()))
                  for nid, node in wg.nodes.items()), wg.current)


def graph_row(wg: WorldGraphL) -> dict:
    """The world graph laid out at the nodes' mean odometric positions, current node larger."""
    ids = list(wg.nodes)
    current = np.array([i == wg.current for i in ids], dtype=bool)
    # The graph view draws nodes and labels at a fixed size in scene units: lay the nodes out
    # in centimetres so that nodes half a metre apart do not pile up under one label.
    positions = (GRAPH_UNITS_PER_M * flip([wg.nodes[i].position for i in ids]) if ids
                 else np.zeros((0, 2), np.float32))
    colors = np.where(current[:, None], CURRENT_RGB, NODE_RGB).astype(np.uint8).reshape(-1, 3)
    edges = [(str(nid), str(arc.target)) for nid, node in wg.nodes.items()
             for arc in node.arcs.values() if arc.target in wg.nodes]
    return {"ids": [str(i) for i in ids], "labels": [f"n{i}" for i in ids],
            "positions": positions, "colors": colors,
            "radii": np.where(current, 9.0, 5.0).astype(np.float32), "edges": edges}
