"""Exact maze geometry in pure numpy: wall segments, ray casting and the ideal percept.

The kinematic world perceives through ``ideal_percept`` (as the NSL rat was handed exact
distances and angles), and the perception benchmark uses it as ground truth for the detectors.
"""

from __future__ import annotations

import math

import numpy as np

from perception.percept import FoodSighting, LandmarkSighting, Percept
from tamwg_mj.config.maze import ROBOT_RADIUS, MazeConfig, wrap_deg

# The eight relative turns an affordance can stand for (degrees, counter-clockwise positive).
TURNS_DEG = (-180.0, -135.0, -90.0, -45.0, 0.0, 45.0, 90.0, 135.0)
# A direction is open when a robot-wide band along it is free for at least this far (m).
OPENING_DEPTH = 0.45
# The rat's visual field: 320 degrees, a 40-degree blind spot behind.
FIELD_OF_VIEW_DEG = 320.0


def maze_segments(maze: MazeConfig) -> np.ndarray:
    """The inner wall faces as segments, shape (S, 4): x0, y0, x1, y1."""
    h = maze.corridor_width / 2
    lb = maze.base_length
    top = lb + maze.corridor_width
    e = maze.arm_end_x
    outline = [(-h, 0.0), (h, 0.0), (h, lb), (e, lb), (e, top), (-e, top), (-e, lb), (-h, lb)]
    segs = [(*outline[i], *outline[(i + 1) % len(outline)]) for i in range(len(outline))]
    return np.asarray(segs, dtype=float)


def ray_distances(segments: np.ndarray, x: float | np.ndarray, y: float | np.ndarray,
                  angles_rad: np.ndarray) -> np.ndarray:
    """Distance from (x, y) along each world angle to the nearest wall (inf when none).

    ``x`` and ``y`` may be arrays of one origin per ray.
    """
    angles = np.atleast_1d(np.asarray(angles_rad, dtype=float))
    ox = np.broadcast_to(np.asarray(x, dtype=float), angles.shape)[:, None]
    oy = np.broadcast_to(np.asarray(y, dtype=float), angles.shape)[:, None]
    dx, dy = np.cos(angles)[:, None], np.sin(angles)[:, None]
    x0, y0, x1, y1 = (segments[:, k][None, :] for k in range(4))
    ex, ey = x1 - x0, y1 - y0
    denom = dx * ey - dy * ex
    with np.errstate(divide="ignore", invalid="ignore"):
        t = ((x0 - ox) * ey - (y0 - oy) * ex) / denom      # along the ray
        u = ((x0 - ox) * dy - (y0 - oy) * dx) / denom      # along the segment
    hit = (np.abs(denom) > 1e-12) & (t >= 0) & (u >= -1e-9) & (u <= 1 + 1e-9)
    return np.where(hit, t, np.inf).min(axis=1)


def band_clearances(segments: np.ndarray, x: float, y: float, angles_rad: np.ndarray,
                    half_width: float = ROBOT_RADIUS) -> np.ndarray:
    """Free distance along each angle for a band of the robot's width.

    Three parallel rays (centre and both edges) find the walls the band runs into; a wall
    corner can still poke into the band between the rays, so wall end points lying inside the
    band ahead count too.
    """
    angles = np.asarray(angles_rad, dtype=float)
    offs = np.array([-half_width, 0.0, half_width])
    a = np.repeat(angles, 3)
    o = np.tile(offs, angles.size)
    d = ray_distances(segments, x - o * np.sin(a), y + o * np.cos(a), a)
    clear = d.reshape(angles.size, 3).min(axis=1)
    px = np.concatenate([segments[:, 0], segments[:, 2]]) - x
    py = np.concatenate([segments[:, 1], segments[:, 3]]) - y
    ux, uy = np.cos(angles)[:, None], np.sin(angles)[:, None]
    along = px[None, :] * ux + py[None, :] * uy
    across = np.abs(py[None, :] * ux - px[None, :] * uy)
    inside = (along > 0) & (across < half_width)
    corner = np.where(inside, along, np.inf).min(axis=1)
    return np.minimum(clear, corner)


def ideal_openings(maze: MazeConfig, x: float, y: float, heading_deg: float,
                   segments: np.ndarray | None = None) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The exact affordances at a pose: (turns in degrees, clearance along each, metres)."""
    segs = maze_segments(maze) if segments is None else segments
    clearances = band_clearances(segs, x, y, np.radians(heading_deg + np.array(TURNS_DEG)))
    turns, clear = [], []
    for turn, c in zip(TURNS_DEG, clearances):
        if c >= OPENING_DEPTH:
            turns.append(180.0 if turn == -180.0 else turn)
            clear.append(float(c))
    order = np.argsort(turns)
    return tuple(float(turns[i]) for i in order), tuple(float(clear[i]) for i in order)


def ideal_percept(maze: MazeConfig, pose: tuple[float, float, float],
                  food_xy: tuple[float, float] | None,
                  segments: np.ndarray | None = None) -> Percept:
    """What a perfect rat perceives at ``pose`` (x, y, heading in degrees)."""
    segs = maze_segments(maze) if segments is None else segments
    x, y, heading = pose
    half_fov = FIELD_OF_VIEW_DEG / 2
    landmarks = []
    for post in maze.posts:
        bearing = wrap_deg(math.degrees(math.atan2(post.y - y, post.x - x)) - heading)
        if abs(bearing) <= half_fov:
            landmarks.append(LandmarkSighting(post.colour, bearing, math.hypot(post.x - x, post.y - y)))
    food = None
    if food_xy is not None:
        fx, fy = food_xy
        dist = math.hypot(fx - x, fy - y)
        world_angle = math.atan2(fy - y, fx - x)
        bearing = wrap_deg(math.degrees(world_angle) - heading)
        free = ray_distances(segs, x, y, np.array([world_angle]))[0]
        if abs(bearing) <= half_fov and free >= dist - maze.food_radius:
            food = FoodSighting(bearing, dist)
    turns, clear = ideal_openings(maze, x, y, heading, segs)
    forward = float(ray_distances(segs, x, y, np.array([math.radians(heading)]))[0])
    return Percept(landmarks=tuple(landmarks), food=food, openings_deg=turns,
                   opening_clearance_m=clear, forward_clearance_m=forward)
