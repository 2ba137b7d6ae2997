"""A maze from a text grid, labmaze style: one character per square cell of corridor width.

    #########
    #L.....R#        '#' or '*': wall      '.' or ' ': floor
    ####.####        a letter: a floor cell holding a named place
    ####1####        a digit: a corridor cell where a block may stand ([[maze.blocks]])
    ####S####

Row 0 is the north edge; the cell in row r, column c has its centre at
(c * w + w/2, (rows - 1 - r) * w + w/2), so the grid's south-west corner sits at (0, 0).
Corridors are one cell wide (an open 2 x 2 block is refused). A floor cell with one floor
neighbour is a dead end (an ``end`` place), three or four make a ``junction``, two at a
right angle a ``bend``. The arm of a dead end is its corridor up to the nearest junction.
Places are named by their letter (or by ``names``), unnamed ones by their cell
(``end_r3c4``).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from tamwg_mj.errors import ConfigError
from tamwg_mj.maze.layout import Link, Maze, Place, Region
from tamwg_mj.maze.polygons import box, chain_loops, merge_collinear, rp

WALL_CHARS = "#*"
FLOOR_CHARS = ". "
DIGITS = "0123456789"     # block marks: floor cells named for [[maze.blocks]] at = "1"
Cell = tuple[int, int]
# (dr, dc) of the four neighbours and the heading (deg) of a move to each.
STEPS = ((-1, 0, 90.0), (0, 1, 0.0), (1, 0, 270.0), (0, -1, 180.0))


def parse_grid(layout: str) -> list[str]:
    """The layout's rows: blank leading/trailing lines dropped, short rows padded with walls."""
    lines = [line.rstrip("\n") for line in layout.splitlines()]
    while lines and not lines[0].strip():
        lines.pop(0)
    while lines and not lines[-1].strip():
        lines.pop()
    if not lines:
        raise ConfigError("layout", "is empty: give rows of '#' (wall), '.' (floor) and "
                          "letters (named places)")
    width = max(len(line) for line in lines)
    rows = [line.ljust(width, "#") for line in lines]
    for r, row in enumerate(rows):
        for c, ch in enumerate(row):
            if not (ch in WALL_CHARS or ch in FLOOR_CHARS or ch.isalpha() or ch in DIGITS):
                raise ConfigError("layout", f"row {r + 1}, column {c + 1}: unknown character "
                                  f"{ch!r}; use '#' for walls, '.' for floor, letters for "
                                  "places, digits for block marks")
    return rows


