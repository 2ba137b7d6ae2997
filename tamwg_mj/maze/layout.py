"""A maze as data: free-space regions, named places, the links between them, and its walls.

Frame: x east, y north, metres; headings in degrees counter-clockwise from +x (north = 90).

- A **region** is a convex polygon of free space with a name and a kind: ``arm`` (a corridor
  that ends in a dead end), ``corridor`` (links two decision places), ``junction``,
  ``platform`` (a radial maze's centre) or ``bend``.
- A **place** is a named point: ``end`` (a dead end: an arm's end, where food or a start can
  be; it faces out of the dead end), ``junction``, ``platform`` or ``bend``.
- A **link** is a corridor stretch between two places; ``expected_wg_nodes`` counts on them.

The walls are the boundary of the union of the regions (``polygons.union_walls``). Nothing
else in the project knows what "left" or "junction" means: it asks the maze.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from perception.compass import turn_index
from tamwg_mj.maze.polygons import Polygon, inside_closed, point_segment_distance, union_walls

PLACE_KINDS = ("end", "junction", "platform", "bend")
REGION_KINDS = ("arm", "corridor", "junction", "platform", "bend")


@dataclass(frozen=True)
class Place:
    """A named point of the maze."""

    name: str
    kind: str                         # one of PLACE_KINDS
    x: float
    y: float
    heading_deg: float | None = None  # ends: the direction out of the dead end
    arm: str | None = None            # ends: the arm they close

    @property
    def pose(self) -> tuple[float, float, float]:
        return (self.x, self.y, 0.0 if self.heading_deg is None else self.heading_deg)


@dataclass(frozen=True)
class Region:
    """A convex piece of free space (CCW polygon)."""

    name: str
    kind: str                         # one of REGION_KINDS
    polygon: Polygon


@dataclass(frozen=True)
class Link:
    """A straight corridor stretch between two places (centre line a -> b)."""

    a: str
    b: str
    region: str                       # the region it runs through


@dataclass(frozen=True)
class Maze:
    """The free space, its places and its walls."""

    kind: str                         # preset name, or "text"
    corridor_width: float
    regions: tuple[Region, ...]
    places: tuple[Place, ...]
    links: tuple[Link, ...]
    start: str                        # the default start place
    walls: np.ndarray = field(init=False, compare=False, repr=False)
    # Precomputed wall segments may be handed in (text layouts build them from grid sides).
    given_walls: np.ndarray | None = field(default=None, compare=False, repr=False)
    # Named points where a block may stand (text layouts: the digits), (mark, x, y).
    marks: tuple[tuple[str, float, float], ...] = ()

    def __post_init__(self) -> None:
        walls = self.given_walls if self.given_walls is not None else \
            union_walls([r.polygon for r in self.regions])
        walls = np.asarray(walls, dtype=float).reshape(-1, 4)
        walls.setflags(write=False)
        object.__setattr__(self, "walls", walls)
        xs = [p[0] for r in self.regions for p in r.polygon]
        ys = [p[1] for r in self.regions for p in r.polygon]
        object.__setattr__(self, "_bounds", (min(xs), max(xs), min(ys), max(ys)))
        boxes = []
        for r in self.regions:
            px, py = [p[0] for p in r.polygon], [p[1] for p in r.polygon]
            boxes.append((min(px), max(px), min(py), max(py)))
        object.__setattr__(self, "_boxes", boxes)

    # --- places ------------------------------------------------------------------------------
    def place(self, name: str) -> Place:
        for p in self.places:
            if p.name == name:
                return p
        raise KeyError(name)

    @property
    def place_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.places)

    @property
    def ends(self) -> tuple[Place, ...]:
        return tuple(p for p in self.places if p.kind == "end")

    @property
    def arms(self) -> tuple[str, ...]:
        """Names of the arms (regions of kind arm), in region order, each once."""
        seen: list[str] = []
        for r in self.regions:
            if r.kind == "arm" and r.name not in seen:
                seen.append(r.name)
        return tuple(seen)

    # --- where is a point --------------------------------------------------------------------
    def region_at(self, x: float, y: float) -> Region | None:
        """The first region containing (x, y) (edges included), or None outside the maze."""
        for r, (x0, x1, y0, y1) in zip(self.regions, self._boxes):
            if x0 - 1e-9 <= x <= x1 + 1e-9 and y0 - 1e-9 <= y <= y1 + 1e-9 \
                    and inside_closed(r.polygon, x, y):
                return r
        return None

    def arm_at(self, x: float, y: float) -> str | None:
        """The arm containing (x, y), or None (junctions, corridors, outside)."""
        r = self.region_at(x, y)
        return r.name if r is not None and r.kind == "arm" else None

    def in_free_space(self, x: float, y: float) -> bool:
        return self.region_at(x, y) is not None

    def wall_distance(self, x: float, y: float) -> float:
        """Distance from (x, y) to the nearest wall face."""
        return float(point_segment_distance(self.walls, x, y).min())

    def inside(self, x: float, y: float, margin: float = 0.0) -> bool:
        """Is (x, y) in the free space, at least ``margin`` from every wall face?

        A negative margin grows the maze: ``inside(x, y, -r)`` is true within r of it.
        """
        if margin >= 0:
            return self.in_free_space(x, y) and self.wall_distance(x, y) >= margin
        return self.in_free_space(x, y) or self.wall_distance(x, y) <= -margin

    @property
    def wall_directions_deg(self) -> tuple[float, ...]:
        """The directions the walls run in (degrees mod 180, multiples of 45): x = const
        lines (90) first, then y = const (0), then the diagonals."""
        found = set()
        for x0, y0, x1, y1 in self.walls:
            d = math.degrees(math.atan2(y1 - y0, x1 - x0)) % 180.0
            found.add(float(turn_index(d) * 45 % 180))
        return tuple(d for d in (90.0, 0.0, 45.0, 135.0) if d in found)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """Bounding box of the free space (xmin, xmax, ymin, ymax)."""
        return self._bounds  # type: ignore[attr-defined]

    def nearest_end(self, x: float, y: float, within: float) -> Place | None:
        """The end place nearest (x, y), if one lies within ``within`` metres."""
        best = min(self.ends, key=lambda p: math.hypot(p.x - x, p.y - y), default=None)
        if best is None or math.hypot(best.x - x, best.y - y) > within:
            return None
        return best
