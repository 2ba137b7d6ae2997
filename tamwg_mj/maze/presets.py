"""Preset mazes from a few parameters: ``t``, ``plus``, ``multiple_t`` and ``radial``.

Every preset puts its start arm along x = 0 with its closed end at y = 0 and the start facing
north, so the same room (posts) fits each. An arm's length runs from the edge of its junction
(or platform) to the inner face of its end wall; an end place is the centre of the arm's last
corridor-width square.
"""

from __future__ import annotations

import math

from perception.compass import COMPASS
from tamwg_mj.errors import ConfigError
from tamwg_mj.maze.layout import Link, Maze, Place, Region
from tamwg_mj.maze.polygons import box, rectangle, regular_polygon, rp


def t_maze(corridor_width: float, base_length: float, arm_length: float) -> Maze:
    """A T: the base runs north from the start to the junction, the arms go west (left, seen
    from the start) and east (right)."""
    w, h = corridor_width, corridor_width / 2
    lb = base_length
    e = corridor_width / 2 + arm_length
    jy = lb + h
    regions = (
        Region("base", "arm", box(-h, h, 0.0, lb)),
        Region("junction", "junction", box(-h, h, lb, lb + w)),
        Region("left", "arm", box(-e, -h, lb, lb + w)),
        Region("right", "arm", box(h, e, lb, lb + w)),
    )
    places = (
        Place("base", "end", *rp(0.0, h), heading_deg=90.0, arm="base"),
        Place("junction", "junction", *rp(0.0, jy)),
        Place("left", "end", *rp(-(e - h), jy), heading_deg=0.0, arm="left"),
        Place("right", "end", *rp(e - h, jy), heading_deg=180.0, arm="right"),
    )
    links = (Link("base", "junction", "base"), Link("junction", "left", "left"),
             Link("junction", "right", "right"))
    return Maze("t", w, regions, places, links, start="base")


PLUS_ARMS = ("north", "east", "south", "west")


def plus_maze(corridor_width: float, arm_length: float, closed: tuple[str, ...] = ()) -> Maze:
    """A cross: four arms (north, east, south, west) from a square junction ("centre");
    ``closed`` arms are walled off at the centre (Packard's T of a cross). The start is the
    south arm, or the first open one of north, east, west."""
    w, h = corridor_width, corridor_width / 2
    cy = arm_length + h
    e = h + arm_length          # centre to an end wall
    regions = [Region("centre", "junction", box(-h, h, cy - h, cy + h))]
    places = [Place("centre", "junction", *rp(0.0, cy))]
    links = []
    for name, (dx, dy) in (("north", (0, 1)), ("east", (1, 0)), ("south", (0, -1)),
                           ("west", (-1, 0))):
        if name in closed:
            continue
        a = (dx * h, cy + dy * h)
        b = (dx * e, cy + dy * e)
        regions.append(Region(name, "arm", rectangle(a, b, w)))
        end = (dx * (e - h), cy + dy * (e - h))
        places.append(Place(name, "end", *rp(*end), heading_deg=_heading(-dx, -dy), arm=name))
        links.append(Link("centre", name, name))
    start = next(a for a in ("south", "north", "east", "west") if a not in closed)
    return Maze("plus", w, tuple(regions), tuple(places), tuple(links), start=start)


def _heading(dx: float, dy: float) -> float:
    return math.degrees(math.atan2(dy, dx)) % 360.0


