"""Plane geometry of the free space: convex polygons, their union's boundary as wall segments.

A maze's free space is a union of convex polygons (corridor rectangles, junction squares, a
platform). Its walls are the parts of the polygons' edges that no other polygon covers,
oriented with the free space on their left, merged where collinear and chained into loops.
Coordinates are rounded to ``ROUND`` decimals so that shared corners match exactly.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

Point = tuple[float, float]
Polygon = tuple[Point, ...]

ROUND = 9          # decimals of every vertex (1 nm): shared corners compare equal
EPS = 1e-7         # geometric tolerance (m)


def rp(x: float, y: float) -> Point:
    """A rounded point (and no negative zero)."""
    return (round(float(x), ROUND) + 0.0, round(float(y), ROUND) + 0.0)


def rectangle(a: Point, b: Point, width: float, extend: tuple[float, float] = (0.0, 0.0)
              ) -> Polygon:
    """The CCW rectangle of ``width`` around the segment a -> b, its ends pushed out by
    ``extend`` (at a, at b)."""
    ux, uy = b[0] - a[0], b[1] - a[1]
    n = math.hypot(ux, uy)
    ux, uy = ux / n, uy / n
    nx, ny = -uy * width / 2, ux * width / 2
    a0 = (a[0] - ux * extend[0], a[1] - uy * extend[0])
    b1 = (b[0] + ux * extend[1], b[1] + uy * extend[1])
    return (rp(a0[0] - nx, a0[1] - ny), rp(b1[0] - nx, b1[1] - ny),
            rp(b1[0] + nx, b1[1] + ny), rp(a0[0] + nx, a0[1] + ny))


def box(x0: float, x1: float, y0: float, y1: float) -> Polygon:
    """The CCW axis-aligned rectangle [x0, x1] x [y0, y1]."""
    return (rp(x0, y0), rp(x1, y0), rp(x1, y1), rp(x0, y1))


def regular_polygon(cx: float, cy: float, apothem: float, sides: int, first_normal_deg: float
                    ) -> Polygon:
    """A CCW regular polygon whose first edge faces ``first_normal_deg``."""
    r = apothem / math.cos(math.pi / sides)
    out = []
    for k in range(sides):
        a = math.radians(first_normal_deg) + (k - 0.5) * 2 * math.pi / sides
        out.append(rp(cx + r * math.cos(a), cy + r * math.sin(a)))
    return tuple(out)


def _cross(ax: float, ay: float, bx: float, by: float) -> float:
    return ax * by - ay * bx


def strictly_inside(poly: Polygon, x: float, y: float, eps: float = EPS) -> bool:
    """Is (x, y) inside the convex CCW polygon, more than ``eps`` from its edges?"""
    n = len(poly)
    for i in range(n):
        (ax, ay), (bx, by) = poly[i], poly[(i + 1) % n]
        length = math.hypot(bx - ax, by - ay)
        if _cross(bx - ax, by - ay, x - ax, y - ay) <= eps * length:
            return False
    return True


def inside_closed(poly: Polygon, x: float, y: float, eps: float = EPS) -> bool:
    """Is (x, y) inside the convex CCW polygon or within ``eps`` of it?"""
    n = len(poly)
    for i in range(n):
        (ax, ay), (bx, by) = poly[i], poly[(i + 1) % n]
        length = math.hypot(bx - ax, by - ay)
        if _cross(bx - ax, by - ay, x - ax, y - ay) < -eps * length:
            return False
    return True


def _split_params(a: Point, b: Point, others: Sequence[Polygon]) -> list[float]:
    """Parameters in (0, 1) where edge a -> b meets another polygon's edges or corners."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    ts: list[float] = []
    for poly in others:
        n = len(poly)
        for i in range(n):
            c, d = poly[i], poly[(i + 1) % n]
            ex, ey = d[0] - c[0], d[1] - c[1]
            denom = _cross(dx, dy, ex, ey)
            if abs(denom) > 1e-12:
                t = _cross(c[0] - a[0], c[1] - a[1], ex, ey) / denom
                u = _cross(c[0] - a[0], c[1] - a[1], dx, dy) / denom
                if -1e-12 <= u <= 1 + 1e-12:
                    ts.append(t)
            # Corners lying on the edge (covers collinear overlaps).
            for p in (c, d):
                off = abs(_cross(dx, dy, p[0] - a[0], p[1] - a[1])) / math.sqrt(length2)
                if off <= EPS:
                    ts.append(((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2)
    return sorted(t for t in ts if EPS < t * math.sqrt(length2) < math.sqrt(length2) - EPS)


def boundary_pieces(polys: Sequence[Polygon]) -> list[tuple[Point, Point]]:
    """The uncovered pieces of every polygon edge, free space on their left."""
    pieces = []
    for i, poly in enumerate(polys):
        others = [p for j, p in enumerate(polys) if j != i]
        n = len(poly)
        for k in range(n):
            a, b = poly[k], poly[(k + 1) % n]
            ts = [0.0] + _split_params(a, b, others) + [1.0]
            pts = [rp(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])) for t in ts]
            pts[0], pts[-1] = a, b
            length = math.hypot(b[0] - a[0], b[1] - a[1])
            nx, ny = (b[1] - a[1]) / length, -(b[0] - a[0]) / length   # outward (right side)
            for p, q in zip(pts, pts[1:]):
                if p == q:
                    continue
                mx, my = (p[0] + q[0]) / 2 + nx * 10 * EPS, (p[1] + q[1]) / 2 + ny * 10 * EPS
                # Just outside the piece: covered by some polygon means it is no wall.
                if not any(strictly_inside(o, mx, my, 0.0) for o in polys):
                    pieces.append((p, q))
    return pieces


