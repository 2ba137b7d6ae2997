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
  (unknown is not free: the wall may reach that far), when three points confirm that wall:
  two points on different walls may line up along a third direction by chance.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from perception.compiled import kernels
from perception.numeric import ahead_by, median, pairs

LINE_TOL_M = 0.03        # points this close in x (or y) lie on one wall line (noise ~1 cm)
LINE_SLOPE = 0.3         # ... and the pair runs this close to parallel to that line
FILL_STEP_M = 0.01       # spacing of the filled points
MAX_GAP_FACTOR = 2.5     # rays further apart than this many median spacings: a hole, no fill
EXTEND_FRACTION = 1.0    # how far into the unseen sector an occluding wall is extended
DEPTH_JUMP_M = 0.1       # an occlusion edge: the two ranges differ by more than this
DENSE_SPACING_DEG = 2.0  # fans denser than this are used as they are
CORNER_REACH = 1.5       # a corner lies within this many ray gaps (at the range) of both points


AXES = (90.0, 0.0)       # x = const lines, then y = const lines: an axis-aligned maze


def _unit(direction_deg: float) -> tuple[float, float]:
    """Exact unit vectors for the axes (no float noise), cos/sin otherwise."""
    exact = {0.0: (1.0, 0.0), 90.0: (0.0, 1.0)}
    if direction_deg in exact:
        return exact[direction_deg]
    t = math.radians(direction_deg)
    return (math.cos(t), math.sin(t))


def _line_kinds(pts: np.ndarray, dirs: tuple[float, ...]) -> list[float | None]:
    """For every pair of neighbouring points (i, i + 1): the wall direction (deg) of a line
    through both (they lie close to one, and the pair runs along it: two close points either
    side of a corner do not), or None."""
    table = [*dirs, None]                            # code -1 -> None
    return [table[c] for c in _line_codes(pts, dirs).tolist()]


def _line_codes(pts: np.ndarray, dirs: tuple[float, ...]) -> np.ndarray:
    """``_line_kinds`` as indices into ``dirs`` (-1: none)."""
    d = ahead_by(pts, 1) - pts
    dx, dy = d[:, 0], d[:, 1]
    codes = np.full(len(pts), -1)
    # The last direction first: a pair close to lines of two directions keeps the first's.
    for index, k in reversed(list(enumerate(dirs))):
        if k == 90.0:
            off, run = np.abs(dx), np.abs(dy)
        elif k == 0.0:
            off, run = np.abs(dy), np.abs(dx)
        else:
            ux, uy = _unit(k)
            off, run = np.abs(dx * -uy + dy * ux), np.abs(dx * ux + dy * uy)
        hit = off <= LINE_TOL_M
        hit &= off <= LINE_SLOPE * run
        codes[hit] = index
    return codes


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
    end = (t * c, t * s)
    if t <= 0 or _dist(end, p) > reach:
        return None
    return np.array(end)


def densify(angles_deg: np.ndarray, ranges: np.ndarray, offset_deg: float,
            wall_dirs_deg: tuple[float, ...] = AXES) -> np.ndarray:
    """Scan points (robot frame, shape (N, 2)) plus the wall pieces filled between them.

    ``angles_deg`` sorted ascending; ``ranges`` NaN where invalid; ``offset_deg`` = robot
    heading minus the heading snapped to 45 degrees; ``wall_dirs_deg`` the walls' directions
    (mod 180) in that snapped frame. Walls are run on into the unseen sector at occlusion
    edges: the safe reading for the openings at the robot's own place.
    """
    return densify_views(angles_deg, ranges, offset_deg, wall_dirs_deg)[0]


def densify_views(angles_deg: np.ndarray, ranges: np.ndarray, offset_deg: float,
                  wall_dirs_deg: tuple[float, ...] = AXES, ahead_step_m: float = FILL_STEP_M
                  ) -> tuple[np.ndarray, np.ndarray]:
    """(``densify``'s points, the points for looking ahead): the second view does not run
    walls on at occlusion edges (a far wall seen at a grazing angle, run on, would cross the
    way ahead) and fills the walls ``ahead_step_m`` apart."""
    return densify_scan(snapped_scan(angles_deg, ranges, offset_deg), angles_deg, offset_deg,
                        wall_dirs_deg, ahead_step_m)