def multiple_t(corridor_width: float, base_length: float, arm_length: float,
               junctions: int) -> Maze:
    """``junctions`` T units in a row (a latent-learning maze): at junction k one arm is a
    dead end (``cul<k>``), the other leads on, round a bend and up a stem of ``base_length``,
    to junction k + 1; the last junction's leading arm ends at the ``goal``. The leading side
    alternates, east first."""
    w, h = corridor_width, corridor_width / 2
    regions, places, links = [], [], []
    x, y0 = 0.0, 0.0                   # the current stem's axis and closed (south) end
    places.append(Place("start", "end", *rp(0.0, h), heading_deg=90.0, arm="start"))
    regions.append(Region("start", "arm", box(-h, h, 0.0, base_length)))
    prev = "start"
    for k in range(1, junctions + 1):
        jy = y0 + base_length + h
        jname = f"j{k}"
        regions.append(Region(jname, "junction", box(x - h, x + h, jy - h, jy + h)))
        places.append(Place(jname, "junction", *rp(x, jy)))
        links.append(Link(prev, jname, regions[-2].name))
        lead = 1.0 if k % 2 == 1 else -1.0          # east at odd junctions
        far = h + arm_length                        # junction centre to an arm's end wall
        cul = f"cul{k}"
        regions.append(Region(cul, "arm", _arm_box(x, jy, -lead, h, far)))
        places.append(Place(cul, "end", *rp(x - lead * (far - h), jy),
                            heading_deg=0.0 if lead > 0 else 180.0, arm=cul))
        links.append(Link(jname, cul, cul))
        if k == junctions:
            regions.append(Region("goal", "arm", _arm_box(x, jy, lead, h, far)))
            places.append(Place("goal", "end", *rp(x + lead * (far - h), jy),
                                heading_deg=180.0 if lead > 0 else 0.0, arm="goal"))
            links.append(Link(jname, "goal", "goal"))
            break
        # The leading arm runs to a bend, which turns north into the next stem.
        bx = x + lead * (far - h)
        lead_name, bend = f"lead{k}", f"b{k}"
        regions.append(Region(lead_name, "corridor", _arm_box(x, jy, lead, h, far - w)))
        regions.append(Region(bend, "bend", box(bx - h, bx + h, jy - h, jy + h)))
        places.append(Place(bend, "bend", *rp(bx, jy)))
        links.append(Link(jname, bend, lead_name))
        stem = f"stem{k + 1}"
        regions.append(Region(stem, "corridor", box(bx - h, bx + h, jy + h, jy + h + base_length)))
        x, y0, prev = bx, jy + h, bend
        # The next junction's link runs through this stem (appended with it above).
    return Maze("multiple_t", w, tuple(regions), tuple(places), tuple(links), start="start")


def _arm_box(x: float, y: float, side: float, h: float, far: float):
    """The arm from a junction centred at (x, y) towards ``side`` (+1 east, -1 west), from the
    junction's edge to ``far`` from its centre."""
    if side > 0:
        return box(x + h, x + far, y - h, y + h)
    return box(x - far, x - h, y - h, y + h)


RADIAL_ARMS = (2, 4, 8)


def radial_platform(corridor_width: float, wall_thickness: float) -> float:
    """The smallest octagonal platform (apothem, m) that keeps a wall of at least the wall
    thickness between neighbouring arms: its edges are w + 2 t + 2 cm long."""
    edge = corridor_width + 2 * wall_thickness + 0.02
    return edge / (2 * math.tan(math.pi / 8))


def radial_maze(corridor_width: float, arm_length: float, arms: int, platform_radius: float
                ) -> Maze:
    """``arms`` arms (2, 4 or 8, along the compass directions) from an octagonal centre
    platform of apothem ``platform_radius``; the south arm is the start."""
    if arms not in RADIAL_ARMS:
        raise ConfigError("arms", f"a radial maze has 2, 4 or 8 arms (along the model's eight "
                          f"directions), got {arms}")
    w = corridor_width
    a = platform_radius
    reach = a + arm_length                    # centre to an arm's end wall
    cy = reach                                # the south arm's end wall at y = 0
    regions = [Region("centre", "platform", regular_polygon(0.0, cy, a, 8, 0.0))]
    places = [Place("centre", "platform", *rp(0.0, cy))]
    links = []
    step = 8 // arms
    for k in range(6, 6 + 8, step):           # from south, counter-clockwise
        d = k % 8
        name = COMPASS[d]
        ux, uy = math.cos(d * math.pi / 4), math.sin(d * math.pi / 4)
        start = (ux * a / 2, cy + uy * a / 2)  # overlaps the platform: one free space
        end = (ux * reach, cy + uy * reach)
        regions.append(Region(name, "arm", rectangle(start, end, w)))
        mid = reach - w / 2
        places.append(Place(name, "end", *rp(ux * mid, cy + uy * mid),
                            heading_deg=(d * 45.0 + 180.0) % 360.0, arm=name))
        links.append(Link("centre", name, name))
    return Maze("radial", w, tuple(regions), tuple(places), tuple(links), start="south")