def merge_collinear(pieces: Sequence[tuple[Point, Point]]) -> list[tuple[Point, Point]]:
    """Merge pieces on one line with one orientation (overlapping or touching) into one."""
    groups: dict[tuple[float, float, float], list[tuple[float, float, Point, Point]]] = {}
    for a, b in pieces:
        ang = math.atan2(b[1] - a[1], b[0] - a[0])
        ux, uy = math.cos(ang), math.sin(ang)
        offset = _cross(ux, uy, a[0], a[1])
        key = (round(ang, 6) + 0.0, round(offset, 6) + 0.0, 0.0)
        ta, tb = a[0] * ux + a[1] * uy, b[0] * ux + b[1] * uy
        groups.setdefault(key, []).append((ta, tb, a, b))
    merged = []
    for items in groups.values():
        items.sort(key=lambda it: it[0])
        cur = list(items[0])
        for ta, tb, a, b in items[1:]:
            if ta <= cur[1] + EPS:
                if tb > cur[1]:
                    cur[1], cur[3] = tb, b
            else:
                merged.append((cur[2], cur[3]))
                cur = [ta, tb, a, b]
        merged.append((cur[2], cur[3]))
    return merged


def chain_loops(segments: Sequence[tuple[Point, Point]]) -> list[list[tuple[Point, Point]]]:
    """Order segments into closed loops; each loop starts at its lowest (then leftmost)
    corner, and loops are ordered by that corner."""
    by_start: dict[Point, list[tuple[Point, Point]]] = {}
    for s in segments:
        by_start.setdefault(s[0], []).append(s)
    unused = set(segments)
    loops = []
    while unused:
        first = min(unused, key=lambda s: (s[0][1], s[0][0], s[1][1], s[1][0]))
        loop, seg = [], first
        while seg in unused:
            unused.discard(seg)
            loop.append(seg)
            nxt = [s for s in by_start.get(seg[1], []) if s in unused]
            if not nxt:
                break
            seg = nxt[0]
        loops.append(loop)
    loops.sort(key=lambda lp: (lp[0][0][1], lp[0][0][0]))
    return loops


def union_walls(polys: Sequence[Polygon]) -> np.ndarray:
    """The walls of the union of convex CCW polygons, shape (S, 4): x0, y0, x1, y1."""
    loops = chain_loops(merge_collinear(boundary_pieces(polys)))
    rows = [(a[0], a[1], b[0], b[1]) for loop in loops for a, b in loop]
    return np.asarray(rows, dtype=float).reshape(-1, 4)


def point_segment_distance(segments: np.ndarray, x: float, y: float) -> np.ndarray:
    """Distance from (x, y) to each segment (S, 4)."""
    x0, y0, x1, y1 = (segments[:, k] for k in range(4))
    dx, dy = x1 - x0, y1 - y0
    length2 = np.maximum(dx * dx + dy * dy, 1e-18)
    t = np.clip(((x - x0) * dx + (y - y0) * dy) / length2, 0.0, 1.0)
    return np.hypot(x0 + t * dx - x, y0 + t * dy - y)