def text_maze(layout: str, cell: float, names: Mapping[str, str] | None = None,
              start: str = "S") -> Maze:
    """Build a Maze from a text layout with square cells of side ``cell`` metres."""
    rows = parse_grid(layout)
    n_rows = len(rows)
    floor = {(r, c) for r, row in enumerate(rows) for c, ch in enumerate(row)
             if ch not in WALL_CHARS}
    if not floor:
        raise ConfigError("layout", "has no floor cells")
    labels = {(r, c): rows[r][c] for r, c in floor if rows[r][c].isalpha()}
    digits = {(r, c): rows[r][c] for r, c in floor if rows[r][c] in DIGITS}
    seen_letters: dict[str, Cell] = {}
    for cell_rc, ch in sorted(labels.items()) + sorted(digits.items()):
        if ch in seen_letters:
            raise ConfigError("layout", f"{ch!r} marks two cells (row {seen_letters[ch][0] + 1} "
                              f"and row {cell_rc[0] + 1}); each letter or digit marks one cell")
        seen_letters[ch] = cell_rc
    for r, c in floor:
        if {(r, c), (r + 1, c), (r, c + 1), (r + 1, c + 1)} <= floor:
            raise ConfigError("layout", f"an open 2 x 2 area at rows {r + 1}-{r + 2}, columns "
                              f"{c + 1}-{c + 2}: corridors must be one cell wide")
    names = dict(names or {})
    for letter in names:
        if letter not in seen_letters:
            raise ConfigError("names", f"letter {letter!r} is not in the layout")

    def centre(rc: Cell) -> tuple[float, float]:
        return (rc[1] * cell + cell / 2, (n_rows - 1 - rc[0]) * cell + cell / 2)

    def nbrs(rc: Cell) -> list[tuple[Cell, float]]:
        return [((rc[0] + dr, rc[1] + dc), hd) for dr, dc, hd in STEPS
                if (rc[0] + dr, rc[1] + dc) in floor]

    def kind(rc: Cell) -> str | None:
        ns = nbrs(rc)
        if len(ns) == 1:
            return "end"
        if len(ns) >= 3:
            return "junction"
        if len(ns) == 2 and (ns[0][1] - ns[1][1]) % 180 != 0:
            return "bend"
        if not ns:
            return "end"       # an isolated cell: refused as unreachable by the checks
        return None

    place_of: dict[Cell, Place] = {}
    for rc in sorted(floor):
        k = kind(rc)
        label = labels.get(rc)
        if k is None and label is None:
            continue
        name = names.get(label, label) if label else f"{k}_r{rc[0] + 1}c{rc[1] + 1}"
        heading = nbrs(rc)[0][1] if k == "end" and nbrs(rc) else None
        place_of[rc] = Place(name, k if k else "corridor", *rp(*centre(rc)),
                             heading_deg=heading)
    # A letter on a straight corridor cell names a point, not a decision place: refuse it
    # rather than invent a place kind the model has no rule for.
    for rc, p in place_of.items():
        if p.kind == "corridor":
            raise ConfigError("layout", f"place {p.name!r} (row {rc[0] + 1}, column {rc[1] + 1}) "
                              "is on a straight corridor; put letters on dead ends, junctions "
                              "or bends")
    for rc, ch in sorted(digits.items()):
        if kind(rc) is not None:
            raise ConfigError("layout", f"block mark {ch!r} (row {rc[0] + 1}, column "
                              f"{rc[1] + 1}) is on a {kind(rc)}; put block marks on straight "
                              "corridor cells")
    marks = tuple((ch, *rp(*centre(rc))) for rc, ch in sorted(digits.items(), key=lambda i: i[1]))
    arm_of = _arms(floor, place_of, nbrs)
    places = []
    for rc in sorted(place_of):
        p = place_of[rc]
        places.append(Place(p.name, p.kind, p.x, p.y, p.heading_deg,
                            arm=arm_of.get(rc) if p.kind == "end" else None))
    region_name = {rc: arm_of.get(rc) for rc in floor}
    regions = []
    for rc in sorted(floor):
        x, y = centre(rc)
        p = place_of.get(rc)
        if region_name.get(rc):
            name, k = region_name[rc], "arm"
        elif p is not None:
            name, k = p.name, p.kind
        else:
            name, k = f"corridor_r{rc[0] + 1}c{rc[1] + 1}", "corridor"
        regions.append(Region(name, k, box(x - cell / 2, x + cell / 2, y - cell / 2, y + cell / 2)))
    links = _links(floor, place_of, nbrs, region_name)
    start_name = names.get(start, start)
    walls = _grid_walls(floor, centre, cell)
    return Maze("text", cell, tuple(regions), tuple(places), tuple(links), start=start_name,
                given_walls=walls, marks=marks)


def _arms(floor, place_of, nbrs) -> dict[Cell, str]:
    """Cell -> arm name for every cell between a dead end and its nearest junction."""
    arm_of: dict[Cell, str] = {}
    for rc, p in place_of.items():
        if p.kind != "end":
            continue
        prev, cur = None, rc
        while True:
            arm_of[cur] = p.name
            nxt = [n for n, _ in nbrs(cur) if n != prev]
            if len(nxt) != 1 or (place_of.get(nxt[0]) is not None
                                 and place_of[nxt[0]].kind in ("junction", "end")):
                break
            prev, cur = cur, nxt[0]
    return arm_of


def _links(floor, place_of, nbrs, region_name) -> list[Link]:
    """One link per corridor stretch between two places (walked along the grid)."""
    links, done = [], set()
    for rc, p in place_of.items():
        for first, _ in nbrs(rc):
            prev, cur = rc, first
            while cur not in place_of:
                nxt = [n for n, _ in nbrs(cur) if n != prev]
                prev, cur = cur, nxt[0]
            key = frozenset((rc, cur, first, prev))
            if key in done:
                continue
            done.add(key)
            region = region_name.get(first) or f"corridor_r{first[0] + 1}c{first[1] + 1}"
            if first == cur:        # two places side by side: no stretch between them
                region = ""
            links.append(Link(p.name, place_of[cur].name, region))
    return links


def _grid_walls(floor, centre, cell: float) -> np.ndarray:
    """Wall faces: every floor cell side that borders a wall cell, merged and chained."""
    pieces = []
    for rc in floor:
        x, y = centre(rc)
        x0, x1, y0, y1 = x - cell / 2, x + cell / 2, y - cell / 2, y + cell / 2
        r, c = rc
        if (r + 1, c) not in floor:      # south side, free space to the north: west -> east
            pieces.append((rp(x0, y0), rp(x1, y0)))
        if (r, c + 1) not in floor:      # east side
            pieces.append((rp(x1, y0), rp(x1, y1)))
        if (r - 1, c) not in floor:      # north side
            pieces.append((rp(x1, y1), rp(x0, y1)))
        if (r, c - 1) not in floor:      # west side
            pieces.append((rp(x0, y1), rp(x0, y0)))
    loops = chain_loops(merge_collinear(pieces))
    rows = [(a[0], a[1], b[0], b[1]) for loop in loops for a, b in loop]
    return np.asarray(rows, dtype=float).reshape(-1, 4)
