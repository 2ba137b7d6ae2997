"""What a maze must satisfy before anything runs in it, and what it predicts of the map.

Each check raises ``ConfigError`` naming the key and the fix, so a bad layout is refused in
one line like every other bad config.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from functools import lru_cache

import numpy as np

from perception.compass import turn_index
from tamwg_mj.errors import ConfigError
from tamwg_mj.maze.layout import Maze
from tamwg_mj.maze.polygons import inside_closed
from tamwg_mj.maze.rays import open_directions_along

SAMPLE_STEP_M = 0.02      # centre-line sampling when counting corridor places
MIN_STRETCH_M = 0.06      # a corridor place must be at least this long to count


def check_reachable(maze: Maze, start_xy: tuple[float, float]) -> None:
    """Every region must be reachable from the start through the free space."""
    regions = maze.regions
    n = len(regions)
    touching = _touching(maze)
    first = next((i for i, r in enumerate(regions) if inside_closed(r.polygon, *start_xy)), None)
    if first is None:
        raise ConfigError("start", f"({start_xy[0]:.3f}, {start_xy[1]:.3f}) is not in the maze")
    seen, todo = {first}, [first]
    while todo:
        i = todo.pop()
        for j in range(n):
            if touching[i][j] and j not in seen:
                seen.add(j)
                todo.append(j)
    for i, r in enumerate(regions):
        if i not in seen:
            raise ConfigError("layout", f"'{r.name}' cannot be reached from the start; join it "
                              "to the rest of the maze or remove it")


@lru_cache(maxsize=32)
def _touching(maze: Maze) -> list[list[bool]]:
    """Which regions share an opening, pair by pair (once per maze: a config checks every
    phase's start against it, and a text layout has a region per cell)."""
    regions = maze.regions
    n = len(regions)
    touching = [[False] * n for _ in range(n)]
    for i in range(n):
        for j in range(i + 1, n):
            touching[i][j] = touching[j][i] = _share_opening(regions[i].polygon,
                                                             regions[j].polygon,
                                                             maze.corridor_width)
    return touching


def _share_opening(p, q, width: float) -> bool:
    """Do two convex polygons overlap or share an edge piece a robot could pass through
    (at least half a corridor width)?"""
    eps = 1e-6       # polygons whose boxes do not meet share nothing
    if min(a[0] for a in p) > max(b[0] for b in q) + eps or \
            min(b[0] for b in q) > max(a[0] for a in p) + eps or \
            min(a[1] for a in p) > max(b[1] for b in q) + eps or \
            min(b[1] for b in q) > max(a[1] for a in p) + eps:
        return False
    pts = []
    for poly, other in ((p, q), (q, p)):
        n = len(poly)
        for k in range(n):
            a, b = poly[k], poly[(k + 1) % n]
            for t in np.linspace(0.0, 1.0, 21):
                x, y = a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])
                if inside_closed(other, x, y, eps=1e-6):
                    pts.append((x, y))
    if len(pts) < 2:
        return False
    xs, ys = [pt[0] for pt in pts], [pt[1] for pt in pts]
    return math.hypot(max(xs) - min(xs), max(ys) - min(ys)) >= width / 2 - 1e-6


def check_places(maze: Maze, names: Iterable[str], key: str, *, ends_only: bool) -> None:
    """Each name must be a place of the maze (an arm end when ``ends_only``)."""
    known = maze.place_names
    for name in names:
        if name not in known:
            raise ConfigError(key, f"unknown place {name!r}; this maze's places: "
                              f"{', '.join(known)}")
        if ends_only and maze.place(name).kind != "end":
            ends = ", ".join(p.name for p in maze.ends)
            raise ConfigError(key, f"place {name!r} is a {maze.place(name).kind}, not an arm "
                              f"end; use one of: {ends}")


def expected_wg_nodes(maze: Maze, half_width: float, depths: np.ndarray) -> int:
    """World-graph nodes the paper's rule gives after full exploration: one per place (dead
    end, junction, platform, bend) and one per corridor stretch between places on which the
    rat perceives nothing but the corridor (both ways along it open, nothing else)."""
    count = len(maze.places)
    for link in maze.links:
        if link.region and corridor_stretch_m(maze, link.a, link.b, half_width, depths) \
                >= MIN_STRETCH_M:
            count += 1
    return count


def corridor_stretch_m(maze: Maze, a: str, b: str, half_width: float, depths: np.ndarray
                       ) -> float:
    """Length of the longest run of the centre line a -> b where only the two directions
    along it are open (``depths``: the free depth of each direction relative to the move)."""
    pa, pb = maze.place(a), maze.place(b)
    length = math.hypot(pb.x - pa.x, pb.y - pa.y)
    if length < 1e-9:
        return 0.0
    ux, uy = (pb.x - pa.x) / length, (pb.y - pa.y) / length
    along = turn_index(math.degrees(math.atan2(uy, ux)))
    corridor = (1 << along) | (1 << ((along + 4) % 8))
    best = run = 0.0
    s = np.arange(0.0, length + 1e-9, SAMPLE_STEP_M)
    masks = open_directions_along(maze.walls, pa.x + s * ux, pa.y + s * uy, half_width,
                                  depths, along)
    for mask in masks:
        if mask == corridor:
            run += SAMPLE_STEP_M
            best = max(best, run)
        else:
            run = 0.0
    return best
