"""The experimenter's record of a trial on a maze with loops: the named places the rat
stood at, in order, where it met a block, and which route (``[[maze.routes]]``) it took.

A route is taken when the rat goes from the route's choice place straight to its next place
(two places in a row of the record). ``route`` is the first route of a trial; after a block,
``route_after_block`` is the first route taken after the rat first met a block, its choice
of detour.
"""

from __future__ import annotations

import math
from typing import Sequence

from tamwg_mj.maze import Maze
from tamwg_mj.maze.blocks import Block

BLOCK_MARK = "block:"      # a record entry where the rat met a block: "block:A"
NONE = "none"
# The rat has met a block when it stands within this many corridor widths of its middle: it
# stops 0.25 m short of the face it meets (0.27 m from the middle in a 0.5 m corridor), and a
# place a cell away (0.5 m) has not met it.
MEET_WIDTHS = 0.75


def place_at(layout: Maze, x: float, y: float) -> str | None:
    """The named place the rat stands at: the nearest within half a corridor width."""
    best, dist = None, layout.corridor_width / 2
    for p in layout.places:
        d = math.hypot(p.x - x, p.y - y)
        if d <= dist:
            best, dist = p.name, d
    return best


def block_met(blocks: Sequence[Block], x: float, y: float, width: float) -> str | None:
    """The set block the rat stands before (within MEET_WIDTHS of its middle), if any."""
    for b in blocks:
        if math.hypot(b.x - x, b.y - y) <= MEET_WIDTHS * width:
            return b.name
    return None


def route_steps(places: Sequence[str], routes: Sequence[tuple[str, tuple[str, ...]]]
                ) -> list[tuple[int, str]]:
    """(index of the choice place in ``places``, route name) for every route taken, in order."""
    by_pair = {tuple(via): name for name, via in routes}
    return [(i, by_pair[(a, b)]) for i, (a, b) in enumerate(zip(places, places[1:]))
            if (a, b) in by_pair]


def first_route(places: Sequence[str], routes: Sequence[tuple[str, tuple[str, ...]]]) -> str:
    """The first route the rat took, or "none"."""
    steps = route_steps(places, routes)
    return steps[0][1] if steps else NONE


def route_after_block(places: Sequence[str], routes: Sequence[tuple[str, tuple[str, ...]]]
                      ) -> str:
    """The first route taken after the rat first met a block, or "none" (no block met, or
    no route taken after it)."""
    met = next((i for i, p in enumerate(places) if p.startswith(BLOCK_MARK)), None)
    if met is None:
        return NONE
    return next((name for i, name in route_steps(places, routes) if i > met), NONE)


class PlaceLog:
    """The places and blocks of one trial, entry by entry, a repeat of the last one dropped."""

    def __init__(self, layout: Maze, blocks: Sequence[Block]) -> None:
        self.layout, self.blocks = layout, tuple(blocks)
        self.entries: list[str] = []

    def _add(self, entry: str | None) -> None:
        if entry is not None and (not self.entries or self.entries[-1] != entry):
            self.entries.append(entry)

    def at(self, x: float, y: float) -> None:
        """The rat decides at (x, y) (its true position)."""
        self._add(place_at(self.layout, x, y))
        met = block_met(self.blocks, x, y, self.layout.corridor_width)
        self._add(None if met is None else BLOCK_MARK + met)
