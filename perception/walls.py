"""Straight walls between the rays of a sparse range fan: densified scan points.

A 64-ray fan leaves gaps of ~10 cm per metre between its points, and a wall corner poking into
a robot-wide band between two rays goes unseen (``geometry.ideal_openings`` counts it). The
maze's walls run along a few known directions (``wall_dirs_deg``, in the robot's snapped frame:
x = const and y = const for an axis-aligned maze, also the diagonals for a radial one), so once
the heading offset is known, scan points fall on lines along those directions, and:
- two adjacent points on one such line bound a piece of that wall: fill the chord;
- two adjacent points on lines of different directions meet at the lines' intersection
  when that corner lies inside the unobserved sector between the two rays and close to both:
  fill both legs. A corner candidate outside the sector would have been hit by a ray, and one
  far from either point is an occlusion edge (near wall, far wall behind), not a corner;
- at an occlusion edge the near wall is extended up to the far ray, which passed its end
  (unknown is not free: the wall may reach that far).
"""

from __future__ import annotations

import math

import numpy as np

LINE_TOL_M = 0.03        # points this close in x (or y) lie on one wall line (noise ~1 cm)
LINE_SLOPE = 0.3         # ... and the pair runs this close to parallel to that line
FILL_STEP_M = 0.01       # spacing of the filled points
MAX_GAP_FACTOR = 2.5     # rays further apart than this many median spacings: a hole, no fill
EXTEND_FRACTION = 1.0    # how far into the unseen sector an occluding wall is extended
DEPTH_JUMP_M = 0.1       # an occlusion edge: the two ranges differ by more than this
DENSE_SPACING_DEG = 2.0  # fans denser than this are used as they are
CORNER_REACH = 1.5       # a corner lies within this many ray gaps (at the range) of both points