def snapped_scan(angles_deg: np.ndarray, ranges: np.ndarray, offset_deg: float,
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The valid readings (``ranges`` not NaN) in the snapped frame: their angles (radians),
    ranges and points (N x 2)."""
    ok = np.isfinite(ranges)
    a = np.radians(angles_deg[ok] + offset_deg)
    r = ranges[ok]
    return a, r, pairs(r * np.cos(a), r * np.sin(a))


def densify_scan(scan: tuple[np.ndarray, np.ndarray, np.ndarray], angles_deg: np.ndarray,
                 offset_deg: float, wall_dirs_deg: tuple[float, ...] = AXES,
                 ahead_step_m: float = FILL_STEP_M) -> tuple[np.ndarray, np.ndarray]:
    """``densify_views`` of the fan's ``snapped_scan`` (one the caller already has)."""
    a, r, pts = scan
    n = len(pts)
    if n < 4:
        return _to_robot(pts, offset_deg), _to_robot(pts, offset_deg)
    spacing = _median_spacing(angles_deg)
    if spacing < math.radians(DENSE_SPACING_DEG):   # dense fans leave no room for a hidden corner
        return _to_robot(pts, offset_deg), _to_robot(pts, offset_deg)
    kern = kernels()
    if kern is not None:
        return _densify_compiled(kern, a, r, pts, spacing, offset_deg, wall_dirs_deg,
                                 ahead_step_m)
    codes = _line_codes(pts, wall_dirs_deg)                  # of pair (i, i + 1)
    gaps = (ahead_by(a, 1) - a) % (2 * math.pi)              # of pair (i, i + 1)
    pair = gaps <= MAX_GAP_FACTOR * spacing                  # no hole between the two rays
    on_wall = pair & (codes >= 0)
    legs, corners, runs_on = _across_gaps(pts.tolist(), a.tolist(), r.tolist(), gaps.tolist(),
                                          codes.tolist(), [*wall_dirs_deg, None],
                                          (pair & ~on_wall).nonzero()[0].tolist())
    # Segments to fill, in the order of their first ray (a corner's two legs in turn): the
    # pairs on one wall in one go, the few others (corners, occlusion edges) one by one.
    keys = np.concatenate([on_wall.nonzero()[0] * 2, np.array([k for k, _, _ in legs], int)])
    order = keys.argsort(kind="stable")
    wall_a = np.concatenate([pts[on_wall], _rows([p for _, p, _ in legs])])[order]
    wall_b = np.concatenate([ahead_by(pts, 1)[on_wall], _rows([q for _, _, q in legs])])[order]
    run_a, run_b = _rows([p for p, _ in runs_on]), _rows([e for _, e in runs_on])
    # Both views' fills in one pass: the walls and run-ons FILL_STEP_M apart, then the walls
    # again ahead_step_m apart; and every point into the robot frame in one pass.
    n_fine = len(wall_a) + len(run_a)
    steps = np.empty(n_fine + len(wall_a))
    steps[:n_fine], steps[n_fine:] = FILL_STEP_M, ahead_step_m
    fill, per = _fill_runs(np.concatenate([wall_a, run_a, wall_a]),
                           np.concatenate([wall_b, run_b, wall_b]), steps)
    n_dense = int(np.add.reduce(per[:n_fine]))
    ends = _rows(corners + [e for _, e in runs_on])
    rot = _to_robot(np.concatenate([pts, fill, ends]), offset_deg)
    pts, fill, ends = rot[:n], rot[n:n + len(fill)], rot[n + len(fill):]
    return (np.concatenate([pts, fill[:n_dense], ends]),
            np.concatenate([pts, fill[n_dense:], ends[:len(corners)]]))


def _densify_compiled(kern, a: np.ndarray, r: np.ndarray, pts: np.ndarray, spacing: float,
                      offset_deg: float, wall_dirs_deg: tuple[float, ...], ahead_step_m: float,
                      ) -> tuple[np.ndarray, np.ndarray]:
    """``densify_scan``'s views of a sparse fan, its array work in compiled loops (the same
    arithmetic): the pairs' codes and gaps, the segments, their fills, the turn into the
    robot frame. The few corners and occlusion edges stay with ``_across_gaps``."""
    kinds, ux, uy = _dir_table(tuple(wall_dirs_deg))
    codes, gaps, on_wall, others = kern.wall_pairs(pts, a, kinds, ux, uy, LINE_TOL_M,
                                                   LINE_SLOPE, MAX_GAP_FACTOR * spacing,
                                                   2 * math.pi)
    legs, corners, runs_on = _across_gaps(pts.tolist(), a.tolist(), r.tolist(), gaps.tolist(),
                                          codes.tolist(), [*wall_dirs_deg, None],
                                          others.tolist())
    start, vec, steps = kern.wall_segments(
        pts, on_wall, np.array([k for k, _, _ in legs], np.int64), _rows([p for _, p, _ in legs]),
        _rows([q for _, _, q in legs]), _rows([p for p, _ in runs_on]),
        _rows([e for _, e in runs_on]), FILL_STEP_M, ahead_step_m)
    n_fine = int(np.count_nonzero(on_wall)) + len(legs) + len(runs_on)
    t = math.radians(-offset_deg)
    return kern.fill_views(pts, start, vec, np.hypot(vec[:, 0], vec[:, 1]), steps, n_fine,
                           _rows(corners + [e for _, e in runs_on]), len(corners),
                           math.cos(t), math.sin(t))


@functools.lru_cache(maxsize=16)
def _dir_table(dirs: tuple[float, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The wall directions for ``_kernels.wall_pairs``: kinds (0: 90, 1: 0, 2: other) and
    ``_unit``'s vectors (read-only: shared)."""
    kinds = np.array([0 if k == 90.0 else 1 if k == 0.0 else 2 for k in dirs], np.int64)
    ux = np.array([_unit(k)[0] for k in dirs], dtype=float)
    uy = np.array([_unit(k)[1] for k in dirs], dtype=float)
    for arr in (kinds, ux, uy):
        arr.flags.writeable = False
    return kinds, ux, uy


def _across_gaps(pts: list, a: list, r: list, gaps: list, codes: list, kinds: list,
                 firsts: list[int]) -> tuple[list, list, list]:
    """For the neighbouring pairs (i, i + 1), i in ``firsts``, not on one wall (as plain
    floats: a few per scan): the corner legs (key, start, end), the corners, and the run-ons
    (near point, end). ``kinds[codes[i]]`` is pair i's wall direction (``_line_kinds``)."""
    n = len(pts)
    legs, corners, runs_on = [], [], []
    for i in firsts:
        j = (i + 1) % n
        gap = gaps[i]
        before, after = kinds[codes[i - 1]], kinds[codes[j]]
        reach = CORNER_REACH * max(r[i], r[j]) * gap + LINE_TOL_M
        corner = None
        if before is not None and after is not None and before != after:
            corner = _corner(pts[i], before, pts[j], after)
        if corner is not None and _between(math.atan2(corner[1], corner[0]), a[i], a[j]) \
                and max(_dist(corner, pts[i]), _dist(corner, pts[j])) <= reach:
            legs += [(2 * i, pts[i], corner), (2 * i + 1, corner, pts[j])]
            corners.append(corner)
            continue
        # An occlusion edge: the nearer wall ends somewhere in the unseen sector. Unknown is
        # not free: extend it up to the other ray, which passed its end.
        if abs(r[i] - r[j]) < DEPTH_JUMP_M:
            continue
        near, kind, ray = (i, before, a[j]) if r[i] < r[j] else (j, after, a[i])
        # Only a wall seen at three points is run on: two points always line up with some
        # wall direction within LINE_TOL_M by chance (likelier the more directions there
        # are), and that chance line, run on, would cross the unseen sector.
        if kind is None or kind != kinds[codes[i - 2] if near == i else codes[(j + 1) % n]]:
            continue
        turn = math.remainder(ray - a[near], 2 * math.pi)
        end = _extend(pts[near], kind, a[near] + EXTEND_FRACTION * turn, reach)
        if end is not None:
            runs_on.append((pts[near], end))
    return legs, corners, runs_on


def _rows(points: list) -> np.ndarray:
    """The points as an (N, 2) array (also when there are none)."""
    return np.asarray(points, dtype=float).reshape(-1, 2)


def _dist(p, q) -> float:
    """|p - q| as ``np.hypot`` gives it."""
    return float(np.hypot(p[0] - q[0], p[1] - q[1]))


def _median_spacing(angles_deg: np.ndarray) -> float:
    """The median gap (radians) between the fan's sorted rays: cached, a fan's rays keep
    their angles from scan to scan."""
    angles_deg = np.asarray(angles_deg)
    return _spacing_of(angles_deg.dtype.str, angles_deg.shape, angles_deg.tobytes())


@functools.lru_cache(maxsize=16)
def _spacing_of(dtype: str, shape: tuple[int, ...], raw: bytes) -> float:
    angles_deg = np.frombuffer(raw, dtype=dtype).reshape(shape)
    return median(np.diff(np.sort(np.radians(angles_deg))))


def _fill(segments: list, step: float) -> np.ndarray:
    """Points ``step`` apart along each segment, its end points excluded (vectorised
    ``_segment_points``)."""
    if not segments:
        return np.empty((0, 2))
    return _fill_between(np.array([s[0] for s in segments], dtype=float),
                         np.array([s[1] for s in segments], dtype=float), step)


def _fill_between(a: np.ndarray, b: np.ndarray, step: float) -> np.ndarray:
    """``_fill`` of the segments from the rows of ``a`` to those of ``b``."""
    return _fill_runs(a, b, step)[0]


def _fill_runs(a: np.ndarray, b: np.ndarray, step: float | np.ndarray,
               ) -> tuple[np.ndarray, np.ndarray]:
    """``_fill_between`` (``step`` may be one per segment) and each segment's point count."""
    if len(a) == 0:
        return np.empty((0, 2)), np.zeros(0, dtype=int)
    d = b - a
    n = np.ceil(np.hypot(d[:, 0], d[:, 1]) / step).astype(int)
    per = np.maximum(n - 1, 0)
    total = int(np.add.reduce(per))
    if total == 0:
        return np.empty((0, 2)), per
    # Point m of a segment (m = 1 .. n - 1) lies at m / n of the way along it.
    # (the methods: np.repeat's and np.cumsum's results, minus their wrappers)
    m = np.arange(1, total + 1) - (per.cumsum() - per).repeat(per)
    t = (m / n.repeat(per))[:, None]
    return a.repeat(per, axis=0) + t * d.repeat(per, axis=0), per


def _to_robot(pts: np.ndarray, offset_deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(-offset_deg)), math.sin(math.radians(-offset_deg))
    return pairs(pts[:, 0] * c - pts[:, 1] * s, pts[:, 0] * s + pts[:, 1] * c)