def _segment_points(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    n = int(math.ceil(float(np.hypot(*(b - a))) / FILL_STEP_M))
    if n <= 1:
        return np.empty((0, 2))
    t = np.arange(1, n)[:, None] / n
    return a[None, :] + t * (b - a)[None, :]


AXES = (90.0, 0.0)       # x = const lines, then y = const lines: an axis-aligned maze


def _unit(direction_deg: float) -> tuple[float, float]:
    """Exact unit vectors for the axes (no float noise), cos/sin otherwise."""
    exact = {0.0: (1.0, 0.0), 90.0: (0.0, 1.0)}
    if direction_deg in exact:
        return exact[direction_deg]
    t = math.radians(direction_deg)
    return (math.cos(t), math.sin(t))


def _line_kind(p: np.ndarray, q: np.ndarray, dirs: tuple[float, ...]) -> float | None:
    """The wall direction (deg) of a line through both p and q, or None."""
    dx, dy = q[0] - p[0], q[1] - p[1]
    for d in dirs:
        ux, uy = _unit(d)
        off = abs(dx * -uy + dy * ux) if d not in (0.0, 90.0) else (abs(dx) if d == 90.0 else abs(dy))
        run = abs(dx * ux + dy * uy) if d not in (0.0, 90.0) else (abs(dy) if d == 90.0 else abs(dx))
        # Also nearly parallel to the line: two close points either side of a corner are not.
        if off <= LINE_TOL_M and off <= LINE_SLOPE * run:
            return d
    return None


def _corner(p: np.ndarray, kp: float, q: np.ndarray, kq: float) -> np.ndarray | None:
    """Where the wall line through p (direction kp) meets the one through q (kq)."""
    if kp == 90.0 and kq == 0.0:
        return np.array([p[0], q[1]])
    if kp == 0.0 and kq == 90.0:
        return np.array([q[0], p[1]])
    (ux, uy), (vx, vy) = _unit(kp), _unit(kq)
    denom = ux * vy - uy * vx
    if abs(denom) < 1e-9:
        return None
    a = ((q[0] - p[0]) * vy - (q[1] - p[1]) * vx) / denom
    return np.array([p[0] + a * ux, p[1] + a * uy])


def _between(angle: float, lo: float, hi: float) -> bool:
    """Is ``angle`` strictly inside the CCW sector from ``lo`` to ``hi`` (radians)?"""
    span = (hi - lo) % (2 * math.pi)
    return 0.0 < (angle - lo) % (2 * math.pi) < span


def _extend(p: np.ndarray, kind: float | None, ray: float, reach: float) -> np.ndarray | None:
    """Where the wall line through ``p`` meets the ray at angle ``ray`` (within ``reach``)."""
    c, s = math.cos(ray), math.sin(ray)
    if kind == 90.0 and abs(c) > 1e-9:
        t = p[0] / c
    elif kind == 0.0 and abs(s) > 1e-9:
        t = p[1] / s
    elif kind is not None and kind not in (0.0, 90.0):
        ux, uy = _unit(kind)
        denom = c * uy - s * ux
        if abs(denom) < 1e-9:
            return None
        t = (p[0] * uy - p[1] * ux) / denom
    else:
        return None
    end = np.array([t * c, t * s])
    if t <= 0 or np.hypot(*(end - p)) > reach:
        return None
    return end


def densify(angles_deg: np.ndarray, ranges: np.ndarray, offset_deg: float,
            wall_dirs_deg: tuple[float, ...] = AXES, extend_within_m: float = math.inf
            ) -> np.ndarray:
    """Scan points (robot frame, shape (N, 2)) plus the wall pieces filled between them.

    ``angles_deg`` sorted ascending; ``ranges`` NaN where invalid; ``offset_deg`` = robot
    heading minus the heading snapped to 45 degrees; ``wall_dirs_deg`` the walls' directions
    (mod 180) in that snapped frame; ``extend_within_m``: walls end points nearer than this
    are run on into the unseen sector at occlusion edges (all of them: the safe reading for
    the openings at the robot's own place; a look far ahead would take a far wall seen at a
    grazing angle, run on, for one across its path).
    """
    ok = np.isfinite(ranges)
    a = np.radians(angles_deg[ok] + offset_deg)          # snapped frame
    r = ranges[ok]
    pts = np.column_stack([r * np.cos(a), r * np.sin(a)])
    n = len(pts)
    if n < 4:
        return _to_robot(pts, offset_deg)
    spacing = float(np.median(np.diff(np.sort(np.radians(angles_deg)))))
    if spacing < math.radians(DENSE_SPACING_DEG):
        return _to_robot(pts, offset_deg)     # dense fans leave no room for a hidden corner
    kinds = [_line_kind(pts[i], pts[(i + 1) % n], wall_dirs_deg) for i in range(n)]  # pair (i, i+1)
    extra = []
    for i in range(n):
        j = (i + 1) % n
        gap = (a[j] - a[i]) % (2 * math.pi)
        if gap > MAX_GAP_FACTOR * spacing:
            continue
        if kinds[i] is not None:
            extra.append(_segment_points(pts[i], pts[j]))
            continue
        before, after = kinds[i - 1], kinds[j]
        reach = CORNER_REACH * max(r[i], r[j]) * gap + LINE_TOL_M
        corner = None
        if before is not None and after is not None and before != after:
            corner = _corner(pts[i], before, pts[j], after)
        if corner is not None and _between(math.atan2(corner[1], corner[0]), a[i], a[j]) \
                and max(np.hypot(*(corner - pts[i])), np.hypot(*(corner - pts[j]))) <= reach:
            extra += [_segment_points(pts[i], corner), corner[None, :],
                      _segment_points(corner, pts[j])]
            continue
        # An occlusion edge: the nearer wall ends somewhere in the unseen sector. Unknown is
        # not free: extend it up to the other ray, which passed its end.
        if abs(r[i] - r[j]) < DEPTH_JUMP_M:
            continue
        near, kind, ray = (i, before, a[j]) if r[i] < r[j] else (j, after, a[i])
        if r[near] > extend_within_m:
            continue
        turn = math.remainder(ray - a[near], 2 * math.pi)
        end = _extend(pts[near], kind, a[near] + EXTEND_FRACTION * turn, reach)
        if end is not None:
            extra += [_segment_points(pts[near], end), end[None, :]]
    if extra:
        pts = np.concatenate([pts, *extra])
    return _to_robot(pts, offset_deg)


def _to_robot(pts: np.ndarray, offset_deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(-offset_deg)), math.sin(math.radians(-offset_deg))
    return np.column_stack([pts[:, 0] * c - pts[:, 1] * s, pts[:, 0] * s + pts[:, 1] * c])
